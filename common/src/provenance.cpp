#include "gw/common/provenance.hpp"

#include <ctime>

#include "gw/common/version.hpp"

namespace gw {

std::string utc_now_iso8601() {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Provenance make_provenance(std::string source, std::string program) {
  Provenance p;
  p.source = std::move(source);
  p.program = std::move(program);
  p.version = std::string(version());
  p.git_commit = std::string(git_commit());
  p.created = utc_now_iso8601();
  return p;
}

std::string join_command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (i) out += ' ';
    out += a.find(' ') == std::string::npos ? a : "'" + a + "'";
  }
  return out;
}

}  // namespace gw
