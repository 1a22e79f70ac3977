gw_add_gtest(test_coarsegrain_unit LABEL unit SOURCES test_unit.cpp LIBS gw_coarsegrain gw_hdf5)
gw_add_gtest(test_coarsegrain_validation LABEL validation SOURCES test_validation.cpp
  LIBS gw_coarsegrain gw_hdf5)
# Coarse-graining real engine runs (the test links the engine; gw_coarsegrain does not), with the
# weight above each bin block-averaged by gw_analysis.
if(TARGET gw_particles)
  gw_add_gtest(test_coarsegrain_engine LABEL validation SOURCES test_engine.cpp
    LIBS gw_coarsegrain gw_analysis gw_particles)
endif()
gw_add_gtest(test_coarsegrain_state LABEL unit SOURCES test_state.cpp LIBS gw_coarsegrain gw_hdf5)
