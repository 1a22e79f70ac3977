#pragma once
// Shared set-ups for the particle tests.
#include <cmath>

#include "gw/particles/initial_state.hpp"
#include "gw/particles/simulation.hpp"

namespace gw::particles::test {

template <int D>
SystemParams<D> periodic_box(double side) {
  SystemParams<D> p;
  for (int k = 0; k < D; ++k) {
    p.lo[k] = 0;
    p.hi[k] = side;
    p.walls[k] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  }
  return p;
}

/// Periodic lateral axes of length lx, thermal (or other) floor, open top, gravity 1.
template <int D>
SystemParams<D> bed(double lx, WallSpec floor) {
  SystemParams<D> p;
  for (int k = 0; k < D - 1; ++k) {
    p.lo[k] = 0;
    p.hi[k] = lx;
    p.walls[k] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  }
  p.lo[D - 1] = 0;
  p.hi[D - 1] = 0;
  p.walls[D - 1] = {floor, WallSpec{WallKind::Open}};
  p.gravity = 1.0;
  return p;
}

template <int D>
double kinetic_energy(const Snapshot<D>& s) {
  double e = 0;
  for (std::size_t i = 0; i < s.velocity.size(); ++i)
    for (int k = 0; k < D; ++k) e += 0.5 * s.mass[i] * s.velocity[i][k] * s.velocity[i][k];
  return e;
}

inline double henderson_Z(double f) { return (1 + f * f / 8) / ((1 - f) * (1 - f)); }
inline double carnahan_starling_Z(double e) {
  return (1 + e + e * e - e * e * e) / ((1 - e) * (1 - e) * (1 - e));
}
/// Pair correlation at contact from the equations of state: Z = 1 + 2^(D-1) phi chi.
inline double chi_2d(double f) { return (henderson_Z(f) - 1) / (2 * f); }
inline double chi_3d(double e) { return (carnahan_starling_Z(e) - 1) / (4 * e); }

}  // namespace gw::particles::test
