// Physics of the event-driven engine against known results (CI-sized; longer runs in test_long).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "eos_runs.hpp"
#include "helpers.hpp"

using namespace gw::particles;
using namespace gw::particles::test;

// Virial pressure vs Henderson (2D) / Carnahan-Starling (3D). The statistical error is
// estimated from 20 block averages; the run is sized so that it is below 0.3%.
TEST(EquationOfState, CarnahanStarling3DAtPacking01) { check_eos<3>(0.1, 1000, 400000); }
TEST(EquationOfState, CarnahanStarling3DAtPacking03) { check_eos<3>(0.3, 1000, 400000); }
TEST(EquationOfState, CarnahanStarling3DAtPacking045) { check_eos<3>(0.45, 1000, 1000000); }
TEST(EquationOfState, Henderson2DAtPacking01) { check_eos<2>(0.1, 1000, 400000); }
TEST(EquationOfState, Henderson2DAtPacking03) { check_eos<2>(0.3, 1000, 400000); }
TEST(EquationOfState, Henderson2DAtPacking045) { check_eos<2>(0.45, 1000, 1000000); }

// A velocity distribution with unit kurtosis (every component +-1) relaxes to the Maxwellian
// value <v^4>/<v^2>^2 = 3 within a few collisions per particle.
TEST(Relaxation, KurtosisReachesMaxwellBoltzmann) {
  const std::size_t N = 2000;
  auto p = periodic_box<3>(periodic_box_side<3>(N, 0.2));
  auto s = perturbed_lattice(p, N, 0.2, 1.0);
  for (std::size_t i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) s.velocity[i][k] = ((i >> k) & 1u) ? 1.0 : -1.0;
  Simulation<3> sim(p, s);
  auto kurtosis = [&] {
    const auto snap = sim.snapshot();
    double m2 = 0, m4 = 0;
    for (const auto& v : snap.velocity)
      for (int k = 0; k < 3; ++k) {
        m2 += v[k] * v[k];
        m4 += v[k] * v[k] * v[k] * v[k];
      }
    const double n = 3.0 * N;
    return (m4 / n) / ((m2 / n) * (m2 / n));
  };
  EXPECT_NEAR(kurtosis(), 1.0, 1e-12);
  sim.run_until(5.0);  // about 25 collisions per particle
  // Average over 40 snapshots one mean free time apart. Sample kurtosis of a Gaussian from
  // n = 6000 values has standard error sqrt(24/n) = 0.063; 40 weakly correlated samples:
  // about 0.012. Tolerance 0.06 is 5 standard errors.
  double k = 0;
  for (int s_ = 0; s_ < 40; ++s_) {
    sim.run_until(sim.time() + 0.25);
    k += kurtosis() / 40;
  }
  EXPECT_NEAR(k, 3.0, 0.06);
}

