// Statistics of series (gw/analysis/statistics.hpp): exact checks of the mean, standard errors,
// block lengths, jackknife and block averages, and tau_int of AR(1) series against its exact value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "gw/analysis/statistics.hpp"
#include "gw/common/error.hpp"

namespace ga = gw::analysis;

namespace {

/// x_t = phi x_{t-1} + sqrt(1 - phi^2) e_t, stationary from the start (unit variance).
std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0.0, 1.0);
  std::vector<double> x(n);
  double y = G(rng);
  for (auto& v : x) {
    y = phi * y + std::sqrt(1.0 - phi * phi) * G(rng);
    v = y;
  }
  return x;
}

}  // namespace

TEST(Statistics, MeanAndStandardError) {
  const std::vector<double> x{1, 2, 3, 4};
  EXPECT_EQ(ga::mean(x), 2.5);
  EXPECT_EQ(ga::mean({}), 0.0);
  // Sample variance 5/3, over n = 4.
  EXPECT_NEAR(ga::standard_error(x), std::sqrt(5.0 / 3.0 / 4.0), 1e-15);
  EXPECT_TRUE(std::isnan(ga::standard_error({1.0})));
}

TEST(Statistics, TauIntOfDegenerateSeries) {
  EXPECT_EQ(ga::integrated_autocorrelation_time({}), 0.0);
  EXPECT_EQ(ga::integrated_autocorrelation_time({3.0}), 0.0);
  EXPECT_EQ(ga::integrated_autocorrelation_time(std::vector<double>(100, 3.0)), 0.0);
  // An alternating series has rho(1) ~ -1: the window closes at once and tau is held at 1/2.
  std::vector<double> alt(1000);
  for (std::size_t i = 0; i < alt.size(); ++i) alt[i] = i % 2 ? 1.0 : -1.0;
  EXPECT_EQ(ga::integrated_autocorrelation_time(alt), 0.5);
}

TEST(Statistics, TauIntOfAR1Series) {
  // rho(t) = phi^t, so tau_int = 1/2 + phi / (1 - phi). With Sokal's window at M the estimator
  // has the bias -phi^(M+1) / (1 - phi) (the terms beyond M: -0.024 for phi = 0.8, M = 23) and
  // the standard deviation tau sqrt(2 (2M + 1) / N) (Madras and Sokal 1988; 0.043 for phi = 0.8
  // and N = 2^20); the tolerance is 4 of them around the windowed sum.
  const std::size_t N = std::size_t{1} << 20;
  for (double phi : {0.0, 0.5, 0.8}) {
    const double tau = 0.5 + phi / (1.0 - phi);
    double windowed = 0.5;  // E[tau(M)] for the M the window picks on exact rho
    std::size_t M = 1;
    for (;; ++M) {
      windowed += std::pow(phi, static_cast<double>(M));
      if (static_cast<double>(M) >= 5.0 * windowed) break;
    }
    const double sigma = tau * std::sqrt(2.0 * (2.0 * static_cast<double>(M) + 1.0) / static_cast<double>(N));
    const double est = ga::integrated_autocorrelation_time(ar1(N, phi, 7));
    std::printf("AR(1) phi = %.1f: tau_int %.4f, windowed sum %.4f (M = %zu), sigma %.4f\n", phi, est, windowed, M,
                sigma);
    EXPECT_NEAR(est, windowed, 4.0 * sigma) << "phi = " << phi << ", exact tau = " << tau << ", M = " << M;
  }
}

TEST(Statistics, BlockLengthRule) {
  ga::BlockRule rule;  // block_factor 10, min_blocks 16
  // tau = 4.5: 10 x 2 tau = 90 samples; rounded up to whole granules of 8: 96.
  auto b = ga::choose_block_length(10000, 1, 4.5, rule);
  EXPECT_EQ(b.samples, 90);
  EXPECT_TRUE(b.adequate);
  EXPECT_EQ(ga::choose_block_length(10000, 8, 4.5, rule).samples, 96);
  // tau below 1/2 still gives blocks of block_factor samples.
  EXPECT_EQ(ga::choose_block_length(10000, 1, 0.2, rule).samples, 10);
  // 1000 samples give 11 blocks of 90: cut to 1000 / 16 = 62 (56 in granules of 8), flagged.
  b = ga::choose_block_length(1000, 1, 4.5, rule);
  EXPECT_EQ(b.samples, 62);
  EXPECT_FALSE(b.adequate);
  EXPECT_EQ(ga::choose_block_length(1000, 8, 4.5, rule).samples, 56);
  // A fixed length is never shortened.
  rule.block_length = 50;
  b = ga::choose_block_length(100, 1, 4.5, rule);
  EXPECT_EQ(b.samples, 50);
  EXPECT_TRUE(b.adequate);
}

