#pragma once
// The command line every workbench program shares.
//
//   int main(int argc, char** argv) {
//     CLI::App app{"Run the particle simulation of a case", "simulate"};
//     gw::config::CommonOptions common;          // common.case_name = "leidenfrost" for a default
//     gw::config::add_common_options(app, common);
//     bool long_run = false;
//     app.add_flag("--long", long_run, "use run.long_duration");
//     return gw::config::run_main(app, argc, argv, [&] {
//       const gw::config::Case c = common.load_case();   // --case, --set, --seed applied
//       ...
//       return 0;
//     });
//   }
#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gw/config/case.hpp"

namespace gw::config {

/// Exit codes: 0 success (and --help, --version); 1 failure; 2 bad command line or bad input.
inline constexpr int exit_failure = 1;
inline constexpr int exit_usage = 2;

struct CommonOptions {
  std::string case_name;              // --case NAME|FILE (set a default before add_common_options)
  std::vector<std::string> sets;      // --set KEY=VALUE, in order
  std::string output = "output";      // --output DIR
  std::optional<std::uint64_t> seed;  // --seed N (same as a final --set run.seed=N)
  std::string log_level = "info";     // --log-level LEVEL

  /// --set overrides followed by the --seed override.
  std::vector<std::string> overrides() const;
  /// load_case(case_name, overrides()).
  Case load_case() const;
};

/// The --set override "continuum.closures=[...]" of a --closure list (CLI11 has split it on ','),
/// for the programs that take --closure NAME,... (the name "all" is resolved by the case parser).
std::string closures_override(const std::vector<std::string>& closures);

/// Option checks for numbers >= 0 and > 0 whose messages name the value and the bound
/// ("--runs: '0' must be > 0"); CLI11's own print the largest double in full.
CLI::Validator non_negative_number();
CLI::Validator positive_number();

/// Adds --case, --set, --output, --seed, --log-level and --version to `app`. --log-level takes
/// effect while parsing; --version prints "<program> <version> (<commit>)" to stdout.
void add_common_options(CLI::App& app, CommonOptions& options);

/// Parses the command line and runs `body`, turning every failure into
/// "<program>: error: <message>" on stderr and an exit code (see above). Returns the exit code.
int run_main(CLI::App& app, int argc, const char* const* argv, const std::function<int()>& body);

}  // namespace gw::config
