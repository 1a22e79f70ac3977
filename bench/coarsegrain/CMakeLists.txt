add_executable(bench_coarsegrain bench_coarsegrain.cpp)
target_link_libraries(bench_coarsegrain PRIVATE gw_coarsegrain gw_warnings)
# Against the engine's cost between samples (the benchmark links the engine; the library does not).
if(TARGET gw_particles)
  add_executable(bench_coarsegrain_engine bench_coarsegrain_engine.cpp)
  target_link_libraries(bench_coarsegrain_engine PRIVATE gw_coarsegrain gw_particles gw_warnings)
endif()
