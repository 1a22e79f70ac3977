# Studies built on the comparison: scaling studies over the particle size (the laws, the plan,
# member processes, reports), vibrated members and LFO runs.
add_library(gw_studies src/scaling.cpp src/plan.cpp src/workers.cpp src/analysis.cpp src/report.cpp src/plot.cpp
  src/vibrated.cpp src/convection_window.cpp src/lfo_run.cpp src/ensemble.cpp src/dynamic_checkpoint.cpp)
gw_module(gw_studies)
target_link_libraries(gw_studies PUBLIC gw_compare gw_runs gw_config gw_analysis gw_fields gw_common gw_continuum
  PRIVATE gw_particles gw_coarsegrain nlohmann_json::nlohmann_json fmt::fmt gw_warnings)
