gw_add_gtest(test_scaling LABEL unit SOURCES test_scaling.cpp LIBS gw_compare)
gw_add_gtest(test_compare_report LABEL unit SOURCES test_report.cpp LIBS gw_compare)
gw_add_gtest(test_compare_pipeline LABEL validation SOURCES test_pipeline.cpp LIBS gw_compare)
