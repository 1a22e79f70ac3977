gw_add_gtest(test_coarsegrain_unit LABEL unit SOURCES test_unit.cpp LIBS gw_coarsegrain gw_hdf5)
gw_add_gtest(test_coarsegrain_validation LABEL validation SOURCES test_validation.cpp
  LIBS gw_coarsegrain gw_hdf5)
