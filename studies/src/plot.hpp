#pragma once
// The plots of the study reports (gnuplot through gw/compare/plot.hpp), each image atomically;
// data and scripts go to <dir>/plot-data. Each returns the images it wrote.
#include <filesystem>
#include <string>
#include <vector>

#include "gw/studies/analysis.hpp"
#include "gw/studies/report.hpp"

namespace gw::studies {

/// Thesis Fig. 5.3: I_d / d, k_B T_t / m and their ratio d k_B T_t / (m I_d) against d: totals.{png,svg}.
std::vector<std::filesystem::path> write_totals_plot(const std::filesystem::path& dir, const std::string& title,
                                                     const std::vector<MemberResult>& members, double continuum_T);

/// The profiles of a study: one packing fraction and one k_B T / m per system (`labels`), each
/// with its errors, and after them one continuum per name in `closures`.
struct StudyPlot {
  std::string title;
  std::vector<std::string> labels;
  std::vector<double> z;  // cell centres
  double z_top = 0.0;     // the plot ends here (the top of the bed); <= 0: the whole grid
  std::vector<Profile> phi, T;
  std::vector<std::string> closures;
};

/// Packing fraction and k_B T / m against z, each system with its error band: profiles.{png,svg}.
std::vector<std::filesystem::path> write_study_plots(const std::filesystem::path& dir, const StudyPlot& p);

/// Thesis Fig. 5.4: a0 and w0 against d with their errors and the power-law fits: lfo.{png,svg}.
std::vector<std::filesystem::path> write_lfo_scaling_plot(const std::filesystem::path& dir, const VibratedReport& r);

/// Thesis Fig. 5.5: <C> against S for every d, and S* against d: convection.{png,svg}.
std::vector<std::filesystem::path> write_convection_plot(const std::filesystem::path& dir, const VibratedReport& r);

}  // namespace gw::studies
