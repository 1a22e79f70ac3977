add_library(gw_compare src/a_priori.cpp src/ablation.cpp src/deviation.cpp src/error_check.cpp src/stationarity.cpp
  src/report.cpp src/plot.cpp src/setup.cpp src/phase.cpp src/pipeline.cpp src/units.cpp)
gw_module(gw_compare)
target_link_libraries(gw_compare PUBLIC gw_fields gw_common gw_config gw_analysis gw_particles gw_runs gw_coarsegrain gw_continuum
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt gw_warnings)
