#pragma once
#include <string_view>

namespace gw {
std::string_view version();     // project version, e.g. "0.1.0"
std::string_view git_commit();  // commit the binary was built from, "-dirty" if modified
}  // namespace gw
