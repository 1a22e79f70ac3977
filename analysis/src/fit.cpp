// Straight lines and power-law fits (in log-log) with GSL's linear least squares.
#include "gw/analysis/fit.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>

#include "gw/common/error.hpp"

namespace gw::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// ln of positive values; throws naming `what` otherwise.
std::vector<double> logs(const std::vector<double>& v, const char* what) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] > 0)) throw Error(std::string("fit_power_law: ") + what + " must be positive");
    out[i] = std::log(v[i]);
  }
  return out;
}

void check_x(const std::vector<double>& x, const std::vector<double>& y, const char* fit = "fit_power_law") {
  if (x.size() != y.size() || x.size() < 2) throw Error(std::string(fit) + ": need at least two (x, y) pairs");
  if (std::all_of(x.begin(), x.end(), [&](double v) { return v == x.front(); }))
    throw Error(std::string(fit) + ": all x are equal");
}

PowerLawFit from_line(double c0, double c1, double cov00, double cov01, double cov11, std::size_t n) {
  PowerLawFit f;
  f.points = n;
  f.exponent = c1;
  f.prefactor = std::exp(c0);
  f.exponent_error = std::sqrt(cov11);
  f.prefactor_error = f.prefactor * std::sqrt(cov00);
  f.covariance = cov01;
  return f;
}

}  // namespace

PowerLawFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y,
                          const std::vector<double>& y_error) {
  check_x(x, y);
  if (y_error.size() != x.size()) throw Error("fit_power_law: need one y_error per point");
  const auto lx = logs(x, "x"), ly = logs(y, "y");
  std::vector<double> w(x.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!(y_error[i] > 0)) throw Error("fit_power_law: y_error must be positive");
    const double sl = y_error[i] / y[i];  // error of ln y
    w[i] = 1.0 / (sl * sl);
  }
  double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, chi2 = 0;
  gsl_fit_wlinear(lx.data(), 1, w.data(), 1, ly.data(), 1, lx.size(), &c0, &c1, &cov00, &cov01, &cov11, &chi2);
  PowerLawFit f = from_line(c0, c1, cov00, cov01, cov11, x.size());
  f.weighted = true;
  if (f.points > 2) f.chi2_per_dof = chi2 / static_cast<double>(f.points - 2);
  f.scaled_error = f.exponent_error * (std::isfinite(f.chi2_per_dof) ? std::sqrt(std::max(1.0, f.chi2_per_dof)) : 1.0);
  return f;
}

PowerLawFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y) {
  check_x(x, y);
  const auto lx = logs(x, "x"), ly = logs(y, "y");
  double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, ssr = 0;
  gsl_fit_linear(lx.data(), 1, ly.data(), 1, lx.size(), &c0, &c1, &cov00, &cov01, &cov11, &ssr);
  // Two points: gsl scales the covariance by ssr / 0; the line is exact and has no error estimate.
  if (lx.size() == 2) cov00 = cov01 = cov11 = kNaN;
  PowerLawFit f = from_line(c0, c1, cov00, cov01, cov11, x.size());
  if (f.points > 2) f.chi2_per_dof = ssr / static_cast<double>(f.points - 2);
  f.scaled_error = f.exponent_error;
  return f;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& y_error) {
  check_x(x, y, "fit_line");
  if (y_error.size() != x.size()) throw Error("fit_line: need one y_error per point");
  std::vector<double> w(x.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!(y_error[i] > 0) || !std::isfinite(y_error[i])) throw Error("fit_line: y_error must be positive and finite");
    w[i] = 1.0 / (y_error[i] * y_error[i]);
  }
  LineFit f;
  double cov00 = 0, cov11 = 0;
  gsl_fit_wlinear(x.data(), 1, w.data(), 1, y.data(), 1, x.size(), &f.intercept, &f.slope, &cov00, &f.covariance,
                  &cov11, &f.chi2);
  f.intercept_error = std::sqrt(cov00);
  f.slope_error = std::sqrt(cov11);
  f.points = x.size();
  if (f.points == 2) f.chi2 = 0.0;  // round-off of an exact line
  return f;
}

}  // namespace gw::analysis
