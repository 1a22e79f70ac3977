gw_add_gtest(test_continuum_closures LABEL unit
  SOURCES test_closures.cpp
  LIBS gw_continuum)
