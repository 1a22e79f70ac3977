configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
add_library(gw_common
  src/log.cpp src/atomic_file.cpp src/output_lock.cpp src/progress.cpp src/provenance.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
target_include_directories(gw_common PUBLIC include)
target_link_libraries(gw_common PUBLIC spdlog::spdlog fmt::fmt PRIVATE gw_warnings)
