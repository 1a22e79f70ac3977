gw_add_gtest(test_continuum_closures LABEL unit
  SOURCES test_closures.cpp
  LIBS gw_continuum)
gw_add_gtest(test_continuum_steady LABEL validation
  SOURCES test_steady.cpp
  LIBS gw_continuum)
gw_add_gtest(test_continuum_dynamic LABEL validation
  SOURCES test_dynamic.cpp
  LIBS gw_continuum gw_fields)
