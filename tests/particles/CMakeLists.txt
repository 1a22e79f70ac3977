gw_add_gtest(test_particles_unit LABEL unit SOURCES test_unit.cpp LIBS gw_particles gw_hdf5)
gw_add_gtest(test_particles_validation LABEL validation SOURCES test_validation.cpp LIBS gw_particles)
gw_add_gtest(test_particles_time_origin LABEL validation SOURCES test_time_origin.cpp LIBS gw_particles)
gw_add_gtest(test_particles_long LABEL long TIMEOUT 3600 SOURCES test_long.cpp LIBS gw_particles)
gw_add_gtest(test_particles_vibration LABEL validation FILTER "-VibratedCaseLong.*" SOURCES test_vibration.cpp
  LIBS gw_particles gw_analysis gw_compare gw_config)
gw_add_gtest(test_particles_vibration_long LABEL long TIMEOUT 3600 FILTER "VibratedCaseLong.*" SOURCES test_vibration.cpp
  LIBS gw_particles gw_analysis gw_compare gw_config)
target_compile_definitions(test_particles_vibration_long PRIVATE GW_VIBRATION_LONG=1)
gw_add_gtest(test_particles_lid LABEL validation SOURCES test_lid.cpp LIBS gw_particles gw_compare gw_config)
gw_add_gtest(test_particles_rough LABEL validation SOURCES test_rough.cpp
  LIBS gw_particles gw_compare gw_config gw_hdf5)
