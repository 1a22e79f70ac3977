# Benchmark programs print machine-readable results (JSON lines); figures go to docs/benchmarks.md.
foreach(module IN LISTS GW_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
