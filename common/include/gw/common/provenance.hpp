#pragma once
// Provenance carried by every output file: enough to reproduce the result.
#include <cstdint>
#include <string>

namespace gw {

struct Provenance {
  std::string source;        // "particles", "continuum", "comparison", ...
  std::string case_name;     // e.g. "leidenfrost"
  std::string case_toml;     // the fully resolved case, as TOML text
  std::uint64_t seed = 0;
  std::string program;       // executable that produced the file
  std::string version;       // gw::version()
  std::string git_commit;    // gw::git_commit()
  std::string created;       // ISO 8601 UTC time of creation
  std::string command_line;  // argv joined by spaces
};

/// Provenance with version, commit and creation time filled in.
Provenance make_provenance(std::string source, std::string program);

/// Current UTC time as "YYYY-MM-DDTHH:MM:SSZ".
std::string utc_now_iso8601();

/// argv joined with spaces (arguments containing spaces are single-quoted).
std::string join_command_line(int argc, const char* const* argv);

}  // namespace gw
