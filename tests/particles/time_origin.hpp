#pragma once
// The systems of the time-origin tests: the elastic-atmosphere column (60 elastic disks on a
// thermal floor at T0 = 30, open top) and vibrated beds whose drive period is exactly 1/2.
#include <cstdint>

#include "helpers.hpp"

namespace gw::particles::test {

/// data/cases/elastic-atmosphere.toml: l_x = 5 periodic, F = 12 (60 disks), T0 = 30, r = 1.
inline SystemParams<2> elastic_atmosphere() {
  auto p = bed<2>(5.0, WallSpec{WallKind::Thermal, 1.0, 30.0});
  p.seed = 11;
  return p;
}

/// Numerical repairs of a run: the engine's counters of round-off fixes (docs/particles.md).
inline std::uint64_t repairs(const Statistics& s) {
  return s.overlapped_pairs + s.receding_pairs + s.receding_walls + s.wall_speed_floor + s.floor_repairs;
}

}  // namespace gw::particles::test
