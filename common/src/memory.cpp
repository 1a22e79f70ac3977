#include "gw/common/memory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "gw/common/error.hpp"

namespace gw {

std::optional<double> available_memory() {
  std::optional<double> avail;
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string key;
    double kib = 0;
    if (s >> key >> kib && key == "MemAvailable:") avail = kib * 1024.0;
  }
  // A limit of one's own (a share of a cluster node, or tests that must not depend on the host).
  if (const char* env = std::getenv("GW_MEMORY_LIMIT"); env && *env) {
    char* end = nullptr;
    const double limit = std::strtod(env, &end);
    if (end == env || *end != '\0' || !(limit > 0))
      throw InputError(fmt::format("GW_MEMORY_LIMIT = '{}' is not a positive number of bytes", env));
    avail = avail ? std::min(*avail, limit) : limit;
  }
  return avail;
}

void require_memory(double bytes, const std::string& what) {
  const auto avail = available_memory();
  if (!avail || !(bytes > *avail)) return;
  throw InputError(fmt::format("{} needs about {:.3g} GB of memory; this machine has {:.3g} GB available "
                               "(MemAvailable in /proc/meminfo, or GW_MEMORY_LIMIT)",
                               what, bytes / 1e9, *avail / 1e9));
}

}  // namespace gw
