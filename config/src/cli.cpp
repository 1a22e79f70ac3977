#include "gw/config/cli.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/version.hpp"

namespace gw::config {

namespace {

std::string program_name(const CLI::App& app) {
  const std::string name = std::filesystem::path(app.get_name()).filename().string();
  return name.empty() ? "gw" : name;
}

std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc() && end == text.data() + text.size()) return value;
  throw CLI::ValidationError("--seed", "'" + text + "': expected an integer from 0 to 18446744073709551615 (2^64 - 1)");
}

CLI::Validator number_above(bool inclusive) {
  return CLI::Validator(
      [inclusive](std::string& text) -> std::string {
        double x = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
        if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(x))
          return "'" + text + "' is not a finite number";
        if (inclusive ? x >= 0 : x > 0) return {};
        return "'" + text + "' must be " + (inclusive ? ">= 0" : "> 0");
      },
      inclusive ? "NONNEGATIVE" : "POSITIVE");
}

}  // namespace

CLI::Validator non_negative_number() { return number_above(true); }
CLI::Validator positive_number() { return number_above(false); }

std::vector<std::string> CommonOptions::overrides() const {
  std::vector<std::string> all = sets;
  if (seed) all.push_back("run.seed=" + std::to_string(*seed));
  return all;
}

Case CommonOptions::load_case() const { return config::load_case(case_name, overrides()); }

std::string closures_override(const std::vector<std::string>& closures) {
  std::string arr;
  for (const auto& cl : closures) arr += (arr.empty() ? "\"" : ", \"") + cl + "\"";
  return "continuum.closures=[" + arr + "]";
}

void add_common_options(CLI::App& app, CommonOptions& options) {
  app.add_option("--case", options.case_name, "case name (data/cases/NAME.toml) or path to a case file")
      ->type_name("NAME|FILE")
      ->capture_default_str();
  app.add_option("--set", options.sets, "override a case key, e.g. --set collision.restitution=0.9 (repeatable)")
      ->type_name("KEY=VALUE")
      ->take_all()
      ->allow_extra_args(false);
  app.add_option("--output", options.output, "output directory")->type_name("DIR")->capture_default_str();
  // Parsed here, not by CLI11: it would wrap "-1" into an unsigned value, and its range message
  // prints the largest double in full.
  app.add_option_function<std::string>(
         "--seed", [&options](const std::string& text) { options.seed = parse_seed(text); },
         "random seed, 0 to 2^64 - 1 (overrides run.seed)")
      ->type_name("N");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->each([](const std::string& level) { log::set_level(level); });
  app.add_flag_callback(
      "--version",
      [&app] {
        std::cout << program_name(app) << ' ' << version() << " (" << git_commit() << ")\n";
        throw CLI::Success();
      },
      "print the program version and git commit, then exit");
}

int run_main(CLI::App& app, int argc, const char* const* argv, const std::function<int()>& body) {
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) return app.exit(e);  // --help prints usage, --version printed already
      std::cerr << program_name(app) << ": error: " << e.what() << "\n"
                << "Run with --help for more information.\n";
      return exit_usage;
    }
    return body();
  } catch (const InputError& e) {
    std::cerr << program_name(app) << ": error: " << e.what() << '\n';
    return exit_usage;
  } catch (const CLI::Error& e) {
    std::cerr << program_name(app) << ": error: " << e.what() << '\n';
    return exit_usage;
  } catch (const std::exception& e) {
    std::cerr << program_name(app) << ": error: " << e.what() << '\n';
    return exit_failure;
  }
}

}  // namespace gw::config
