include(GoogleTest)
find_package(GTest REQUIRED)

# gw_add_gtest(<target> LABEL <unit|validation|long> SOURCES ... LIBS ...)
# Labels: `unit` (fast, exact), `validation` (physics vs known results, CI-sized),
# `long` (opt-in full-length physics runs: ctest -L long).
function(gw_add_gtest target)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main gw_warnings)
  target_compile_definitions(${target} PRIVATE GW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${target} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

foreach(module IN LISTS GW_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
