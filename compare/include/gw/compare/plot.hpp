#pragma once
// Plots of a comparison (PNG and SVG) through gnuplot: profiles with error bands, and the
// deviations in units of the standard error.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "gw/fields/field_set.hpp"

namespace gw::compare {

struct NamedFieldSet {
  std::string label;  // e.g. "rivas2015"
  const fields::FieldSet* fields;
};

/// Whether gnuplot with the pngcairo and svg terminals is available.
bool plotting_available();

/// Writes profiles.{png,svg} and deviations.{png,svg} (and the gnuplot data and script that made
/// them) into `dir`, atomically per file. Returns the image paths written. Throws gw::Error if
/// gnuplot fails.
std::vector<std::filesystem::path> write_plots(const std::filesystem::path& dir, const std::string& title,
                                               const fields::FieldSet& particles,
                                               const std::vector<NamedFieldSet>& continuum);

}  // namespace gw::compare