// Homogeneous cooling: T(t) = T0 / (1 + t/tau)^2, tau = 2/zeta(T0), zeta from Enskog with the
// contact value chi of the equation of state (physics.md), over the first e-folding of T.
// Small boxes (no clustering or shear instability); T averaged over `runs` independent runs.
//
// Enskog's molecular chaos overestimates the cooling rate a little at these densities (the a2
// correction, -0.3 %, goes the other way), so T / T_Haff rises slowly above 1. Measured over two
// independent sets of 400 runs each (seeds 11-410 and 1000-1399; they agree within 0.1 %), at
// t = t_e k / 5, k = 1..5, with T_Haff(t_e) = T0 / e:
//   3D, N = 500, phi = 0.15: mean 1.0018 1.0046 1.0076 1.0098 1.0117, run-to-run sd 1.0 1.4 1.6 1.7 1.8 %
//   2D, N = 500, phi = 0.20: mean 1.0026 1.0060 1.0099 1.0146 1.0194, sd 1.2 1.7 1.9 2.0 2.2 %
// The test runs 100 other seeds and requires each mean within 4.5 standard errors of these
// (0.45-0.8 % in 3D, 0.55-1.0 % in 2D), so a 2 % error in T anywhere fails.
struct HaffReference {
  std::array<double, 5> mean, sd;
};
template <int D>
void check_haff(std::size_t N, double phi, double r, int runs, const HaffReference& ref) {
  const double T0 = 1.0;
  const double n = double(N) / std::pow(periodic_box_side<D>(N, phi), D);
  const double zeta = D == 2 ? std::sqrt(M_PI) * chi_2d(phi) * (1 - r * r) * n * std::sqrt(T0)
                             : 4 * std::sqrt(M_PI) / 3 * chi_3d(phi) * (1 - r * r) * n * std::sqrt(T0);
  const double tau = 2 / zeta;
  const double t_e = tau * (std::exp(0.5) - 1);  // T_Haff(t_e) = T0 / e
  std::array<double, 5> ratio{};
  for (int run = 0; run < runs; ++run) {
    auto p = periodic_box<D>(periodic_box_side<D>(N, phi));
    p.seed = 2000 + static_cast<std::uint64_t>(run);
    // Melt the lattice elastically first so cooling starts from an equilibrium fluid.
    Simulation<D> melt(p, perturbed_lattice(p, N, phi, T0));
    melt.run_for_events(20 * N);
    auto snap = melt.snapshot();
    InitialState<D> s;
    s.position.assign(snap.position.begin(), snap.position.end());
    s.velocity.assign(snap.velocity.begin(), snap.velocity.end());
    p.restitution = r;
    Simulation<D> cool(p, s);
    ASSERT_NEAR(2 * kinetic_energy(cool.snapshot()) / (D * double(N)), T0, 1e-9);
    for (int k = 1; k <= 5; ++k) {
      cool.run_until(t_e * k / 5);
      const double T = 2 * kinetic_energy(cool.snapshot()) / (D * double(N));
      ratio[k - 1] += T / (T0 / std::pow(1 + cool.time() / tau, 2)) / runs;
    }
  }
  for (std::size_t k = 0; k < 5; ++k) {
    const double tol = 4.5 * ref.sd[k] / std::sqrt(double(runs));
    EXPECT_NEAR(ratio[k], ref.mean[k], tol) << "t/tau = " << t_e * double(k + 1) / 5 / tau;
  }
}

TEST(HomogeneousCooling, HaffLaw3D) {
  check_haff<3>(500, 0.15, 0.9, 100,
                {{1.0018, 1.0046, 1.0076, 1.0098, 1.0117}, {0.010, 0.014, 0.016, 0.017, 0.018}});
}
TEST(HomogeneousCooling, HaffLaw2D) {
  check_haff<2>(500, 0.2, 0.9, 100,
                {{1.0026, 1.0060, 1.0099, 1.0146, 1.0194}, {0.012, 0.017, 0.019, 0.020, 0.022}});
}

// Dilute elastic disks on a thermal floor under gravity, open top: isothermal at T0, barometric
// <z - 1/2> = T0/(m g), and the wall contact theorem T0 n(contact) = m g N / l_x measured through
// the floor collision rate J = n(contact) sqrt(T0 / (2 pi m)) (Maxwellian flux at contact).
TEST(ThermalWall, IsothermalBarometricAndContactTheorem) {
  const double lx = 100, T0 = 20;
  const std::size_t N = 20;
  auto p = bed<2>(lx, WallSpec{WallKind::Thermal, 1.0, T0});
  p.grid_top = 100;
  p.seed = 5;
  Simulation<2> sim(p, perturbed_lattice(p, N, 0.05, T0));
  sim.run_until(200.0);
  const auto w0 = sim.stats().wall_collisions;
  const double t0 = sim.time(), t1 = t0 + 40000.0;
  double sz = 0, sT[2] = {0, 0};
  int samples = 0;
  for (double t = t0 + 5; t <= t1; t += 5, ++samples) {
    sim.run_until(t);
    const auto s = sim.snapshot();
    for (std::size_t i = 0; i < N; ++i) {
      sz += s.position[i][1] - 0.5;
      sT[0] += s.velocity[i][0] * s.velocity[i][0];
      sT[1] += s.velocity[i][1] * s.velocity[i][1];
    }
  }
  const double n_samp = double(samples) * double(N);
  // Flight time between floor hits ~ 2 sqrt(2 T0)/g = 12.6, so the ~8000 samples of 20
  // particles give ~6e4 nearly independent heights: standard error of <z>/(T0/g) ~ 0.5%.
  // Excluded volume at the floor packing (0.008) shifts <z> by about +1%.
  EXPECT_NEAR(sz / n_samp / (T0 / 1.0), 1.0, 0.03);
  EXPECT_NEAR(sT[0] / n_samp / T0, 1.0, 0.02);
  EXPECT_NEAR(sT[1] / n_samp / T0, 1.0, 0.02);
  // Floor hits: ~6e4, Poisson error 0.4%.
  const double J = double(sim.stats().wall_collisions - w0) / (lx * (t1 - t0));
  const double n_contact = J * std::sqrt(2 * M_PI / T0);
  EXPECT_NEAR(T0 * n_contact / (1.0 * double(N) / lx), 1.0, 0.02);
}

