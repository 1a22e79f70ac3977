// Convection intensity C of an x-z map and the critical shaking strength S* of a C(S) curve.
#include "gw/analysis/convection.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "gw/common/error.hpp"

namespace gw::analysis {

ConvectionIntensity convection_intensity(const fields::FieldSet& xz, double min_packing) {
  if (xz.grid.dimension() != 2) throw Error("convection_intensity: needs an x-z map (2D grid)");
  const auto& vz = xz.at(fields::names::velocity_z);
  const auto& phi = xz.at(fields::names::packing_fraction);
  const std::size_t nx = xz.grid.nx(), nz = xz.grid.nz();
  const auto zc = xz.grid.z_centres();
  const auto xc = xz.grid.x_centres();
  ConvectionIntensity best;
  bool any = false;
  for (std::size_t iz = 0; iz < nz; ++iz) {
    bool ok = true;
    std::size_t hi = 0, lo = 0;
    for (std::size_t ix = 0; ix < nx && ok; ++ix) {
      const std::size_t k = iz * nx + ix;
      ok = std::isfinite(phi.value[k]) && phi.value[k] >= min_packing && std::isfinite(vz.value[k]);
      if (!ok) break;
      if (vz.value[k] > vz.value[iz * nx + hi]) hi = ix;
      if (vz.value[k] < vz.value[iz * nx + lo]) lo = ix;
    }
    if (!ok) continue;
    ++best.rows_used;
    const double c = 0.5 * (vz.value[iz * nx + hi] - vz.value[iz * nx + lo]);
    if (!any || c > best.C) {
      any = true;
      best.C = c;
      best.z = zc[iz];
      best.x_up = xc[hi];
      best.x_down = xc[lo];
      const double eh = vz.error.empty() ? 0.0 : vz.error[iz * nx + hi];
      const double el = vz.error.empty() ? 0.0 : vz.error[iz * nx + lo];
      best.error = 0.5 * std::sqrt(eh * eh + el * el);
    }
  }
  if (!any)
    throw Error(fmt::format("convection_intensity: no row has packing fraction >= {} in every cell", min_packing));
  return best;
}

Onset critical_strength(const std::vector<double>& S, const std::vector<double>& y, const std::vector<double>& ye,
                        double threshold) {
  const std::size_t n = S.size();
  if (n < 2 || y.size() != n || ye.size() != n)
    throw Error("critical_strength: need at least two (S, y, error) triples");
  for (std::size_t i = 1; i < n; ++i)
    if (!(S[i] > S[i - 1])) throw Error("critical_strength: S must be strictly increasing");
  if (!std::isfinite(threshold)) throw Error("critical_strength: the threshold must be finite");
  Onset o;
  o.threshold = threshold;
  for (std::size_t i = 1; i < n; ++i) {
    const double ya = y[i - 1], yb = y[i];
    if (!(ya < threshold && yb >= threshold)) continue;
    const double dS = S[i] - S[i - 1], dy = yb - ya;
    o.S_star = S[i - 1] + (threshold - ya) * dS / dy;
    // dS*/dy_a = dS (y_th - y_b) / dy^2, dS*/dy_b = -dS (y_th - y_a) / dy^2.
    const double ga = dS * (threshold - yb) / (dy * dy), gb = -dS * (threshold - ya) / (dy * dy);
    o.statistical_error = std::sqrt(ga * ga * ye[i - 1] * ye[i - 1] + gb * gb * ye[i] * ye[i]);
    o.S_lo = S[i - 1];
    o.S_hi = S[i];
    o.grid_error = dS / std::sqrt(12.0);
    o.error = std::hypot(o.statistical_error, o.grid_error);
    o.found = true;
    break;
  }
  return o;
}

}  // namespace gw::analysis
