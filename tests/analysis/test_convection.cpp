// Convection intensity C of x-z maps and the critical strength S* of C(S) curves
// (gw/analysis/convection.hpp) on synthetic data with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "gw/analysis/convection.hpp"
#include "gw/common/error.hpp"

using gw::Error;
namespace ga = gw::analysis;
namespace fields = gw::fields;

namespace {

/// An x-z map with a single convection roll: v_z = U sin(2 pi (x - x0) / L) sin(pi z / H) on cell centres,
/// packing 0.3 except the rows listed as dilute.
fields::FieldSet roll(std::size_t nx, std::size_t nz, double L, double H, double U, double x0,
                      std::vector<std::size_t> dilute) {
  fields::FieldSet f;
  f.grid = fields::Grid::uniform_2d(0, L, nx, 0, H, nz);
  const auto xc = f.grid.x_centres();
  const auto zc = f.grid.z_centres();
  std::vector<double> vz(nx * nz), phi(nx * nz, 0.3), err(nx * nz, 0.0);
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t ix = 0; ix < nx; ++ix) {
      vz[iz * nx + ix] = U * std::sin(2 * M_PI * (xc[ix] - x0) / L) * std::sin(M_PI * zc[iz] / H);
      err[iz * nx + ix] = 0.01 * static_cast<double>(ix + 1);
      if (std::find(dilute.begin(), dilute.end(), iz) != dilute.end()) phi[iz * nx + ix] = 0.001;
    }
  f.add({"velocity_z", "", "", true, vz, err, {}});
  f.add({"packing_fraction", "", "", false, phi, {}, {}});
  return f;
}

}  // namespace

TEST(ConvectionIntensity, KnownRollGivesItsAmplitude) {
  // nx = 8 cells on [0, 8]: centres 0.5 .. 7.5; with x0 = 0.5, sin(2 pi (x - x0) / 8) is +1 at
  // x = 2.5 and -1 at x = 6.5; nz = 5 on [0, 5]: row 2 (z = 2.5) has sin(pi z / H) = 1. So C = U
  // (the roll's velocity amplitude) at z = 2.5.
  const double U = 2.0;
  const auto f = roll(8, 5, 8, 5, U, 0.5, {});
  const auto c = ga::convection_intensity(f, 0.05);
  EXPECT_NEAR(c.C, U, 1e-15);
  EXPECT_EQ(c.z, 2.5);
  EXPECT_EQ(c.x_up, 2.5);
  EXPECT_EQ(c.x_down, 6.5);
  EXPECT_EQ(c.rows_used, 5u);
  // Error: half the quadrature sum of the two cells' errors (0.03 and 0.07).
  EXPECT_NEAR(c.error, 0.5 * std::sqrt(0.03 * 0.03 + 0.07 * 0.07), 1e-15);
  // A dilute row is skipped: without row 2 the best rows are 1 and 3 (sin(pi 1.5 / 5) = sin(pi 3.5 / 5)).
  const auto d = ga::convection_intensity(roll(8, 5, 8, 5, U, 0.5, {2}), 0.05);
  EXPECT_NEAR(d.C, U * std::sin(M_PI * 1.5 / 5), 1e-14);
  EXPECT_EQ(d.rows_used, 4u);
  // A uniform field (no roll) gives C = 0.
  EXPECT_EQ(ga::convection_intensity(roll(8, 5, 8, 5, 0.0, 0.5, {}), 0.05).C, 0.0);
  EXPECT_THROW(ga::convection_intensity(roll(8, 2, 8, 5, U, 0.5, {0, 1}), 0.05), Error);
  fields::FieldSet profile;
  profile.grid = fields::Grid::uniform_1d(0, 1, 2);
  EXPECT_THROW(ga::convection_intensity(profile, 0.05), Error);
}

TEST(ConvectionIntensity, NoiseFloorFromTheCellErrors) {
  // Closed forms: E[max] of 2, 3 and 4 standard normals is 1/sqrt(pi), 3/(2 sqrt(pi)) and
  // (3/sqrt(pi)) (1/2 + arcsin(1/3)/pi).
  EXPECT_EQ(ga::expected_normal_maximum(1), 0.0);
  EXPECT_NEAR(ga::expected_normal_maximum(2), 1.0 / std::sqrt(M_PI), 1e-13);
  EXPECT_NEAR(ga::expected_normal_maximum(3), 1.5 / std::sqrt(M_PI), 1e-13);
  EXPECT_NEAR(ga::expected_normal_maximum(4), 3.0 / std::sqrt(M_PI) * (0.5 + std::asin(1.0 / 3.0) / M_PI), 1e-13);
  EXPECT_THROW(ga::expected_normal_maximum(0), Error);
  // The roll's cells have errors 0.01 (ix + 1), the same in every row: sigma_row^2 = 1e-4 *
  // (1 + 4 + ... + 64) / 8 = 1e-4 * 25.5, whatever the roll.
  const double floor = ga::expected_normal_maximum(8) * 0.01 * std::sqrt(25.5);
  EXPECT_NEAR(ga::convection_intensity(roll(8, 5, 8, 5, 2.0, 0.5, {}), 0.05).noise, floor, 1e-14);
  EXPECT_NEAR(ga::convection_intensity(roll(8, 5, 8, 5, 0.0, 0.5, {}), 0.05).noise, floor, 1e-14);
  // A map whose noise is sampled: the mean C of roll-free maps with unit cell errors is the floor.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  fields::FieldSet f;
  f.grid = fields::Grid::uniform_2d(0, 50, 50, 0, 1, 1);
  std::vector<double> phi(50, 0.3), err(50, 1.0);
  double sum = 0.0;
  const int maps = 20000;
  for (int k = 0; k < maps; ++k) {
    std::vector<double> vz(50);
    for (double& v : vz) v = g(rng);
    fields::FieldSet m = f;
    m.add({"velocity_z", "", "", true, vz, err, {}});
    m.add({"packing_fraction", "", "", false, phi, {}, {}});
    const auto c = ga::convection_intensity(m, 0.05);
    EXPECT_EQ(c.noise, ga::expected_normal_maximum(50));
    sum += c.C;
  }
  // C = half the range of 50 normals: mean 2.249, sd ~0.43, so the mean of 2e4 is within 0.015 (5 s.e.).
  EXPECT_NEAR(sum / maps, ga::expected_normal_maximum(50), 0.015);
}

