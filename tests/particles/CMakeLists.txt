gw_add_gtest(test_particles_unit LABEL unit SOURCES test_unit.cpp LIBS gw_particles)
