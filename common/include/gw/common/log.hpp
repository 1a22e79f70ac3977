#pragma once
// The one logger of the workbench: levels, stderr, never stdout (stdout is for results).
#include <spdlog/spdlog.h>
#include <string_view>

namespace gw::log {

/// Level names: trace, debug, info, warn, error, off. Throws gw::InputError on an unknown name.
void set_level(std::string_view level);
spdlog::logger& get();

template <class... Args>
void info(spdlog::format_string_t<Args...> fmt, Args&&... args) { get().info(fmt, std::forward<Args>(args)...); }
template <class... Args>
void warn(spdlog::format_string_t<Args...> fmt, Args&&... args) { get().warn(fmt, std::forward<Args>(args)...); }
template <class... Args>
void debug(spdlog::format_string_t<Args...> fmt, Args&&... args) { get().debug(fmt, std::forward<Args>(args)...); }
template <class... Args>
void error(spdlog::format_string_t<Args...> fmt, Args&&... args) { get().error(fmt, std::forward<Args>(args)...); }

}  // namespace gw::log