TEST(CriticalStrength, OnsetOfASyntheticCurve) {
  // C = 0.1 below S = 20, then rising linearly 0.1 + 0.05 (S - 20): the threshold 0.6 is crossed
  // at S = 30 exactly (between the points 25 and 35).
  const std::vector<double> S{10, 15, 20, 25, 35, 40};
  std::vector<double> C, Ce(S.size(), 0.02);
  for (double s : S) C.push_back(s <= 20 ? 0.1 : 0.1 + 0.05 * (s - 20));
  const auto o = ga::critical_strength(S, C, Ce, 0.6);
  ASSERT_TRUE(o.found);
  EXPECT_EQ(o.threshold, 0.6);
  EXPECT_NEAR(o.S_star, 30.0, 1e-12);
  EXPECT_EQ(o.S_lo, 25.0);
  EXPECT_EQ(o.S_hi, 35.0);
  // dS*/dC_a = dS (C_th - C_b) / dC^2 = 10 (0.6 - 0.85) / 0.25 = -10, dS*/dC_b = -10 (0.6 - 0.35) / 0.25 = -10.
  EXPECT_NEAR(o.statistical_error, std::sqrt(2.0) * 10 * 0.02, 1e-12);
  EXPECT_NEAR(o.grid_error, 10 / std::sqrt(12.0), 1e-12);  // uniform over the bracket
  EXPECT_NEAR(o.error, std::hypot(o.statistical_error, o.grid_error), 1e-12);
  // The onset does not move when the grid reaches further: the same curve to S = 64.
  auto S2 = S;
  auto C2 = C, Ce2 = Ce;
  S2.push_back(64);
  C2.push_back(0.1 + 0.05 * 44);
  Ce2.push_back(0.02);
  EXPECT_EQ(ga::critical_strength(S2, C2, Ce2, 0.6).S_star, o.S_star);
  // Another threshold; and one never crossed.
  EXPECT_NEAR(ga::critical_strength(S, C, Ce, 0.35).S_star, 25.0, 1e-12);
  EXPECT_FALSE(ga::critical_strength(S, C, Ce, 2.0).found);
  EXPECT_THROW(ga::critical_strength({1, 1}, {0, 1}, {0, 0}, 0.5), Error);
  EXPECT_THROW(ga::critical_strength(S, C, Ce, std::nan("")), Error);
}

// The rolls' amplitude of a map with a known roll: b_2 of v_z = u cos(2 pi x / l_x) (a pair, up at
// the walls) is u exactly, the other modes vanish, and noise alone gives |b| of its predicted size.
TEST(RollAmplitude, KnownRollAndNoiseOnly) {
  const std::size_t nx = 50, nz = 3;
  std::vector<double> xc(nx), zc{0.5, 1.5, 2.5}, vz(nx * nz), phi(nx * nz, 0.5), err(nx * nz, 0.0);
  for (std::size_t i = 0; i < nx; ++i) xc[i] = static_cast<double>(i) + 0.5;
  const double u = 0.7;
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t i = 0; i < nx; ++i)
      vz[iz * nx + i] = (iz == 1 ? u : 0.3 * u) * std::cos(2 * M_PI * xc[i] / 50.0);
  for (std::size_t i = 0; i < nx; ++i) phi[2 * nx + i] = 0.01;  // the top row is too dilute
  const auto r = ga::roll_amplitude(ga::XZMapView{nx, nz, xc, zc, vz, err, phi}, 0.05, 0.0, 50.0, 4);
  EXPECT_EQ(r.rows_used, 2u);
  EXPECT_EQ(r.mode, 2u);
  EXPECT_NEAR(r.amplitude, u, 1e-12);
  EXPECT_EQ(r.z, 1.5);
  EXPECT_EQ(r.noise, 0.0);  // no errors given
  // Noise only, cell errors sigma: the mean of the largest |b_m| over 4 modes of one row is the
  // noise floor (2e4 maps; the floor's own standard error is ~0.6 / sqrt(2e4) of it).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const double sigma = 0.2;
  std::vector<double> one_z{0.5}, v1(nx), e1(nx, sigma), p1(nx, 0.5);
  double sum = 0.0, floor = 0.0;
  const int maps = 20000;
  for (int k = 0; k < maps; ++k) {
    for (auto& v : v1) v = sigma * g(rng);
    const auto n = ga::roll_amplitude(ga::XZMapView{nx, 1, xc, one_z, v1, e1, p1}, 0.05, 0.0, 50.0, 4);
    sum += n.amplitude;
    floor = n.noise;
  }
  EXPECT_NEAR(sum / maps, floor, 0.03 * floor);
  EXPECT_THROW(ga::roll_amplitude(ga::XZMapView{nx, 1, xc, one_z, v1, e1, p1}, 0.05, 0.0, 50.0, 0), Error);
  EXPECT_THROW(ga::roll_amplitude(ga::XZMapView{nx, 1, xc, one_z, v1, e1, p1}, 0.05, 0.0, 0.0, 4), Error);
}
