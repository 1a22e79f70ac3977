add_library(gw_compare src/deviation.cpp src/report.cpp src/plot.cpp src/scaling.cpp src/setup.cpp
  src/pipeline.cpp src/units.cpp src/study.cpp src/lfo_run.cpp
  src/vibrated.cpp)
gw_module(gw_compare)
target_link_libraries(gw_compare PUBLIC gw_fields gw_common gw_config gw_analysis gw_particles gw_runs gw_coarsegrain gw_continuum
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt gw_warnings)
