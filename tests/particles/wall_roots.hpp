#pragma once
// Shared by the root-finder tests of the vibrated floor (test_vibration.cpp) and of the moving lid
// (test_lid.cpp): the same free flight against the same wall motion, seen from the two sides.
#include <cstdint>
#include <limits>
#include <vector>

#include "gw/particles/vibration.hpp"

namespace gw::particles::test {

/// The particle's side of the moving wall: above the floor, or below the lid of a closed box.
enum class WallSide { floor, lid };

inline double side_sign(WallSide side) { return side == WallSide::floor ? 1.0 : -1.0; }

/// The gap particle - wall at t0 + s, positive while the particle is on its side, for a particle
/// at height h (its lower surface for the floor, its upper surface for the lid, relative to the
/// wall's rest level) with velocity v at t0.
inline double wall_gap(const vibration::FloorMotion& f, WallSide side, double t0, double h, double v, double g,
                       double s) {
  return side_sign(side) * (h + v * s - 0.5 * g * s * s - f.position(t0 + s));
}

/// Dense brute-force scan of [t0, t0 + span] at n + 1 points: the first time at which the gap is
/// <= -depth (a penetration the finder must have caught before). Infinity if none.
inline double first_penetration(const vibration::FloorMotion& f, WallSide side, double t0, double h, double v,
                                double g, double span, double depth, int n) {
  for (int k = 0; k <= n; ++k) {
    const double s = span * k / n;
    if (wall_gap(f, side, t0, h, v, g, s) <= -depth) return t0 + s;
  }
  return std::numeric_limits<double>::infinity();
}

struct FlightStart {
  double t0, h, v;
};

/// Adversarial starts on the particle's side of the wall: 300 ordinary throws (from up to 3A away
/// from the wall, v = 4 (U - 0.5) against the floor; against the lid v = 4 (U - 0.3), mostly
/// upward, some too slow to arrive), then near-tangent paths touching the wall at t* = t0 + s*
/// with offsets 1e-9 into the wall, 1e-9 short of it and 0 (kept if they start on their side).
/// A fixed-seed generator: the same seed gives the same starts.
inline std::vector<FlightStart> adversarial_starts(const vibration::FloorMotion& f, WallSide side, double g,
                                                   unsigned seed) {
  const double sgn = side_sign(side);
  const double v_shift = side == WallSide::floor ? 0.5 : 0.3;
  std::vector<FlightStart> out;
  std::uint64_t state = seed;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1p-53;
  };
  const double A = f.amplitude(), T = f.period();
  for (int k = 0; k < 300; ++k) {
    const double t0 = 100 * uniform();
    out.push_back({t0, f.position(t0) + sgn * 3 * A * uniform() * uniform(), 4 * (uniform() - v_shift)});
  }
  for (int k = 0; k < 300; ++k) {
    // Tangent to the wall at t*, offset by delta: h(t*) = z_w(t*) + delta, v(t*) = u_w(t*).
    const double t0 = 100 * uniform(), s_star = T * (0.05 + 2 * uniform());
    const double ts = t0 + s_star;
    const double delta = sgn * ((k % 3 == 0) ? -1e-9 : (k % 3 == 1) ? 1e-9 : 0.0);
    const double vs = f.velocity(ts), hs = f.position(ts) + delta;
    // Back-propagate the free flight to t0.
    const double v0 = vs + g * s_star, h0 = hs - v0 * s_star + 0.5 * g * s_star * s_star;
    if (wall_gap(f, side, t0, h0, v0, g, 0) > 0) out.push_back({t0, h0, v0});
  }
  return out;
}

}  // namespace gw::particles::test
