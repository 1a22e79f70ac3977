// Convection intensity C of an x-z map and the critical shaking strength S* of a C(S) curve.
#include "gw/analysis/convection.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>

#include "gw/common/error.hpp"

namespace gw::analysis {

namespace {

/// int_lo^hi f(x; m) dx by GSL QAGS to 1e-12 relative; throws gw::Error naming `what` on failure.
double integrate(double (*f)(double x, void* m), double m, double lo, double hi, const std::string& what) {
  gsl_function g;
  g.function = f;
  g.params = &m;
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(256);
  double result = 0.0, abserr = 0.0;
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  const int status = gsl_integration_qags(&g, lo, hi, 1e-14, 1e-12, 256, w, &result, &abserr);
  gsl_set_error_handler(old);
  gsl_integration_workspace_free(w);
  if (status != GSL_SUCCESS) throw Error(fmt::format("{}: {}", what, gsl_strerror(status)));
  return result;
}

/// Throws gw::Error naming `what` if the map's arrays do not match its nx x nz cells.
void check_map(const XZMapView& m, const char* what) {
  const std::size_t cells = m.nx * m.nz;
  if (m.nx == 0 || m.nz == 0 || m.x_centres.size() != m.nx || m.z_centres.size() != m.nz || m.vz.size() != cells ||
      m.packing.size() != cells || (!m.vz_error.empty() && m.vz_error.size() != cells))
    throw Error(fmt::format("{}: the map's arrays do not match its {} x {} cells", what, m.nx, m.nz));
}

/// A row enters C and the rolls' amplitude when every cell has packing >= min_packing and a v_z.
bool row_qualifies(const XZMapView& m, std::size_t iz, double min_packing) {
  for (std::size_t ix = 0; ix < m.nx; ++ix) {
    const std::size_t k = iz * m.nx + ix;
    if (!(std::isfinite(m.packing[k]) && m.packing[k] >= min_packing && std::isfinite(m.vz[k]))) return false;
  }
  return true;
}

/// E[max over `modes` independent standard normals of |b|], by quadrature: P(max |b| <= x) =
/// (2 Phi(x) - 1)^modes, so E = int_0^inf 1 - (2 Phi(x) - 1)^modes dx (negligible beyond 14).
double expected_abs_normal_maximum(std::size_t modes) {
  const auto f = [](double x, void* m) {
    return 1.0 - std::pow(2.0 * gsl_cdf_ugaussian_P(x) - 1.0, *static_cast<double*>(m));
  };
  return integrate(f, static_cast<double>(modes), 0.0, 14.0, fmt::format("expected_abs_normal_maximum({})", modes));
}

/// The sum of the squared cell errors of row iz (0 without errors).
double row_error2(const XZMapView& m, std::size_t iz) {
  if (m.vz_error.empty()) return 0.0;
  double e2 = 0.0;
  for (std::size_t ix = 0; ix < m.nx; ++ix) e2 += m.vz_error[iz * m.nx + ix] * m.vz_error[iz * m.nx + ix];
  return e2;
}

/// A coarse-grained x-z map as a view, with the centres it points into.
struct FieldSetMap {
  std::vector<double> x_centres, z_centres;
  XZMapView view;
  FieldSetMap(const fields::FieldSet& xz, const char* what) {
    if (xz.grid.dimension() != 2) throw Error(fmt::format("{}: needs an x-z map (2D grid)", what));
    const auto& vz = xz.at(fields::names::velocity_z);
    x_centres = xz.grid.x_centres();
    z_centres = xz.grid.z_centres();
    view = {xz.grid.nx(), xz.grid.nz(), x_centres, z_centres, vz.value, vz.error,
            xz.at(fields::names::packing_fraction).value};
  }
};

[[noreturn]] void no_row(const char* what, double min_packing) {
  throw Error(fmt::format("{}: no row has packing fraction >= {} in every cell", what, min_packing));
}

}  // namespace

double expected_normal_maximum(std::size_t n) {
  if (n == 0) throw Error("expected_normal_maximum: needs n >= 1");
  if (n == 1) return 0.0;
  // E = int x n phi(x) Phi(x)^(n-1) dx; the integrand is below 1e-30 outside |x| < 14 for any n
  // up to 1e12, so a finite range is exact to double precision.
  const auto f = [](double x, void* p) {
    const double m = *static_cast<double*>(p);
    return x * m * gsl_ran_ugaussian_pdf(x) * std::pow(gsl_cdf_ugaussian_P(x), m - 1.0);
  };
  return integrate(f, static_cast<double>(n), -14.0, 14.0, fmt::format("expected_normal_maximum({})", n));
}

ConvectionIntensity convection_intensity(const fields::FieldSet& xz, double min_packing) {
  const FieldSetMap map(xz, "convection_intensity");
  const auto ci = convection_intensity(map.view, min_packing);
  if (ci.rows_used == 0) no_row("convection_intensity", min_packing);
  return ci;
}

ConvectionIntensity convection_intensity(const XZMapView& m, double min_packing) {
  check_map(m, "convection_intensity");
  const std::size_t nx = m.nx, nz = m.nz;
  const auto& vz = m.vz;
  ConvectionIntensity best;
  const double e_n = m.vz_error.empty() ? 0.0 : expected_normal_maximum(nx);
  for (std::size_t iz = 0; iz < nz; ++iz) {
    if (!row_qualifies(m, iz, min_packing)) continue;
    std::size_t hi = 0, lo = 0;
    for (std::size_t ix = 0; ix < nx; ++ix) {
      const std::size_t k = iz * nx + ix;
      if (vz[k] > vz[iz * nx + hi]) hi = ix;
      if (vz[k] < vz[iz * nx + lo]) lo = ix;
    }
    ++best.rows_used;
    best.noise = std::max(best.noise, e_n * std::sqrt(row_error2(m, iz) / static_cast<double>(nx)));
    const double c = 0.5 * (vz[iz * nx + hi] - vz[iz * nx + lo]);
    if (best.rows_used == 1 || c > best.C) {
      best.C = c;
      best.z = m.z_centres[iz];
      best.x_up = m.x_centres[hi];
      best.x_down = m.x_centres[lo];
      const double eh = m.vz_error.empty() ? 0.0 : m.vz_error[iz * nx + hi];
      const double el = m.vz_error.empty() ? 0.0 : m.vz_error[iz * nx + lo];
      best.error = 0.5 * std::sqrt(eh * eh + el * el);
    }
  }
  return best;
}

RollAmplitude roll_amplitude(const XZMapView& m, double min_packing, double x0, double lx, std::size_t modes) {
  if (modes == 0) throw Error("roll_amplitude: needs at least one mode");
  if (!(lx > 0)) throw Error(fmt::format("roll_amplitude: box length {} (needs > 0)", lx));
  check_map(m, "roll_amplitude");
  const std::size_t nx = m.nx, nz = m.nz;
  const double n = static_cast<double>(nx);
  const double e_modes = m.vz_error.empty() ? 0.0 : expected_abs_normal_maximum(modes);
  RollAmplitude best;
  for (std::size_t iz = 0; iz < nz; ++iz) {
    if (!row_qualifies(m, iz, min_packing)) continue;
    ++best.rows_used;
    for (std::size_t mode = 1; mode <= modes; ++mode) {
      double b = 0.0, var = 0.0;
      for (std::size_t ix = 0; ix < nx; ++ix) {
        const double c = std::cos(std::numbers::pi * static_cast<double>(mode) * (m.x_centres[ix] - x0) / lx);
        b += m.vz[iz * nx + ix] * c;
        if (!m.vz_error.empty()) var += m.vz_error[iz * nx + ix] * m.vz_error[iz * nx + ix] * c * c;
      }
      b *= 2.0 / n;
      if (std::abs(b) > best.amplitude || (best.rows_used == 1 && mode == 1)) {
        best.amplitude = std::abs(b);
        best.error = 2.0 / n * std::sqrt(var);
        best.z = m.z_centres[iz];
        best.mode = mode;
      }
    }
    // sigma_row sqrt(2 / n) per mode
    best.noise = std::max(best.noise, e_modes * std::sqrt(2.0 * row_error2(m, iz)) / n);
  }
  return best;
}

RollAmplitude roll_amplitude(const fields::FieldSet& xz, double min_packing, std::size_t modes) {
  const FieldSetMap map(xz, "roll_amplitude");
  const auto& xe = xz.grid.x_edges;
  const auto r = roll_amplitude(map.view, min_packing, xe.front(), xe.back() - xe.front(), modes);
  if (r.rows_used == 0) no_row("roll_amplitude", min_packing);
  return r;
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
