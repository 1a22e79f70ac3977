add_library(gw_compare src/deviation.cpp src/report.cpp src/plot.cpp src/scaling.cpp)
target_include_directories(gw_compare PUBLIC include)
target_link_libraries(gw_compare PUBLIC gw_fields gw_common PRIVATE nlohmann_json::nlohmann_json fmt::fmt gw_warnings)
