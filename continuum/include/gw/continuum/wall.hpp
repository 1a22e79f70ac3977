#pragma once
// The kinetic temperature jump of a thermal wall (Knudsen layer), for the "temperature-jump"
// bottom wall of both solvers (docs/models/bottom-walls/temperature-jump.md).
//
// A thermalising (diffuse, fully accommodating) wall at T0 leaves the gas beside it at
//   T_w = T0 + c ell dT/dz |_wall        (z into the gas; c > 0, so a heated gas is colder than T0)
// the Smoluchowski condition. c = d_1 sqrt(pi)/2 with d_1 = 2.4001, the temperature-jump
// coefficient of hard-sphere molecules and diffuse reflection from the linearised Boltzmann
// equation (Y. Sone, T. Ohwada and K. Aoki, Phys. Fluids A 1, 363 (1989); Sone's jump condition
// T - T_w = d_1 k L dT/dn with k = (sqrt(pi)/2) ell/L). ell is the local Enskog mean free path at
// the wall,
//   ell = 1 / (sqrt(2) s_D n chi(n)),   s_2 = 2 d (disks), s_3 = pi d^2 (spheres),
// with chi the closure's pair correlation at contact (Closure::contact_value); in the mass
// coordinate the jump is T_w = T0 - c (n ell) dT/dsigma, and n ell = 1/(sqrt(2) s_D chi) falls to
// zero as the wall layer packs (chi -> inf): the Dirichlet condition T_w = T0 is the dense limit.
// No linearised-Boltzmann value for hard disks is used here: disks take the hard-sphere c per mean
// free path (stated on the model page).
#include <cmath>
#include <numbers>

#include "gw/continuum/closure.hpp"

namespace gw::continuum {

/// d_1 of Sone, Ohwada and Aoki (1989), hard spheres, diffuse reflection.
inline constexpr double kSoneJumpD1 = 2.4001;
/// c = d_1 sqrt(pi)/2 = 2.1270: the jump per Enskog mean free path.
inline constexpr double kTemperatureJumpCoefficient = kSoneJumpD1 * 0.5 * 1.7724538509055160273;  // sqrt(pi)

/// n ell = 1/(sqrt(2) s_D chi(n)) with its n-derivative (d_T = 0): the jump's mass depth per
/// unit base, in sigma units (particles per unit base length / area).
inline Deriv wall_mass_free_path(const Closure& c, const Density& rho) {
  const double d = c.params().diameter;
  const double s = c.params().dimension == 2 ? 2.0 * d : std::numbers::pi * d * d;
  const Deriv chi = c.contact_value(rho);
  const double v = 1.0 / (std::numbers::sqrt2 * s * chi.value);
  return Deriv{v, -v * chi.d_n / chi.value, 0.0};
}

/// The Enskog mean free path ell = (n ell)/n at the wall.
inline double enskog_mean_free_path(const Closure& c, const Density& rho) {
  return wall_mass_free_path(c, rho).value / rho.n;
}

}  // namespace gw::continuum
