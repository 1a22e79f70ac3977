// Straight-line and power-law fits (gw/analysis/fit.hpp) against exact data and the closed forms
// of the straight-line least-squares covariance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gw/analysis/fit.hpp"
#include "gw/common/error.hpp"

using gw::Error;
namespace ga = gw::analysis;

TEST(PowerLawFitWeighted, IsExactForExactData) {
  const std::vector<double> d{1, 0.5, 0.25, 0.125};
  std::vector<double> y, e;
  for (double x : d) {
    y.push_back(0.2 * std::sqrt(x));
    e.push_back(0.01 * y.back() * (1 + x));  // unequal weights: an exact line is still exact
  }
  const auto f = ga::fit_power_law(d, y, e);
  EXPECT_NEAR(f.exponent, 0.5, 1e-13);
  EXPECT_NEAR(f.prefactor, 0.2, 1e-13);
  EXPECT_NEAR(f.chi2_per_dof, 0.0, 1e-20);
  // Formal error: 1 / sqrt(sum w (log x - mean_w)^2) with w = 1 / (relative error)^2.
  double sw = 0, swx = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double w = 1 / std::pow(0.01 * (1 + d[i]), 2);
    sw += w;
    swx += w * std::log(d[i]);
  }
  double sxx = 0;
  for (std::size_t i = 0; i < 4; ++i) sxx += std::pow(std::log(d[i]) - swx / sw, 2) / std::pow(0.01 * (1 + d[i]), 2);
  EXPECT_NEAR(f.exponent_error, 1 / std::sqrt(sxx), 1e-14);
  EXPECT_EQ(f.scaled_error, f.exponent_error);  // chi2/dof < 1: not scaled
  // Two points: exact, no chi^2.
  const auto two = ga::fit_power_law({1, 4}, {3, 6}, {0.1, 0.2});
  EXPECT_NEAR(two.exponent, 0.5, 1e-14);
  EXPECT_TRUE(std::isnan(two.chi2_per_dof));
  EXPECT_THROW(ga::fit_power_law({1, 2}, {1, 2}, {0.1, 0}), Error);
  EXPECT_THROW(ga::fit_power_law({1}, {1}, {1}), Error);
}

TEST(PowerLawFitWeighted, ScatterBeyondTheErrorBarsScalesTheError) {
  // Residuals +-e in log y orthogonal to log x: b exact, chi^2 = 4 e^2 / s^2 with s the relative error.
  const double e = 0.02, s = 0.01, l2 = std::log(2.0);
  const std::vector<double> lx{-1.5 * l2, -0.5 * l2, 0.5 * l2, 1.5 * l2}, res{e, -e, -e, e};
  std::vector<double> x, y, ye;
  for (std::size_t i = 0; i < 4; ++i) {
    x.push_back(std::exp(lx[i]));
    y.push_back(std::exp(0.5 * lx[i] + res[i]));
    ye.push_back(s * y.back());
  }
  const auto f = ga::fit_power_law(x, y, ye);
  EXPECT_NEAR(f.exponent, 0.5, 1e-12);
  EXPECT_NEAR(f.chi2_per_dof, 4 * e * e / (s * s) / 2, 1e-9);
  EXPECT_NEAR(f.scaled_error, f.exponent_error * std::sqrt(f.chi2_per_dof), 1e-14);
}

TEST(PowerLawFitWeighted, CovarianceIsTheClosedForm) {
  // Weighted straight line ln y = c0 + c1 ln x: with S = sum w, Sx = sum w u, Sxx = sum w u^2
  // (u = ln x) and D = S Sxx - Sx^2, var c0 = Sxx / D, var c1 = S / D, cov = -Sx / D, whatever
  // the residuals (the formal covariance depends on the weights only).
  const std::vector<double> x{1.0, 2.0, 3.0, 5.0, 8.0};
  const std::vector<double> y{2.0, 2.9, 3.4, 4.8, 5.5};
  const std::vector<double> rel{0.05, 0.02, 0.04, 0.03, 0.1};  // relative errors of y
  std::vector<double> ye;
  double S = 0, Sx = 0, Sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ye.push_back(rel[i] * y[i]);
    const double w = 1 / (rel[i] * rel[i]), u = std::log(x[i]);
    S += w;
    Sx += w * u;
    Sxx += w * u * u;
  }
  const double D = S * Sxx - Sx * Sx;
  const auto f = ga::fit_power_law(x, y, ye);
  EXPECT_TRUE(f.weighted);
  EXPECT_EQ(f.points, 5u);
  EXPECT_NEAR(f.exponent_error, std::sqrt(S / D), 1e-12 * std::sqrt(S / D));
  EXPECT_NEAR(f.prefactor_error, f.prefactor * std::sqrt(Sxx / D), 1e-12 * f.prefactor * std::sqrt(Sxx / D));
  EXPECT_NEAR(f.covariance, -Sx / D, 1e-12 * std::abs(Sx / D));
  // The parameters and chi^2 from the normal equations.
  double Sy = 0, Sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1 / (rel[i] * rel[i]);
    Sy += w * std::log(y[i]);
    Sxy += w * std::log(x[i]) * std::log(y[i]);
  }
  const double c1 = (S * Sxy - Sx * Sy) / D, c0 = (Sxx * Sy - Sx * Sxy) / D;
  EXPECT_NEAR(f.exponent, c1, 1e-12);
  EXPECT_NEAR(f.prefactor, std::exp(c0), 1e-12 * std::exp(c0));
  double chi2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) chi2 += std::pow((std::log(y[i]) - c0 - c1 * std::log(x[i])) / rel[i], 2);
  EXPECT_NEAR(f.chi2_per_dof, chi2 / 3, 1e-10 * chi2);
  EXPECT_DOUBLE_EQ(f.scaled_error, f.exponent_error * std::sqrt(std::max(1.0, f.chi2_per_dof)));
}

