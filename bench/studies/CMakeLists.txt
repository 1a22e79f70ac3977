add_executable(bench_scaling bench_scaling.cpp)
target_link_libraries(bench_scaling PRIVATE gw_studies gw_compare gw_config gw_particles fmt::fmt gw_warnings)
