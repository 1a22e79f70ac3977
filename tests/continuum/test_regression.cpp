// Regression: rivas2015 Leidenfrost profiles for T0 = 15, 30, 50, 60 (F = 12, r = 0.95, 2D)
// against data/reference/continuum/rivas2015_leidenfrost.txt, to 1e-6 relative (z: 1e-6 absolute
// per unit height). Regenerate only with continuum_make_reference.
#include <gtest/gtest.h>

#include <cmath>

#include "regression_reference.hpp"

namespace rg = gw::continuum::regression;

TEST(ContinuumRegression, Rivas2015LeidenfrostProfiles) {
  const auto ref = rg::read(std::string(GW_SOURCE_DIR) + "/" + rg::kReferencePath);
  ASSERT_EQ(ref.size(), rg::kTemperatures.size());
  for (std::size_t c = 0; c < ref.size(); ++c) {
    const auto& R = ref[c];
    EXPECT_EQ(R.T0, rg::kTemperatures[c]);
    const auto sol = gw::continuum::solve_steady(rg::params(R.T0));
    ASSERT_EQ(sol.T.size(), R.T.size()) << "T0=" << R.T0;
    double worst = 0.0;
    for (std::size_t i = 0; i < R.T.size(); ++i) {
      ASSERT_NEAR(sol.sigma[i], R.sigma[i], 1e-12 * R.sigma[i] + 1e-300);
      worst = std::max({worst, std::abs(sol.T[i] - R.T[i]) / R.T[i], std::abs(sol.n[i] - R.n[i]) / R.n[i],
                        std::abs(sol.z[i] - R.z[i]) / std::max(1.0, R.z[i])});
    }
    EXPECT_LT(worst, 1e-6) << "T0=" << R.T0;
  }
}
