// Statistical validation of block_average: the coverage of its standard error on correlated
// (AR(1)) series.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "gw/analysis/statistics.hpp"

using gw::analysis::block_average;

TEST(BlockAverage, CoversTheTrueMeanOfAR1Series) {
  // x_t = mu + rho (x_{t-1} - mu) + sqrt(1 - rho^2) e_t: tau_int = (1+rho)/(2(1-rho)).
  const int series = 1600, N = 4000;
  const double rho = 0.8, mu = 0.3;
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> G(0.0, 1.0);
  int covered = 0;
  double tau_sum = 0.0;
  for (int s = 0; s < series; ++s) {
    std::vector<double> x(N);
    double y = G(rng);
    for (int t = 0; t < N; ++t) {
      y = rho * y + std::sqrt(1.0 - rho * rho) * G(rng);
      x[static_cast<std::size_t>(t)] = mu + y;
    }
    const auto est = block_average(x);
    tau_sum += est.info.tau_int;
    if (std::abs(est.mean - mu) <= est.error) ++covered;
  }
  const double frac = static_cast<double>(covered) / series;
  std::printf("AR(1) block_average: coverage %.4f, mean tau_int %.3f\n", frac, tau_sum / series);
  // Binomial standard error of the coverage: sqrt(0.683 * 0.317 / 1600) = 0.0116; the
  // tolerance 0.04 is 3.4 of them. Expected slightly below 0.683 (Student-t with ~40 blocks and
  // residual correlation between adjacent blocks, ~1% together).
  EXPECT_NEAR(frac, 0.683, 0.04);
  EXPECT_NEAR(tau_sum / series, (1.0 + rho) / (2.0 * (1.0 - rho)), 0.5);  // 4.5
}
