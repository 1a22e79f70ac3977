#pragma once
// A vibrated floor seen by the continuum: its motion (the drive shapes of the particle engine,
// docs/models/drive-shapes/) and the momentum and energy fluxes of particle-floor collisions
// (docs/models/bottom-walls/moving-floor-sine.md derives them).
//
// Kinetics: the gas arriving at the floor is the lower half of a Maxwellian at temperature T
// (per degree of freedom, s^2 = T/m) with the number density n_in of the incoming particles; the
// floor moves at velocity W relative to the gas and reflects a particle of normal velocity v < W
// to v' = W - e (v - W) (restitution e relative to the floor). Per unit area and time, with
// x = W/s and the standard normal density phi and distribution Phi,
//   collisions  Gamma = n_in s J1(x)
//   momentum    F = (1 + e) m n_in s^2 J2(x)                       (force on the gas, upward)
//   energy      Q = W F - (1 - e^2) (m/2) n_in s^3 J3(x)           (into the gas, gas frame)
//   J_k(x) = int_{-inf}^{x} (x - xi)^k phi(xi) d xi:  J1 = x Phi + phi,  J2 = (1 + x^2) Phi + x phi,
//   J3 = (x^3 + 3x) Phi + (x^2 + 2) phi.
// n_in is fixed by the floor at rest: F(0) = (1 + e) n_in T / 2 must carry the pressure p of the
// gas at the floor (for an elastic floor n_in = p/T is the contact density of the wall theorem).
// Then F = 2 p J2(x) and Q = p s [2 x J2(x) - (1 - e) J3(x)].
// Small |x|, elastic floor: Q = p W + (4/sqrt(2 pi)) p W^2 / s + O(W^3); p W is the floor's work,
// zero over a period, the W^2 term is the heating: averaged over a sine of velocity amplitude u,
// <Q> = sqrt(2/pi) n u^2 sqrt(m T), the form n u^2 sqrt(2 m T) of thesis eq. (5.29) (saw-tooth
// drive, u the "typical" floor velocity) with the coefficient of a sine.
namespace gw::continuum {

enum class FloorShape { sine, biparabolic };

/// Motion of the floor: z_w(t) = A sin(w t), or the thesis' bi-parabolic curve with the same phase
/// (z_w = s (8A/T) tau (1 - 2 tau/T) on each half period, s = +1 on the first, -1 on the second,
/// T = 2 pi/w; particles/include/gw/particles/vibration.hpp). restitution: e of particle-floor
/// collisions, relative to the floor's velocity.
struct FloorDrive {
  FloorShape shape = FloorShape::sine;
  double amplitude = 0.0;   // A
  double frequency = 0.0;   // angular frequency w
  double restitution = 1.0;

  double period() const;
  double position(double t) const;
  double velocity(double t) const;
  /// The first time after t at which the velocity has a kink (the bi-parabolic curve's turning
  /// points at the multiples of half a period; the velocity is continuous there, its slope
  /// changes sign); +inf for the sine. A kink closer to t than kKinkTolerance half periods (a
  /// time computed another way, k T/20 for k T/2) counts as at t, not after it.
  double next_kink(double t) const;
  static constexpr double kKinkTolerance = 1e-9;
  /// max |V|: A w (sine), 4 A w / pi (bi-parabolic).
  double velocity_amplitude() const;
  /// <V^2> over a period: (A w)^2 / 2 (sine), (4 A w / pi)^2 / 3 (bi-parabolic).
  double mean_square_velocity() const;
};

struct FloorFluxes {
  double collisions = 0.0;  // Gamma, particle-floor collisions per unit area and time
  double force = 0.0;       // F, momentum per unit area and time into the gas (upward)
  double heat = 0.0;        // Q, energy per unit area and time into the gas (gas frame)
};

/// Fluxes of a floor moving at W relative to the gas at the floor (pressure p > 0, temperature
/// T > 0, particle mass m, restitution e), see the header comment.
FloorFluxes floor_fluxes(double W, double p, double T, double m, double e);

/// The heat Q averaged over one period of the drive at a fixed gas state (the time-averaged flux
/// of a fixed wall): Gauss-Legendre over the uniform velocity distribution of the bi-parabolic
/// floor, the trapezoidal rule in the phase for the sine (both exact to round-off).
double mean_floor_heat(const FloorDrive& floor, double p, double T, double m);

}  // namespace gw::continuum
