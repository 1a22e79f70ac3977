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

Onset critical_strength(const std::vector<double>& S, const std::vector<double>& C, const std::vector<double>& Ce,
                        double threshold) {
  const std::size_t n = S.size();
  if (n < 2 || C.size() != n || Ce.size() != n)
    throw Error("critical_strength: need at least two (S, C, error) triples");
  for (std::size_t i = 1; i < n; ++i)
    if (!(S[i] > S[i - 1])) throw Error("critical_strength: S must be strictly increasing");
  Onset o;
  o.threshold = std::isfinite(threshold)
                    ? threshold
                    : 0.5 * (*std::min_element(C.begin(), C.end()) + *std::max_element(C.begin(), C.end()));
  for (std::size_t i = 1; i < n; ++i) {
    const double ca = C[i - 1], cb = C[i];
    if (!(ca < o.threshold && cb >= o.threshold)) continue;
    const double dS = S[i] - S[i - 1], dC = cb - ca;
    o.S_star = S[i - 1] + (o.threshold - ca) * dS / dC;
    // dS*/dC_a = dS (C_th - C_b) / dC^2, dS*/dC_b = -dS (C_th - C_a) / dC^2.
    const double ga = dS * (o.threshold - cb) / (dC * dC), gb = -dS * (o.threshold - ca) / (dC * dC);
    o.error = std::sqrt(ga * ga * Ce[i - 1] * Ce[i - 1] + gb * gb * Ce[i] * Ce[i]);
    o.found = true;
    break;
  }
  return o;
}

}  // namespace gw::analysis
