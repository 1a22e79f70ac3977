#include "column_fields.hpp"

#include <utility>

#include "gw/fields/units.hpp"

namespace gw::continuum::detail {

void add_column_fields(gw::fields::FieldSet& fs, int dimension, ColumnAverages a, const ColumnDescriptions& d) {
  namespace fn = gw::fields::names;
  namespace unit = gw::fields::unit;
  const int D = dimension;
  auto add = [&](const char* name, const std::string& units, const std::string& desc, bool derived,
                 std::vector<double> val) {
    gw::fields::Field f;
    f.name = name;
    f.units = units;
    f.description = desc;
    f.derived = derived;
    f.value = std::move(val);
    fs.add(std::move(f));
  };
  add(fn::number_density, unit::number_density(D), "cell average of n (exact: mass in the cell / cell height)", false,
      std::move(a.n));
  add(fn::packing_fraction, unit::dimensionless, "phi = n v_D, v_2 = pi d^2/4, v_3 = pi d^3/6", true, std::move(a.phi));
  add(fn::temperature, unit::temperature, "granular temperature per degree of freedom, density weighted", true,
      std::move(a.T));
  add(fn::nT, unit::energy_density(D), d.nT, false, std::move(a.nT));
  add(fn::pressure, unit::energy_density(D), d.pressure, false, std::move(a.p));
  add(fn::heat_flux_z, unit::energy_flux(D), "upward heat flux -kappa dT/dz, cell average", false,
      std::move(a.q));
  add(fn::dissipation, unit::power_density(D), "collisional energy loss per volume and time, cell average",
      false, std::move(a.I));
  add(fn::sound_speed, unit::velocity, "isothermal c = sqrt((dp/drho)_T), thesis (6.6)-(6.7), cell average", true,
      std::move(a.c));
  if (a.u) add(fn::velocity_z, unit::velocity, "vertical velocity, mass weighted (momentum / mass)", true, std::move(*a.u));
  add(fn::mach_number, unit::dimensionless, d.mach, true, std::move(a.M));
}

}  // namespace gw::continuum::detail
