#include "column_fields.hpp"

#include <utility>

namespace gw::continuum::detail {

void add_column_fields(gw::fields::FieldSet& fs, int dimension, ColumnAverages a, const ColumnDescriptions& d) {
  namespace fn = gw::fields::names;
  const std::string Ds = std::to_string(dimension);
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
  add(fn::number_density, "d^-" + Ds, "cell average of n (exact: mass in the cell / cell height)", false,
      std::move(a.n));
  add(fn::packing_fraction, "1", "phi = n v_D, v_2 = pi d^2/4, v_3 = pi d^3/6", true, std::move(a.phi));
  add(fn::temperature, "m g d", "granular temperature per degree of freedom, density weighted", true,
      std::move(a.T));
  add(fn::nT, "m g d^(1-" + Ds + ")", d.nT, false, std::move(a.nT));
  add(fn::pressure, "m g d^(1-" + Ds + ")", d.pressure, false, std::move(a.p));
  add(fn::heat_flux_z, "m g d sqrt(g d) d^(1-" + Ds + ")", "upward heat flux -kappa dT/dz, cell average", false,
      std::move(a.q));
  add(fn::dissipation, "m g d sqrt(g/d) d^(1-" + Ds + ")", "collisional energy loss per volume and time, cell average",
      false, std::move(a.I));
  add(fn::sound_speed, "sqrt(g d)", "isothermal c = sqrt((dp/drho)_T), thesis (6.6)-(6.7), cell average", true,
      std::move(a.c));
  if (a.u) add(fn::velocity_z, "sqrt(g d)", "vertical velocity, mass weighted (momentum / mass)", true, std::move(*a.u));
  add(fn::mach_number, "1", d.mach, true, std::move(a.M));
}

}  // namespace gw::continuum::detail