TEST(PowerLawFitWeighted, RejectsInvalidInput) {
  EXPECT_THROW(ga::fit_power_law({1, 2}, {1, 2}, {0.1}), Error);         // sizes differ
  EXPECT_THROW(ga::fit_power_law({1, 1}, {1, 2}, {0.1, 0.1}), Error);    // all x equal
  EXPECT_THROW(ga::fit_power_law({-1, 2}, {1, 2}, {0.1, 0.1}), Error);   // x <= 0
}

TEST(PowerLawFitUnweighted, CovarianceFromTheScatter) {
  // Equal weights: cov = s^2 (X^T X)^-1 with s^2 = SSR / (n - 2): var c1 = s^2 / Sxx,
  // var c0 = s^2 (1/n + mean^2 / Sxx), cov = -s^2 mean / Sxx (Sxx about the mean of u = ln x).
  const std::vector<double> x{1.0, 2.0, 3.0, 5.0, 8.0};
  const std::vector<double> y{2.0, 2.9, 3.4, 4.8, 5.5};
  const double n = 5;
  double mu = 0, mv = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    mu += std::log(x[i]) / n;
    mv += std::log(y[i]) / n;
  }
  double Sxx = 0, Sxy = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    Sxx += std::pow(std::log(x[i]) - mu, 2);
    Sxy += (std::log(x[i]) - mu) * (std::log(y[i]) - mv);
  }
  const double c1 = Sxy / Sxx, c0 = mv - c1 * mu;
  double ssr = 0;
  for (std::size_t i = 0; i < 5; ++i) ssr += std::pow(std::log(y[i]) - c0 - c1 * std::log(x[i]), 2);
  const double s2 = ssr / (n - 2);
  const auto f = ga::fit_power_law(x, y);
  EXPECT_FALSE(f.weighted);
  EXPECT_NEAR(f.exponent, c1, 1e-12);
  EXPECT_NEAR(f.prefactor, std::exp(c0), 1e-12 * std::exp(c0));
  EXPECT_NEAR(f.chi2_per_dof, s2, 1e-10 * s2);
  EXPECT_NEAR(f.exponent_error, std::sqrt(s2 / Sxx), 1e-10 * std::sqrt(s2 / Sxx));
  EXPECT_NEAR(f.prefactor_error, f.prefactor * std::sqrt(s2 * (1 / n + mu * mu / Sxx)), 1e-10 * f.prefactor_error);
  EXPECT_NEAR(f.covariance, -s2 * mu / Sxx, 1e-10 * std::abs(s2 * mu / Sxx));
  EXPECT_EQ(f.scaled_error, f.exponent_error);
  EXPECT_THROW(ga::fit_power_law({1, 1, 1}, {1, 2, 3}), Error);  // all x equal
}

TEST(PowerLawFitUnweighted, ExactPowerLawGivesTheExactExponent) {
  const std::vector<double> d{1, 0.5, 0.25, 0.125};
  std::vector<double> y;
  for (double x : d) y.push_back(0.3 * std::pow(x, 0.75));
  const auto f = ga::fit_power_law(d, y);
  EXPECT_NEAR(f.exponent, 0.75, 1e-13);
  EXPECT_NEAR(f.prefactor, 0.3, 1e-13);
  EXPECT_NEAR(f.exponent_error, 0.0, 1e-13);
  EXPECT_EQ(f.points, 4u);
}

