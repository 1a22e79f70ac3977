gw_add_gtest(test_scaling LABEL unit SOURCES test_scaling.cpp ${PROJECT_SOURCE_DIR}/compare/src/scaling.cpp
             LIBS gw_common)
target_include_directories(test_scaling PRIVATE ${PROJECT_SOURCE_DIR}/compare/include)
gw_add_gtest(test_compare_report LABEL unit SOURCES test_report.cpp LIBS gw_compare)
