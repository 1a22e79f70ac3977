# gw_analysis: statistics and spectra of time series, independent of how they were produced
# (low-frequency oscillations: Welch spectra, peak, intensity, the two-phase model frequencies).
add_library(gw_analysis src/lfo.cpp)
target_include_directories(gw_analysis PUBLIC include)
target_link_libraries(gw_analysis PUBLIC gw_common PRIVATE gw_fields PkgConfig::FFTW3 gw_warnings)