TEST(PowerLawFitUnweighted, StandardErrorOfTheExponent) {
  // log y = b log x + a with residuals +e, -e, -e, +e at log x = -1.5, -0.5, 0.5, 1.5 (in units of
  // log 2): the residuals are orthogonal to log x, so b is exact and se(b) = sqrt(4 e^2 / 2 / Sxx).
  const double e = 0.01, l2 = std::log(2.0);
  const std::vector<double> lx{-1.5 * l2, -0.5 * l2, 0.5 * l2, 1.5 * l2};
  const std::vector<double> res{e, -e, -e, e};
  std::vector<double> x, y;
  for (std::size_t i = 0; i < 4; ++i) {
    x.push_back(std::exp(lx[i]));
    y.push_back(std::exp(-0.5 * lx[i] + res[i]));
  }
  const auto f = ga::fit_power_law(x, y);
  EXPECT_NEAR(f.exponent, -0.5, 1e-12);
  const double sxx = 5.0 * l2 * l2;  // sum of (1.5^2 + 0.5^2) x 2 x l2^2
  EXPECT_NEAR(f.exponent_error, std::sqrt(4 * e * e / 2.0 / sxx), 1e-12);
  EXPECT_TRUE(std::isnan(ga::fit_power_law({1, 2}, {1, 4}).exponent_error));
  EXPECT_THROW(ga::fit_power_law({1}, {1}), Error);
  EXPECT_THROW(ga::fit_power_law({1, 2}, {1, 0}), Error);
}

TEST(LineFit, ClosedFormOfTheWeightedLine) {
  // y = c0 + c1 x with weights w = 1 / e^2: S = sum w, Sx = sum w x, Sxx = sum w x^2,
  // D = S Sxx - Sx^2; c1 = (S Sxy - Sx Sy) / D, c0 = (Sxx Sy - Sx Sxy) / D,
  // var c0 = Sxx / D, var c1 = S / D, cov = -Sx / D.
  const std::vector<double> x{0.25, 0.5, 1.0, 2.0}, y{0.31, 0.42, 0.55, 0.97}, e{0.01, 0.02, 0.05, 0.04};
  double S = 0, Sx = 0, Sxx = 0, Sy = 0, Sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1 / (e[i] * e[i]);
    S += w;
    Sx += w * x[i];
    Sxx += w * x[i] * x[i];
    Sy += w * y[i];
    Sxy += w * x[i] * y[i];
  }
  const double D = S * Sxx - Sx * Sx, c1 = (S * Sxy - Sx * Sy) / D, c0 = (Sxx * Sy - Sx * Sxy) / D;
  const auto f = ga::fit_line(x, y, e);
  EXPECT_NEAR(f.intercept, c0, 1e-13);
  EXPECT_NEAR(f.slope, c1, 1e-13);
  EXPECT_NEAR(f.intercept_error, std::sqrt(Sxx / D), 1e-13);
  EXPECT_NEAR(f.slope_error, std::sqrt(S / D), 1e-13);
  EXPECT_NEAR(f.covariance, -Sx / D, 1e-13);
  double chi2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) chi2 += std::pow((y[i] - c0 - c1 * x[i]) / e[i], 2);
  EXPECT_NEAR(f.chi2, chi2, 1e-10 * chi2);
  EXPECT_EQ(f.points, 4u);
}

TEST(LineFit, TwoPointsAreAnExactLine) {
  // Through (1, 3) and (1/2, 2): intercept 1; its error from the two errors, var c0 =
  // (x2^2 e1^2 + x1^2 e2^2) / (x1 - x2)^2 for an exact line through two points.
  const auto f = ga::fit_line({1.0, 0.5}, {3.0, 2.0}, {0.1, 0.2});
  EXPECT_NEAR(f.intercept, 1.0, 1e-14);
  EXPECT_NEAR(f.slope, 2.0, 1e-14);
  EXPECT_NEAR(f.intercept_error, std::sqrt((0.25 * 0.01 + 1.0 * 0.04) / 0.25), 1e-14);
  EXPECT_EQ(f.chi2, 0.0);
}

TEST(LineFit, RejectsInvalidInput) {
  EXPECT_THROW(ga::fit_line({1, 2}, {1, 2}, {0.1}), Error);                    // sizes differ
  EXPECT_THROW(ga::fit_line({1}, {1}, {0.1}), Error);                          // one point
  EXPECT_THROW(ga::fit_line({1, 1}, {1, 2}, {0.1, 0.1}), Error);               // all x equal
  EXPECT_THROW(ga::fit_line({1, 2}, {1, 2}, {0.1, 0.0}), Error);               // zero error
  EXPECT_THROW(ga::fit_line({1, 2}, {1, 2}, {0.1, std::nan("")}), Error);      // NaN error
}
