add_library(gw_particles
  src/simulation.cpp
  src/event_queue.cpp
  src/initial_state.cpp
  src/checkpoint.cpp
  src/h5md.cpp
  src/lfo.cpp
  src/vibration.cpp)
target_include_directories(gw_particles PUBLIC include)
target_link_libraries(gw_particles PUBLIC gw_common gw_random123 PRIVATE gw_hdf5 PkgConfig::FFTW3 gw_warnings)
if(GW_VALIDATE)
  target_compile_definitions(gw_particles PRIVATE GW_VALIDATE=1)
endif()