// Denser elastic disks on a thermal floor: hydrostatic equilibrium with the Henderson equation
// of state. The pressure at height z is m g sigma(z), sigma = particles above z per unit length
// (measured), so the local density must satisfy n T0 Z(n) = m g sigma(z) away from the floor
// (local density approximation; the gradient length T0/(m g) = 20 d is large). Floor packing
// about 0.3. Statistical error of each 1-d-wide bin density: about 0.4 % (8000 samples, ~15
// particles per bin, correlated over a few samples; the nine checked bins scatter by 0.4 %,
// at most 0.76 %); tolerance 1.5 %, so a 2 % error in the density or the EOS fails.
TEST(ThermalWall, HendersonHydrostaticProfile) {
  const double lx = 20, T0 = 20;
  const std::size_t N = 200;
  auto p = bed<2>(lx, WallSpec{WallKind::Thermal, 1.0, T0});
  p.grid_top = 80;
  p.seed = 9;
  Simulation<2> sim(p, perturbed_lattice(p, N, 0.4, T0));
  sim.run_until(100.0);
  const int nbins = 30;
  const double dz = 1.0;
  std::vector<double> count(nbins, 0.0), above(nbins, 0.0);
  int samples = 0;
  for (double t = 101; t <= 8100; t += 1, ++samples) {
    sim.run_until(t);
    const auto s = sim.snapshot();
    for (const auto& x : s.position) {
      const int b = static_cast<int>(x[1] / dz);
      if (b < nbins) count[b] += 1;
      for (int k = 0; k < nbins; ++k)
        if (x[1] > (k + 0.5) * dz) above[k] += 1;
    }
  }
  auto n_of_pressure = [&](double P) {  // invert n T0 Z(pi n / 4) = P by bisection
    double lo = 0, hi = 4 / M_PI;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mid * T0 * henderson_Z(M_PI * mid / 4) < P ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  for (int k = 3; k < 20; k += 2) {  // from 3 d above the floor to where the gas is dilute
    const double n = count[k] / (samples * lx * dz);
    const double sigma = above[k] / (samples * lx);
    const double n_eos = n_of_pressure(1.0 * sigma);
    EXPECT_NEAR(n / n_eos, 1.0, 0.015) << "z = " << (k + 0.5) * dz << ", packing " << M_PI * n / 4;
  }
  EXPECT_EQ(sim.stats().overlapped_pairs, 0u);
}

// Elastic periodic gas: the virial pressure tensor is isotropic with zero off-diagonal parts.
TEST(EquationOfState, PressureTensorIsotropic) {
  const std::size_t N = 1000;
  auto p = periodic_box<3>(periodic_box_side<3>(N, 0.3));
  Simulation<3> sim(p, perturbed_lattice(p, N, 0.3, 1.0));
  sim.run_for_events(20 * N);
  sim.reset_pressure();
  sim.run_for_events(400000);
  const auto P = sim.pressure();
  const double ps = P.scalar();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      EXPECT_NEAR(P.total(a, b) / ps, a == b ? 1.0 : 0.0, 0.02) << a << b;
}
