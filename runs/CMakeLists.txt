# gw_runs: the one particle-run driver (chunked loop, progress, interrupts, checkpoints, resume).
add_library(gw_runs src/run.cpp)
gw_module(gw_runs)
target_link_libraries(gw_runs PUBLIC gw_particles gw_common PRIVATE nlohmann_json::nlohmann_json fmt::fmt gw_warnings)
