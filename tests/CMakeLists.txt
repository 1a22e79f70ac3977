include(GoogleTest)
find_package(GTest REQUIRED)

# gw_add_gtest(<target> LABEL <unit|validation|long> [FILTER <gtest filter>] [PREFIX <p>] SOURCES ... LIBS ...)
# ctest names must stay unique: when two binaries are built from one source, a later registration
# of the same name silently replaces the earlier one (and its label). FILTER restricts which tests
# of the binary are registered; PREFIX prepends to their ctest names.
# Labels: `unit` (fast, exact), `validation` (physics vs known results, CI-sized),
# `long` (opt-in full-length physics runs: ctest -L long).
# GW_TEST_LABELS: the labels whose gtest binaries the default build makes (the sanitizer build
# runs only `unit`, so it builds only those); a binary of another label is still defined, outside
# `all`, and registers no tests.
set(GW_TEST_LABELS "unit;validation;long" CACHE STRING "labels of the gtest binaries to build")
function(gw_add_gtest target)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT;FILTER;PREFIX" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  if(NOT ARG_LABEL IN_LIST GW_TEST_LABELS)
    add_executable(${target} EXCLUDE_FROM_ALL ${ARG_SOURCES})
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main gw_warnings)
    return()
  endif()
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main gw_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_definitions(${target} PRIVATE GW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(discovery)
  if(ARG_FILTER)
    list(APPEND discovery TEST_FILTER ${ARG_FILTER})
  endif()
  if(ARG_PREFIX)
    list(APPEND discovery TEST_PREFIX ${ARG_PREFIX})
  endif()
  gtest_discover_tests(${target} ${discovery} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# gw_add_script_test(<name> LABEL <unit|validation|long> [TIMEOUT <s>] [ENVIRONMENT <VAR=value>...]
#   COMMAND <command> <args>...): a test that runs a program or script (tests/apps), with the same
# labels as gw_add_gtest.
function(gw_add_script_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "ENVIRONMENT;COMMAND" ${ARGN})
  if(NOT ARG_LABEL OR NOT ARG_COMMAND)
    message(FATAL_ERROR "gw_add_script_test(${name}): LABEL and COMMAND are required")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  add_test(NAME ${name} COMMAND ${ARG_COMMAND})
  set_tests_properties(${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  if(ARG_ENVIRONMENT)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${ARG_ENVIRONMENT}")
  endif()
endfunction()

foreach(module IN LISTS GW_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# The programs' outputs opened with ParaView, h5py and MDAnalysis (tests/clients).
if("apps" IN_LIST GW_MODULES)
  add_subdirectory(clients)
endif()
