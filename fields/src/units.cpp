#include "gw/fields/units.hpp"

#include "gw/common/error.hpp"

namespace gw::fields::unit {
namespace {

/// "d", "d^2", "d^-1", ...: a power of the diameter with the exponent evaluated.
std::string d_power(int k) {
  if (k == 0) return "";
  if (k == 1) return "d";
  return "d^" + std::to_string(k);
}

int checked(int dimension) {
  if (dimension != 2 && dimension != 3)
    throw Error("field units: dimension " + std::to_string(dimension) + " is not 2 or 3");
  return dimension;
}

}  // namespace

std::string number_density(int dimension) { return d_power(-checked(dimension)); }
std::string mass_density(int dimension) { return "m " + number_density(dimension); }
std::string momentum_density(int dimension) { return mass_density(dimension) + " " + velocity; }
std::string energy_density(int dimension) { return "m g " + d_power(1 - checked(dimension)); }
std::string energy_flux(int dimension) { return energy_density(dimension) + " " + velocity; }
std::string power_density(int dimension) { return "m g " + d_power(-checked(dimension)) + " " + velocity; }

}  // namespace gw::fields::unit
