gw_add_gtest(test_analysis_lfo LABEL unit SOURCES test_lfo.cpp LIBS gw_analysis gw_hdf5)
