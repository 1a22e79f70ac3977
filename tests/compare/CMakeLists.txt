gw_add_gtest(test_compare_report LABEL unit SOURCES test_report.cpp LIBS gw_compare)
gw_add_gtest(test_compare_stationarity LABEL unit SOURCES test_stationarity.cpp LIBS gw_compare)
gw_add_gtest(test_compare_ablation LABEL unit SOURCES test_ablation.cpp LIBS gw_compare)
gw_add_gtest(test_compare_error_check LABEL unit SOURCES test_error_check_unit.cpp LIBS gw_compare)
gw_add_gtest(test_compare_a_priori LABEL unit SOURCES test_a_priori.cpp LIBS gw_compare nlohmann_json::nlohmann_json)
gw_add_gtest(test_compare_a_priori_engine LABEL validation SOURCES test_a_priori_engine.cpp LIBS gw_compare)
gw_add_gtest(test_compare_pipeline LABEL validation SOURCES test_pipeline.cpp LIBS gw_compare)
gw_add_gtest(test_units LABEL unit SOURCES test_units.cpp LIBS gw_compare)
gw_add_gtest(test_units_validation LABEL validation SOURCES test_units.cpp LIBS gw_compare)
target_compile_definitions(test_units_validation PRIVATE GW_UNITS_VALIDATION=1)
gw_add_gtest(test_compare_setup LABEL unit SOURCES test_setup.cpp test_models.cpp LIBS gw_compare)
gw_add_gtest(test_compare_plot LABEL unit SOURCES test_plot.cpp LIBS gw_compare)
# The shipped cases through compare's mapping onto the engine.
gw_add_gtest(test_case_engine LABEL validation FILTER "-VibratedCaseLong.*" SOURCES test_case_engine.cpp
  LIBS gw_compare)
gw_add_gtest(test_case_engine_long LABEL long TIMEOUT 3600 FILTER "VibratedCaseLong.*" SOURCES test_case_engine.cpp
  LIBS gw_compare)
target_compile_definitions(test_case_engine_long PRIVATE GW_VIBRATION_LONG=1)
# Error bars against seed ensembles at the default duration: 12 seeds per case in CI, 32 in the
# long test.
gw_add_gtest(test_error_check LABEL validation TIMEOUT 1200 SOURCES test_error_check.cpp LIBS gw_compare)
gw_add_gtest(test_error_check_long LABEL long TIMEOUT 3600 PREFIX "long." SOURCES test_error_check.cpp LIBS gw_compare)
target_compile_definitions(test_error_check_long PRIVATE GW_ERROR_CHECK_RUNS=32)
gw_add_gtest(test_compare_walls LABEL unit SOURCES test_walls.cpp LIBS gw_compare)
gw_add_gtest(test_compare_phase LABEL unit SOURCES test_phase.cpp LIBS gw_compare)
