#pragma once
// Macroscopically equivalent systems with different particle sizes (thesis ch. 5, docs/scaling.md).
//
// A reference system S_1 (usually d = 1) is mapped onto S_d = {d; N, l_x, l_y, r, w_f, A_f} (5.37)
// so that the steady, no-flux hydrodynamic equations (5.22)-(5.23), resp. (6.9) with the closures
// (6.2)-(6.5) for a thermal wall, are unchanged. Everything is expressed in the units of the
// reference: lengths in d_1, time in sqrt(d_1/g), masses in m_1. The laws, with s = d / d_ref:
//   eps = 1 - r^2 -> s^2 eps                     (5.24)
//   A_f -> s A_f,  w_f -> s^(-1/2) w_f          (5.30)-(5.31)
//   N -> s^(-D_e) N (rounded to nearest)         (5.33), D_e = effective dimensionality
//   column: every lateral length -> s * length;  wide box: l_x fixed, l_y -> s l_y (3D)
//   thermal wall: k_B T0 / m unchanged (k_B T0 -> s^D k_B T0 with m -> s^D m, (5.5)-(5.6))
//   velocity cut-off -> s^(1/2) v_min (sec. 5.4: r = 1 below 10^-10 sqrt(g d))
// Invariants: S = A_f^2 w_f^2 / (g d) (5.35), Gamma = A_f w_f^2 / g, F d (from (5.34)).
// Depends only on gw_common and the standard library.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gw::studies::scaling {

/// How the particles gain energy at the base.
enum class Drive {
  vibration,     // the box moves as A_f sin(w_f t) (or bi-parabolically): parameters w_f, A_f
  thermal_wall,  // the base is a wall at temperature T0: parameter T0
};

/// How the container's lateral sizes follow the particle size.
enum class Container {
  column,  // every lateral length scales with d (l_x = l_y = 5d in sec. 5.4): D_e = 1
  wide,    // l_x fixed in absolute units; in 3D l_y scales with d (sec. 5.4): D_e = 2
};

std::string to_string(Drive drive);
std::string to_string(Container container);

/// One system of a scaling family. Units: lengths in d_1, time in sqrt(d_1/g), masses in m_1.
struct System {
  int dimension = 2;       // 2 (disks) or 3 (spheres)
  double d = 1.0;          // particle diameter
  std::int64_t N = 0;      // number of particles
  double lx = 0.0;         // base width
  double ly = 0.0;         // base depth (3D only; ignored and left 0 in 2D)
  double r = 1.0;          // normal restitution of particle-particle collisions
  Container container = Container::column;
  Drive drive = Drive::vibration;
  double w_f = 0.0;        // vibration: angular frequency [sqrt(g/d_1)]
  double A_f = 0.0;        // vibration: amplitude [d_1]
  double T0 = 0.0;         // thermal wall: k_B T0 / m [g d_1], invariant. The dynamics of equal
                           // particles does not depend on their mass, so an engine with m = 1
                           // takes this value as its T0; k_B T0 itself is mass(s) * T0 [m_1 g d_1]
  double v_min = 0.0;      // collisions slower than this (relative normal speed) are elastic
                           // [sqrt(g d_1)]; 0 disables the cut-off

  // Filled in by the generator; ignored on input (a hand-made reference may leave them empty).
  double N_exact = 0.0;            // N as given by (5.33) before rounding to an integer
  std::vector<std::string> notes;  // warnings for the user (e.g. how N was rounded)
};

/// eps = 1 - r^2, computed as (1 - r)(1 + r) to keep its relative precision for r near 1.
double eps(const System& s);
/// Effective dimensionality D_e of the container (5.33): the number of directions (height
/// included) whose extent does not scale with d.
int effective_dimension(const System& s);
/// Particle mass in units of m_1 for a reference with d = 1: d^D, so that the material density
/// rho_p stays the same (5.5; d^2 for disks).
double mass(const System& s);
/// Filling F = number of monolayers: N d / l_x (2D, sec. 6.2), N d^2 / (l_x l_y) (3D); [F]_d = d^-1
/// (5.34), so F d (the bed height in d_1) is invariant.
double filling(const System& s);
/// Shaking strength S = A_f^2 w_f^2 / (g d) (5.35), invariant. 0 for a thermal wall.
double shaking_strength(const System& s);
/// Dimensionless peak acceleration Gamma = A_f w_f^2 / g, also invariant. 0 for a thermal wall.
double peak_acceleration(const System& s);
/// The largest diameter for which r stays real: d_ref (1 - r_ref^2)^(-1/2) (sec. 5.4);
/// +infinity for an elastic reference.
double max_diameter(const System& ref);

/// Checks a system's parameters; throws gw::InputError naming the bad one.
void validate(const System& s);

/// The system equivalent to `ref` with diameter d (same units as ref.d). Throws gw::InputError
/// if d <= 0, d > max_diameter(ref) (r would be imaginary; the thesis says "negative"), or N
/// rounds to zero or is too large to simulate. A non-integer N is rounded to the nearest integer
/// and a note says by how much F changes.
System rescale(const System& ref, double d);

/// rescale() for every diameter of `ds` (in the units of ref.d; the reference has d = 1).
std::vector<System> equivalent_systems(const System& ref, const std::vector<double>& ds);

/// Parses a comma-separated list of diameters, each a decimal number or a fraction p/q, e.g.
/// "1,1/2,1/4,0.125". Throws gw::InputError for an empty list or token, a token that is not a
/// number, a zero denominator, a non-positive or non-finite value, or a repeated value.
std::vector<double> parse_d_list(std::string_view list);

/// Expected number of events of s relative to ref for the same simulated time (in sqrt(d_1/g)):
/// (N / N_ref) (d_ref / d). Every kind of event (collisions, cell crossings) happens per particle
/// at a rate ~ speed / length ~ 1/d, because speeds are invariant and lengths (mean free path,
/// cell size) scale with d.
double relative_events(const System& s, const System& ref);
/// Expected CPU time relative to ref: relative_events times log2(N) / log2(N_ref) (the event
/// queue costs O(log N) per event).
double relative_cost(const System& s, const System& ref);

/// Plain-text table for the terminal: one row per system with every parameter, N, the invariants
/// and the expected run cost relative to `ref`, followed by the notes of every system.
std::string format_table(const System& ref, const std::vector<System>& systems);

}  // namespace gw::studies::scaling
