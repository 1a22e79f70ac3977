#pragma once
// Refusing runs that cannot fit in memory before allocating (a clear message instead of
// std::bad_alloc or the out-of-memory killer, minutes into a run).
#include <optional>
#include <string>

namespace gw {

/// Bytes a new allocation can have now without swapping (MemAvailable of /proc/meminfo), at
/// most $GW_MEMORY_LIMIT (bytes) where that is set; nullopt where both are unknown.
std::optional<double> available_memory();

/// Throws gw::InputError "<what> needs about X GB of memory; this machine has Y GB available"
/// when `bytes` exceeds the available memory (never where it is unknown, never for NaN bytes:
/// callers check their inputs first).
void require_memory(double bytes, const std::string& what);

}  // namespace gw
