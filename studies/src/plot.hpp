#pragma once
// The plots of the study reports (gnuplot through gw/compare/plot.hpp), each image atomically;
// data and scripts go to <dir>/plot-data. Each returns the images it wrote.
#include <filesystem>
#include <string>
#include <vector>

#include "gw/studies/report.hpp"

namespace gw::studies {

/// Thesis Fig. 5.3: I_d / d, k_B T_t / m and their ratio d k_B T_t / (m I_d) against d: totals.{png,svg}.
std::vector<std::filesystem::path> write_totals_plot(const std::filesystem::path& dir, const std::string& title,
                                                     const std::vector<MemberResult>& members, double continuum_T);

/// Packing fraction and k_B T / m against z for every member (`labels`, one column each of `phi`
/// and `T`), with the continuum as the last column when `closure` is not empty: profiles.{png,svg}.
std::vector<std::filesystem::path> write_study_plots(const std::filesystem::path& dir, const std::string& title,
                                                     const std::vector<std::string>& labels,
                                                     const std::vector<double>& z,
                                                     const std::vector<std::vector<double>>& phi,
                                                     const std::vector<std::vector<double>>& T,
                                                     const std::string& closure);

/// Thesis Fig. 5.4: a0 and w0 against d with their errors and the power-law fits: lfo.{png,svg}.
std::vector<std::filesystem::path> write_lfo_scaling_plot(const std::filesystem::path& dir, const VibratedReport& r);

/// Thesis Fig. 5.5: <C> against S for every d, and S* against d: convection.{png,svg}.
std::vector<std::filesystem::path> write_convection_plot(const std::filesystem::path& dir, const VibratedReport& r);

}  // namespace gw::studies
