#pragma once
// `compare --case X`: solve the continuum model for every closure the case names, simulate the
// particles, coarse-grain them onto the same grid, and report the deviations.
#include <filesystem>
#include <string>
#include <vector>

#include "gw/compare/report.hpp"
#include "gw/config/case.hpp"

namespace gw::compare {

struct PipelineOptions {
  std::filesystem::path output_dir;  // everything of this case goes here
  std::string program = "compare";
  std::string command_line;
  bool check = false;       // evaluate the case's tolerances
  bool progress = true;     // progress line on a terminal (never in CI)
};

/// Tolerances of a case in the report's terms.
Tolerances tolerances(const config::Case& c);
RegionRule region_rule(const config::Case& c);

/// Runs the whole comparison and writes into options.output_dir: particles.h5, continuum-<closure>.h5
/// (each with an .xmf sidecar), report.json, report.md, profiles.{png,svg}, deviations.{png,svg}.
/// Every file is written atomically. Throws gw::Error (or gw::InputError) on failure; on Ctrl-C the
/// run stops, nothing is written, and the error says so.
Report run_case(const config::Case& c, const PipelineOptions& options);

}  // namespace gw::compare
