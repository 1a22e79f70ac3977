#pragma once
// Unit strings of the field files, in the reduced units (lengths in d, masses in m, gravity g)
// and written out for the system's dimension D (2 or 3): "m g d^-1" for a 2D pressure, never
// "m g d^(1-D)". Particles and continuum both label their fields through these functions, so a
// field of the same name carries the same unit string on both sides.
#include <string>

namespace gw::fields::unit {

inline constexpr const char* dimensionless = "1";
inline constexpr const char* temperature = "m g d";  // energy per degree of freedom
inline constexpr const char* velocity = "(g d)^1/2";

/// d^-D: number density.
std::string number_density(int dimension);
/// m d^-D: mass density.
std::string mass_density(int dimension);
/// m d^-D (g d)^1/2: momentum density.
std::string momentum_density(int dimension);
/// m g d^(1-D): energy per volume, i.e. pressure, stress, nT, kinetic energy density.
std::string energy_density(int dimension);
/// m g d^(1-D) (g d)^1/2: energy flux (heat flux).
std::string energy_flux(int dimension);
/// m g d^-D (g d)^1/2: energy per volume per time (collisional dissipation).
std::string power_density(int dimension);

}  // namespace gw::fields::unit
