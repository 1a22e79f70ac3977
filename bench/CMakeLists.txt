# Benchmark programs print machine-readable results (JSON lines); figures go to docs/benchmarks.md.
foreach(module IN ITEMS fields particles continuum coarsegrain compare)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
