// The bed's oscillation after a small kick against the equations linearised about the steady state:
// the leading oscillatory eigenvalue of the discrete Jacobian (Eigen's eigensolver on a centred
// difference-quotient Jacobian of the right-hand side) gives the frequency and the damping of the
// centre of mass of a nonlinear run started a small step along that mode.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include "gw/continuum/dynamic_run.hpp"

namespace gc = gw::continuum;

namespace {

/// Damping and frequency of the dominant damped sinusoid of x_n = x(t0 + n dt) (two-pole Prony:
/// least squares x_{n+2} = a1 x_{n+1} + a2 x_n, roots of z^2 - a1 z - a2 = exp(lambda dt)).
std::complex<double> prony(const std::vector<double>& x, double dt) {
  double s11 = 0, s12 = 0, s22 = 0, b1 = 0, b2 = 0;
  for (std::size_t n = 0; n + 2 < x.size(); ++n) {
    s11 += x[n + 1] * x[n + 1];
    s12 += x[n + 1] * x[n];
    s22 += x[n] * x[n];
    b1 += x[n + 2] * x[n + 1];
    b2 += x[n + 2] * x[n];
  }
  const double det = s11 * s22 - s12 * s12;
  const double a1 = (b1 * s22 - b2 * s12) / det, a2 = (s11 * b2 - s12 * b1) / det;
  const std::complex<double> z = 0.5 * (a1 + std::sqrt(std::complex<double>(a1 * a1 + 4.0 * a2)));
  return std::log(z) / dt;
}

TEST(Linearisation, KickedBedOscillatesAtTheLeadingEigenvalue) {
  gc::DynamicParams p;  // rivas2015, 2D, F = 12, r = 0.95, thermal wall T0 = 30
  p.cells = 40;
  p.initial = gc::InitialProfile::steady;
  p.rtol = 1e-11;
  p.atol = 1e-13;
  p.steady_tolerance = 1e-9;
  gc::DynamicRun rest(p);
  const gc::DynamicState s0 = rest.state();
  const double z_rest = rest.frame().sample.centre_of_mass;
  const int n = 3 * p.cells;  // the budget integrals feed nothing back: left out

  // Centred difference quotients on each unknown's natural scale (1 for the logarithms, sqrt(T0/m)
  // for the velocities, as the solver's own Jacobian).
  Eigen::MatrixXd J(n, n);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * (j % 3 == 2 ? std::sqrt(p.T0 / p.mass) : 1.0);
    gc::DynamicState a = s0, b = s0;
    a.y[static_cast<std::size_t>(j)] += h;
    b.y[static_cast<std::size_t>(j)] -= h;
    const auto fa = rest.derivative(a), fb = rest.derivative(b);
    for (int i = 0; i < n; ++i) J(i, j) = (fa[static_cast<std::size_t>(i)] - fb[static_cast<std::size_t>(i)]) / (2 * h);
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(J);
  ASSERT_EQ(es.info(), Eigen::Success);
  const auto lam = es.eigenvalues();
  int lead = -1;
  for (int k = 0; k < n; ++k)
    if (lam[k].imag() > 1e-8 && (lead < 0 || lam[k].real() > lam[lead].real())) lead = k;
  ASSERT_GE(lead, 0) << "no oscillatory mode";
  std::vector<std::complex<double>> sorted(lam.data(), lam.data() + n);
  std::sort(sorted.begin(), sorted.end(), [](auto x, auto y) { return x.real() > y.real(); });
  for (int k = 0; k < 6; ++k) std::printf("eigenvalue %d: %.6g %+.6gi\n", k, sorted[k].real(), sorted[k].imag());
  const std::complex<double> L = lam[lead];
  std::printf("leading oscillatory eigenvalue: %.8g %+.8gi (frequency %.6g, damping time %.6g)\n", L.real(), L.imag(),
              L.imag(), -1.0 / L.real());
  EXPECT_LT(L.real(), 0.0);  // the steady Leidenfrost state is stable

  // The kick: a small step along the mode (its real part), largest component 1e-6.
  Eigen::VectorXd v = es.eigenvectors().col(lead).real();
  v /= v.cwiseAbs().maxCoeff();
  gc::DynamicState kicked = s0;
  for (int i = 0; i < n; ++i) kicked.y[static_cast<std::size_t>(i)] += 1e-6 * v[i];
  gc::DynamicRun run(p, kicked);
  const double period = 2 * std::numbers::pi / L.imag(), dt = period / 50.0;
  const double t_end = std::min(3.0 * period, 3.0 / -L.real());
  std::vector<double> times, x;
  for (double t = dt; t <= t_end; t += dt) times.push_back(t);
  ASSERT_TRUE(run.advance(times.back(), times, [&](const gc::DynamicFrame& f) { x.push_back(f.sample.centre_of_mass - z_rest); }));
  const std::complex<double> fit = prony(x, dt);
  std::printf("kicked run: z_cm amplitude %.3g, fitted %.8g %+.8gi\n", *std::max_element(x.begin(), x.end()),
              fit.real(), fit.imag());
  EXPECT_NEAR(fit.imag(), L.imag(), 1e-5 * L.imag());  // observed 1e-6
  EXPECT_NEAR(fit.real(), L.real(), 1e-3 * std::abs(L.real()));  // observed 8e-5
}

}  // namespace
