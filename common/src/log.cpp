#include "gw/common/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "gw/common/error.hpp"

namespace gw::log {

spdlog::logger& get() {
  static std::shared_ptr<spdlog::logger> logger = [] {
    auto l = spdlog::stderr_color_mt("gw");
    l->set_pattern("[%l] %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *logger;
}

void set_level(std::string_view level) {
  auto lvl = spdlog::level::from_str(std::string(level));
  // from_str maps unknown names to "off"; only accept "off" when asked for explicitly.
  if (lvl == spdlog::level::off && level != "off") {
    throw InputError("unknown log level '" + std::string(level) +
                     "' (expected trace, debug, info, warn, error or off)");
  }
  get().set_level(lvl);
}

}  // namespace gw::log
