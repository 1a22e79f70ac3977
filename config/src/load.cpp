// Finding cases: by path, or by name in <data_dir>/cases/.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

#include "gw/common/error.hpp"
#include "gw/config/case.hpp"

#if !defined(GW_DEFAULT_DATA_DIR) || !defined(GW_DATA_INSTALL_SUBDIR)
#error "GW_DEFAULT_DATA_DIR (the source tree's data/) and GW_DATA_INSTALL_SUBDIR must be defined by the build"
#endif

namespace gw::config {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("GW_DATA_DIR"); env && *env) return env;
  // An installed program finds the data relative to itself (<prefix>/bin/x ->
  // <prefix>/share/granular-workbench), so an installed tree can be moved.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / GW_DATA_INSTALL_SUBDIR;
    if (std::filesystem::is_directory(installed / "cases", ec)) return installed;
  }
  return GW_DEFAULT_DATA_DIR;
}

std::vector<std::string> list_cases() {
  std::vector<std::string> names;
  const auto dir = data_dir() / "cases";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".toml") {
      names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::filesystem::path resolve_case_path(const std::string& name_or_path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(name_or_path, ec)) return name_or_path;
  return data_dir() / "cases" / (name_or_path + ".toml");
}

Case load_case(const std::string& name_or_path, const std::vector<std::string>& sets) {
  if (name_or_path.empty()) throw InputError("no case given (use --case NAME or --case FILE.toml)");
  const auto path = resolve_case_path(name_or_path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    std::string names;
    for (const auto& n : list_cases()) names += (names.empty() ? "" : ", ") + n;
    if (names.empty()) names = "none";
    const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                                 std::filesystem::path(name_or_path).extension() == ".toml";
    if (looks_like_path) {
      throw InputError(fmt::format("{}: no such case file (available cases in {}: {})", name_or_path,
                                   (data_dir() / "cases").string(), names));
    }
    throw InputError(fmt::format("unknown case '{}': no file of that name and no {} (available cases: {})",
                                 name_or_path, path.string(), names));
  }
  return load_case_file(path, sets);
}

}  // namespace gw::config
