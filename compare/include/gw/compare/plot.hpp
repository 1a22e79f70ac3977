#pragma once
// Plots of a comparison (PNG and SVG) through gnuplot: profiles with error bands, and the
// deviations in units of the standard error.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "gw/compare/a_priori.hpp"
#include "gw/compare/phase.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::compare {

struct NamedFieldSet {
  std::string label;  // e.g. "rivas2015"
  const fields::FieldSet* fields;
};

/// Whether gnuplot with the pngcairo and svg terminals is available.
bool plotting_available();

/// Makes dir/<stem>.png and dir/<stem>.svg (canvas `size`, e.g. "1400,600") with one gnuplot
/// script per terminal, dir/plot-data/<stem>-<ext>.gp: the terminal and output lines, then `body`
/// (the plot commands; data files are read from dir/plot-data). Each image is written to a
/// temporary file and renamed into place. Returns the images; throws gw::Error naming the log if
/// gnuplot fails.
std::vector<std::filesystem::path> run_gnuplot(const std::filesystem::path& dir, const std::string& stem,
                                               const std::string& size, const std::string& body);

/// Writes profiles.{png,svg} and deviations.{png,svg} (and the gnuplot data and script that made
/// them) into `dir`, atomically per file. Returns the image paths written. Throws gw::Error if
/// gnuplot fails.
std::vector<std::filesystem::path> write_plots(const std::filesystem::path& dir, const std::string& title,
                                               const fields::FieldSet& particles,
                                               const std::vector<NamedFieldSet>& continuum);

/// Writes a_priori.{png,svg} (and its data and scripts under dir/plot-data): for every a priori
/// test, the particles' pressure, heat flux and dissipation against the closure's values on the
/// particle fields, the ratios particles / closure in the bed, kappa_eff beside the closures'
/// kappa, and the dissipation coefficient I / (n T^(3/2)) against the packing fraction. Returns
/// the images; throws gw::Error for no tests or if gnuplot fails.
std::vector<std::filesystem::path> write_a_priori_plot(const std::filesystem::path& dir, const std::string& title,
                                                       const std::vector<const APriori*>& tests);

/// Writes phase.{png,svg} (data and scripts under dir/plot-data): for each closure of the
/// phase-resolved comparison, the packing fraction and the temperature against z in every phase bin,
/// the particles as points with error bars and the continuum as lines of the same colour. Returns the
/// images; throws gw::Error if gnuplot fails.
std::vector<std::filesystem::path> write_phase_plot(const std::filesystem::path& dir, const std::string& title,
                                                    const PhaseResolved& phase);

}  // namespace gw::compare
