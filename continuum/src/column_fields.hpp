#pragma once
// Field output shared by the steady and the dynamic solution (internal to gw_continuum): both
// average their native profiles onto a 1D z grid in their own way, then emit the same field set
// with the same names, units and flags, and the same parameter metadata.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gw/fields/field_set.hpp"

namespace gw::continuum::detail {

/// Cell averages on the output grid, one value per grid cell.
struct ColumnAverages {
  std::vector<double> n, phi, T, nT, p, q, I, c;
  std::optional<std::vector<double>> u;  // velocity_z; only a solution that has a flow gives it
  std::vector<double> M;
};

/// The descriptions in which the two solutions differ (how their nT, p and Mach number arise).
struct ColumnDescriptions {
  const char* nT;
  const char* pressure;
  const char* mach;
};

/// Adds number_density, packing_fraction, temperature, nT, pressure, heat_flux_z, dissipation,
/// sound_speed, velocity_z (if given) and mach_number to `fs`, in this order (the file order).
void add_column_fields(gw::fields::FieldSet& fs, int dimension, ColumnAverages averages,
                       const ColumnDescriptions& descriptions);

/// The parameters SteadyParams and DynamicParams share, into the field metadata.
template <class Params>
void put_column_parameters(std::map<std::string, gw::fields::Attribute>& md, const Params& params) {
  md["closure"] = params.closure;
  md["dimension"] = std::int64_t{params.dimension};
  md["diameter"] = params.diameter;
  md["mass"] = params.mass;
  md["gravity"] = params.gravity;
  md["filling"] = params.filling;
  md["restitution"] = params.restitution;
  md["cells"] = std::int64_t{params.cells};
  md["grid_stretch"] = params.grid_stretch;
}

}  // namespace gw::continuum::detail
