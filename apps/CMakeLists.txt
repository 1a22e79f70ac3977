# Thin executables; all logic lives in the module libraries.
add_executable(compare compare.cpp)
target_link_libraries(compare PRIVATE gw_compare gw_config gw_common fmt::fmt gw_warnings)
add_executable(solve solve.cpp)
target_link_libraries(solve PRIVATE gw_compare gw_config gw_common fmt::fmt gw_warnings)
add_executable(scaling scaling.cpp)
target_link_libraries(scaling PRIVATE gw_compare gw_config gw_common fmt::fmt gw_warnings)
add_executable(simulate simulate.cpp)
target_link_libraries(simulate PRIVATE gw_compare gw_config gw_common fmt::fmt gw_warnings)