TEST(Statistics, JackknifeOfTheMeanIsTheBlockStandardError) {
  // nb equal blocks: theta_(b) = (total - sum_b) / (N - B) = (nb m - m_b) / (nb - 1), so the
  // jackknife error sqrt((nb-1)/nb sum (theta_(b) - mean)^2) = sqrt(sum (m_b - m)^2 / (nb (nb-1))),
  // the standard error of the block means.
  const auto x = ar1(64 * 50, 0.6, 11);
  const std::size_t nb = 64, B = 50;
  std::vector<double> means(nb, 0.0);
  double total = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    means[i / B] += x[i] / static_cast<double>(B);
    total += x[i];
  }
  ga::Jackknife jk(2);
  for (std::size_t b = 0; b < nb; ++b) {
    const double loo = (total - means[b] * static_cast<double>(B)) / static_cast<double>(x.size() - B);
    const double pair[2] = {loo, 2.0 * loo};  // a linear function of the estimate scales its error
    jk.add(pair);
  }
  EXPECT_EQ(jk.replicates(), nb);
  const auto err = jk.errors();
  const double se = ga::standard_error(means);
  EXPECT_NEAR(err[0], se, 1e-12 * se);
  EXPECT_NEAR(err[1], 2.0 * se, 2e-12 * se);
  // The same through block_average with that block length.
  ga::BlockRule rule;
  rule.block_length = static_cast<std::int64_t>(B);
  const auto est = ga::block_average(x, rule);
  EXPECT_EQ(est.info.blocks, static_cast<std::int64_t>(nb));
  EXPECT_EQ(est.info.block_length, static_cast<std::int64_t>(B));
  EXPECT_NEAR(est.mean, total / static_cast<double>(x.size()), 1e-15);
  EXPECT_NEAR(est.error, se, 1e-12 * se);
}

TEST(Statistics, JackknifeNeedsTwoReplicatesOfTheRightSize) {
  ga::Jackknife jk(1);
  EXPECT_TRUE(std::isnan(jk.errors()[0]));
  const double v = 1.0;
  jk.add({&v, 1});
  EXPECT_TRUE(std::isnan(jk.errors()[0]));
  jk.add({&v, 1});
  EXPECT_EQ(jk.errors()[0], 0.0);
  const double two[2] = {1.0, 2.0};
  EXPECT_THROW(jk.add(two), gw::Error);
}

TEST(Statistics, BlockAverageLeftOversJoinTheLastBlock) {
  // 70 samples in blocks of 8: 8 blocks, the last with 14 samples; the mean is over all 70.
  std::vector<double> x(70);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i % 7);
  ga::BlockRule rule;
  rule.block_length = 8;
  const auto est = ga::block_average(x, rule);
  EXPECT_EQ(est.info.samples, 70);
  EXPECT_EQ(est.info.blocks, 8);
  EXPECT_EQ(est.mean, 3.0);
  EXPECT_TRUE(std::isfinite(est.error));
  // One block: no error.
  rule.block_length = 100;
  EXPECT_TRUE(std::isnan(ga::block_average(x, rule).error));
  EXPECT_EQ(ga::block_average({}, rule).info.samples, 0);
}

// Closed forms: for 2 dof, P(chi^2 > x) = exp(-x / 2); for 1 dof, erfc(sqrt(x / 2)). The t
// quantile at 1 dof (Cauchy): tan(pi (1/2 - p)).
TEST(Statistics, Chi2UpperTailAndStudentTQuantile) {
  for (double x : {0.1, 1.0, 4.0, 20.0}) {
    EXPECT_NEAR(ga::chi2_upper_tail(x, 2.0), std::exp(-x / 2), 1e-14);
    EXPECT_NEAR(ga::chi2_upper_tail(x, 1.0), std::erfc(std::sqrt(x / 2)), 1e-14);
  }
  EXPECT_NEAR(ga::student_t_quantile(0.1, 1.0), std::tan(M_PI * 0.4), 1e-12);
}
