# gw_analysis: statistics and spectra of time series, independent of how they were produced
# (low-frequency oscillations: Welch spectra, peak, intensity, the two-phase model frequencies).
add_library(gw_analysis src/lfo.cpp)
gw_module(gw_analysis)
target_link_libraries(gw_analysis PUBLIC gw_common PRIVATE gw_fields PkgConfig::FFTW3 gw_warnings)
