# A project outside the workbench that builds on its installed libraries (tests/apps/install.sh).
cmake_minimum_required(VERSION 3.25)
project(gw_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(GranularWorkbench 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE GranularWorkbench::gw_compare)
