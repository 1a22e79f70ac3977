#pragma once
// Weighted straight lines y = c0 + c1 x, and power-law fits y = a x^b as straight lines
// ln y = ln a + b ln x (GSL's gsl_fit_wlinear and gsl_fit_linear; docs/analysis.md).
#include <cstddef>
#include <limits>
#include <vector>

namespace gw::analysis {

/// The fitted parameters are ln a and b; their covariance matrix gives the errors:
/// exponent_error = sqrt(var b), prefactor_error = a sqrt(var ln a) (first order),
/// covariance = cov(ln a, b).
///
/// Weighted fit: weights 1 / (y_err / y)^2 (the error of ln y); the covariance is the formal one
/// from the given errors, chi2_per_dof the reduced chi^2 (NaN for two points) and scaled_error =
/// exponent_error sqrt(max(1, chi2_per_dof)), the error to quote when the points scatter more
/// than their error bars.
///
/// Unweighted fit (all weights equal): the covariance is estimated from the scatter,
/// s^2 (X^T X)^-1 with s^2 = sum of squared residuals of ln y / (n - 2), which is chi2_per_dof;
/// scaled_error = exponent_error. Errors and chi2_per_dof are NaN for two points (an exact line)
/// and 0 for exact data.
struct PowerLawFit {
  double prefactor = 0.0, exponent = 0.0;
  double prefactor_error = 0.0, exponent_error = 0.0;
  double covariance = 0.0;
  double chi2_per_dof = std::numeric_limits<double>::quiet_NaN();
  double scaled_error = 0.0;
  std::size_t points = 0;
  bool weighted = false;
};

/// Weighted fit. Throws gw::Error for sizes that differ, fewer than two points, non-positive x,
/// y or y_error, or all x equal.
PowerLawFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y,
                          const std::vector<double>& y_error);

/// Unweighted fit. Throws gw::Error for sizes that differ, fewer than two points, non-positive
/// x or y, or all x equal.
PowerLawFit fit_power_law(const std::vector<double>& x, const std::vector<double>& y);

/// Weighted straight line y = intercept + slope x, weights 1 / y_error^2. The covariance is the
/// formal one from the given errors; chi2 is the weighted sum of squared residuals, with
/// points - 2 degrees of freedom (chi2 = 0 and no check for two points: the line is exact).
struct LineFit {
  double intercept = 0.0, slope = 0.0;
  double intercept_error = 0.0, slope_error = 0.0, covariance = 0.0;
  double chi2 = 0.0;
  std::size_t points = 0;
};

/// Throws gw::Error for sizes that differ, fewer than two points, a y_error that is not positive
/// and finite, or all x equal.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& y_error);

}  // namespace gw::analysis
