#include "gw/compare/units.hpp"

#include <array>
#include <cmath>
#include <string_view>
#include <variant>
#include <vector>

#include <fmt/format.h>

#include "gw/common/error.hpp"

namespace gw::compare::units {

namespace {

/// Integer power by repeated multiplication: exact for the powers of two the tests use, and free
/// of pow()'s last-bit differences between platforms.
double ipow(double x, int k) {
  double r = 1.0;
  const int n = k < 0 ? -k : k;
  for (int i = 0; i < n; ++i) r *= x;
  return k < 0 ? 1.0 / r : r;
}

/// How many axis letters follow a pattern's prefix: none (exact name), one (vectors, e.g.
/// velocity_z) or two (tensors, e.g. stress_xz).
enum class Suffix { none, vector, tensor };

/// One table row. Exponents of length may depend on D: length = length_fixed + length_per_D * D.
struct Row {
  std::string_view name;  // exact name, or the prefix up to and including '_' for vectors/tensors
  Suffix suffix;
  int length_fixed, length_per_D, mass, time;
};

// THE table. Fields of the coarse-grainer (coarsegrain/src/coarse_grainer.cpp, cell_fields) and the
// canonical names of gw/fields/field_set.hpp. Energy per volume: M L^(2-D) T^-2; energy flux:
// M L^(3-D) T^-3; dissipation (energy per volume per time): M L^(2-D) T^-3.
constexpr std::array kTable{
    Row{"number_density", Suffix::none, 0, -1, 0, 0},
    Row{"mass_density", Suffix::none, 0, -1, 1, 0},
    Row{"packing_fraction", Suffix::none, 0, 0, 0, 0},
    Row{"mach_number", Suffix::none, 0, 0, 0, 0},
    Row{"momentum_density_", Suffix::vector, 1, -1, 1, -1},
    Row{"momentum_flux_", Suffix::tensor, 2, -1, 1, -2},
    Row{"kinetic_energy_density", Suffix::none, 2, -1, 1, -2},
    Row{"energy_flux_", Suffix::vector, 3, -1, 1, -3},
    Row{"collisional_stress_", Suffix::tensor, 2, -1, 1, -2},
    Row{"collisional_energy_flux_", Suffix::vector, 3, -1, 1, -3},
    Row{"dissipation", Suffix::none, 2, -1, 1, -3},
    Row{"velocity_", Suffix::vector, 1, 0, 0, -1},
    Row{"temperature", Suffix::none, 2, 0, 1, -2},
    Row{"temperature_", Suffix::tensor, 2, 0, 1, -2},
    Row{"kinetic_stress_", Suffix::tensor, 2, -1, 1, -2},
    Row{"stress_", Suffix::tensor, 2, -1, 1, -2},
    Row{"pressure", Suffix::none, 2, -1, 1, -2},
    Row{"kinetic_pressure", Suffix::none, 2, -1, 1, -2},
    Row{"collisional_pressure", Suffix::none, 2, -1, 1, -2},
    Row{"nT", Suffix::none, 2, -1, 1, -2},
    Row{"kinetic_heat_flux_", Suffix::vector, 3, -1, 1, -3},
    Row{"collisional_heat_flux_", Suffix::vector, 3, -1, 1, -3},
    Row{"heat_flux_", Suffix::vector, 3, -1, 1, -3},
    Row{"sound_speed", Suffix::none, 1, 0, 0, -1},
};

bool is_axes(std::string_view s, std::size_t count, int dimension) {
  if (s.size() != count) return false;
  const std::string_view axes = dimension == 2 ? "xz" : "xyz";
  for (char ch : s)
    if (axes.find(ch) == std::string_view::npos) return false;
  return true;
}

bool matches(const Row& row, std::string_view name, int dimension) {
  switch (row.suffix) {
    case Suffix::none: return name == row.name;
    case Suffix::vector:
    case Suffix::tensor:
      return name.size() > row.name.size() && name.substr(0, row.name.size()) == row.name &&
             is_axes(name.substr(row.name.size()), row.suffix == Suffix::vector ? 1 : 2, dimension);
  }
  return false;
}

// Metadata entries with dimensions (the coarse-grainer's keys); everything else is dimensionless
// or text (counts, kernel names, tau_int in samples, ...) and stays as it is.
struct MetaRow {
  std::string_view key;
  int length_fixed, length_per_D, mass, time;
};
constexpr std::array kMetadata{
    MetaRow{"coarse_graining.bin", 1, 0, 0, 0},
    MetaRow{"coarse_graining.width", 1, 0, 0, 0},
    MetaRow{"coarse_graining.cutoff", 1, 0, 0, 0},
    MetaRow{"coarse_graining.cell_volume", 0, 1, 0, 0},
    MetaRow{"coarse_graining.box_lengths", 1, 0, 0, 0},
    MetaRow{"time.t_start", 0, 0, 0, 1},
    MetaRow{"time.t_end", 0, 0, 0, 1},
    MetaRow{"wall.force_per_base", 2, -1, 1, -2},
    MetaRow{"wall.energy_input_per_base", 3, -1, 1, -3},
};

inline constexpr const char* kScaleKey = "units.particle_scale";

/// Multiplies every number of an attribute by f (strings and integers are left alone).
void scale_attribute(fields::Attribute& a, double f) {
  if (auto* x = std::get_if<double>(&a)) *x *= f;
  if (auto* v = std::get_if<std::vector<double>>(&a))
    for (double& x : *v) x *= f;
}

/// Applies `f(dimensions)` as a multiplier (to_case) or divisor (to_particle) to everything.
fields::FieldSet convert(fields::FieldSet fs, const Scale& s, bool to_case) {
  auto apply = [&](double& x, const Dimensions& dim) {
    x = to_case ? s.to_case(x, dim) : s.to_particle(x, dim);
  };
  for (double& z : fs.grid.z_edges) apply(z, length);
  for (double& x : fs.grid.x_edges) apply(x, length);
  for (auto& f : fs.fields) {
    const auto dim = field_dimensions(f.name, s.dimension);
    if (!dim) {
      throw Error(fmt::format("units: field '{}' has no entry in the unit table (compare/src/units.cpp); "
                              "add its dimensions there instead of passing it through unconverted",
                              f.name));
    }
    for (double& v : f.value) apply(v, *dim);
    for (double& e : f.error) apply(e, *dim);
  }
  for (const auto& row : kMetadata) {
    auto it = fs.metadata.find(std::string(row.key));
    if (it == fs.metadata.end()) continue;
    const Dimensions dim{row.length_fixed + row.length_per_D * s.dimension, row.mass, row.time};
    scale_attribute(it->second, to_case ? s.factor(dim) : 1.0 / s.factor(dim));
  }
  if (to_case) {
    fs.metadata[kScaleKey] = std::vector<double>{s.length, s.mass, s.time};
  } else {
    fs.metadata.erase(kScaleKey);
  }
  return fs;
}

}  // namespace

double Scale::factor(const Dimensions& dim) const {
  return ipow(length, dim.length) * ipow(mass, dim.mass) * ipow(time, dim.time);
}

Scale scale_of(const config::Case& c) {
  Scale s;
  s.dimension = c.system.dimension;
  s.length = c.system.diameter;
  s.mass = c.system.mass;
  s.time = std::sqrt(c.system.diameter / c.system.gravity);
  return s;
}

std::optional<Dimensions> field_dimensions(const std::string& name, int dimension) {
  for (const auto& row : kTable) {
    if (matches(row, name, dimension))
      return Dimensions{row.length_fixed + row.length_per_D * dimension, row.mass, row.time};
  }
  return std::nullopt;
}

fields::FieldSet to_case_units(fields::FieldSet fs, const Scale& s) { return convert(std::move(fs), s, true); }

fields::FieldSet to_particle_units(fields::FieldSet fs, const Scale& s) {
  return convert(std::move(fs), s, false);
}

}  // namespace gw::compare::units
