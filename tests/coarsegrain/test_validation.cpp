// Statistical validation: the finite-sample factor of the kinetic pressure of a Maxwellian gas,
// and the coverage of the reported standard errors on correlated (AR(1)) series.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "helpers.hpp"

using namespace gw::coarsegrain;
using cgtest::State;

namespace {

// Lucy kernel of support c integrated over [a, b] (relative to the particle), by composite
// Simpson's rule: an independent check of the library's closed-form CDF.
double lucy_cell_integral(double c, double a, double b) {
  a = std::max(a, -c);
  b = std::min(b, c);
  if (b <= a) return 0.0;
  const int n = 2000;
  const double h = (b - a) / n;
  auto f = [c](double s) {
    const double u = std::abs(s) / c;
    return u < 1.0 ? 5.0 / (4.0 * c) * (1.0 + 3.0 * u) * std::pow(1.0 - u, 3) : 0.0;
  };
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3.0;
}

/// Mean over R independent realisations (S independent velocity draws each, fixed positions)
/// of the kinetic pressure per cell, its standard error, and the prediction
/// n T (1 - sum_i w_i^2 / (S (sum_i w_i)^2)) with w_i the particle's cell weight.
void maxwellian_case(int S, int R) {
  const double L = 8.0, zmax = 8.0, T = 1.3, c = 1.5;
  auto st = cgtest::random_state<2>(64, L, 0.0, zmax, 2024);
  Options o;
  o.coordinates = Coordinates::Z;
  o.kernel = KernelType::Lucy;
  o.width = c;
  o.bin = 1.0;
  o.z_min = 0.0;
  o.z_max = zmax;
  o.block_length = 1;
  const std::size_t nz = 8;
  // Independent weights (Simpson) with the library's boundary renormalisation.
  std::vector<double> sw(nz, 0.0), sw2(nz, 0.0);
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double z = st.r[i][1];
    std::vector<double> w(nz);
    double tot = 0.0;
    for (std::size_t k = 0; k < nz; ++k) {
      w[k] = lucy_cell_integral(c, static_cast<double>(k) - z, static_cast<double>(k) + 1.0 - z);
      tot += w[k];
    }
    for (std::size_t k = 0; k < nz; ++k) {
      sw[k] += w[k] / tot;
      sw2[k] += (w[k] / tot) * (w[k] / tot);
    }
  }
  std::mt19937_64 rng(99);
  std::normal_distribution<double> G(0.0, std::sqrt(T));  // m = 1: velocity variance T/m
  std::vector<double> s1(nz, 0.0), s2(nz, 0.0);
  for (int r = 0; r < R; ++r) {
    CoarseGrainer<2> cg(o);
    for (int s = 0; s < S; ++s) {
      for (auto& v : st.v) v = {G(rng) + 0.4, G(rng) - 0.2};  // a mean flow must not matter
      st.time = s;
      cg.on_sample(st.snapshot());
    }
    const auto fs = cg.result();
    const auto& p = fs.at("kinetic_pressure").value;
    for (std::size_t k = 0; k < nz; ++k) {
      s1[k] += p[k];
      s2[k] += p[k] * p[k];
    }
  }
  const double V = L * 1.0;
  int resolved = 0;
  for (std::size_t k = 0; k < nz; ++k) {
    const double mean = s1[k] / R;
    const double se = std::sqrt((s2[k] / R - mean * mean) / (R - 1));
    const double n = sw[k] / V;
    const double predicted = n * T * (1.0 - sw2[k] / (S * sw[k] * sw[k]));
    // 8 cells at 4 sigma: false-alarm probability ~5e-4
    EXPECT_NEAR(mean, predicted, 4.0 * se) << "cell " << k << " S=" << S;
    // the factor itself is resolved (n T differs by many standard errors)
    if (std::abs(n * T - predicted) > 8.0 * se) ++resolved;
  }
  EXPECT_GE(resolved, 6);
}

}  // namespace

TEST(CoarseGrainMaxwellian, KineticPressureFiniteSampleFactorSingleSnapshot) {
  // One snapshot: E[sum w m (v - u_w)^2] = T (sum w - sum w^2 / sum w) per direction.
  maxwellian_case(1, 4000);
}

TEST(CoarseGrainMaxwellian, KineticPressureFiniteSampleFactorManySnapshots) {
  // S independent snapshots averaged before forming u: the factor becomes 1 - sum w^2/(S (sum w)^2).
  maxwellian_case(3, 10000);
}

TEST(CoarseGrainErrors, CoarseGrainerErrorBarsCoverAR1Momentum) {
  // The whole pipeline: one particle whose x velocity is an AR(1) series; the global momentum
  // density's reported standard error must cover the true mean at the nominal rate.
  const int series = 1600, N = 3000;
  const double rho = 0.7, mu = 0.25, L = 2.0, H = 4.0;
  std::mt19937_64 rng(778);
  std::normal_distribution<double> G(0.0, 1.0);
  Options o;
  o.coordinates = Coordinates::Global;
  o.z_min = 0.0;
  o.z_max = H;
  int covered = 0;
  for (int s = 0; s < series; ++s) {
    CoarseGrainer<2> cg(o);
    State<2> st;
    st.box = cgtest::open_box<2>(L);
    st.add({1.0, 2.0}, {0.0, 0.0});
    double y = G(rng);
    for (int t = 0; t < N; ++t) {
      y = rho * y + std::sqrt(1.0 - rho * rho) * G(rng);
      st.v[0] = {mu + y, 0.0};
      st.time = t;
      cg.on_sample(st.snapshot());
    }
    const auto fs = cg.result();
    const auto& f = fs.at("momentum_density_x");
    const double truth = mu / (L * H);
    if (std::abs(f.value[0] - truth) <= f.error[0]) ++covered;
    EXPECT_GE(f.count[0], 16);
  }
  std::printf("AR(1) CoarseGrainer: coverage %.4f\n", static_cast<double>(covered) / series);
  // binomial standard error sqrt(0.683 * 0.317 / 1600) = 0.0116; tolerance 0.04 = 3.4 of them
  EXPECT_NEAR(static_cast<double>(covered) / series, 0.683, 0.04);
}
