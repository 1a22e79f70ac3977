// The phase-resolved comparison's pieces: the continuum's phase-bin averages of constructed periodic
// fields (exact), the identity "all bins together = the time average over whole periods", the frame
// of the moving-floor continuum on the particles' grid, the phase convention shared by the engine
// and the continuum's floor, and the sample phases of a case.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "gw/common/error.hpp"
#include "gw/compare/phase.hpp"
#include "gw/compare/setup.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/dynamic_run.hpp"
#include "gw/continuum/floor.hpp"
#include "gw/particles/vibration.hpp"

namespace gw {
namespace {

namespace names = fields::names;
constexpr double kTwoPi = 2 * std::numbers::pi;

// column-vibrated sampled for 8 phase bins: T / 40 at the midpoints (5 phases per bin).
const std::vector<std::string> kEightBins = {"coarsegrain.phase_bins=8", "run.sample_interval=0.005235987755982988",
                                             "run.sample_phase=0.0125"};

config::Case column(std::vector<std::string> sets = kEightBins) { return config::load_case("column-vibrated", sets); }

/// A profile on `grid` with the given values in every cell.
fields::FieldSet profile(const fields::Grid& grid, double n, double T, double u) {
  fields::FieldSet f;
  f.grid = grid;
  const std::size_t k = grid.size();
  auto add = [&](const char* name, double v) {
    fields::Field x;
    x.name = name;
    x.value.assign(k, v);
    f.add(x);
  };
  add(names::number_density, n);
  add(names::packing_fraction, 0.5 * n);
  add(names::temperature, T);
  add(names::velocity_z, u);
  return f;
}

// n = 2 + cos(2 pi phi), u = u0 sin(2 pi phi), T = T0 at the midpoints of 32 sub-intervals (4 per
// bin of 8). Mean of cos(2 pi x) over m points spaced h about c: cos(2 pi c) sin(m pi h)/(m sin(pi h)).
TEST(PhaseAverager, BinAveragesOfAConstructedPeriodicField) {
  const int bins = 8, K = 32, m = 4, D = 3;
  const double u0 = 1.5, T0 = 0.7, mass = 2.0;
  const fields::Grid grid = fields::Grid::uniform_1d(0, 3, 3);
  compare::PhaseAverager avg(bins, grid, D, mass);
  for (int rep = 0; rep < 3; ++rep)  // three periods: the averages are per frame, not per period
    for (int j = 0; j < K; ++j) {
      const double ph = (j + 0.5) / K;
      avg.add(ph, profile(grid, 2 + std::cos(kTwoPi * ph), T0, u0 * std::sin(kTwoPi * ph)));
    }
  const auto r = avg.results();
  ASSERT_EQ(r.size(), 8u);
  const double h = 1.0 / K, shrink = std::sin(m * std::numbers::pi * h) / (m * std::sin(std::numbers::pi * h));
  for (int b = 0; b < bins; ++b) {
    EXPECT_EQ(avg.frames(b), 3 * m);
    const double c = (b + 0.5) / bins;
    // Discrete means: <cos>, <sin>, <cos^2> = (1 + <cos 4 pi x>)/2, <sin cos> = <sin 4 pi x>/2.
    const double shrink2 = std::sin(2 * m * std::numbers::pi * h) / (m * std::sin(2 * std::numbers::pi * h));
    const double mc = std::cos(kTwoPi * c) * shrink, ms = std::sin(kTwoPi * c) * shrink;
    const double mc2 = 0.5 * (1 + std::cos(2 * kTwoPi * c) * shrink2), msc = 0.5 * std::sin(2 * kTwoPi * c) * shrink2;
    const double n = 2 + mc;
    const double nu = u0 * (2 * ms + msc);
    // <n u^2> = u0^2 <(2 + cos) sin^2> = u0^2 (2 <sin^2> + <cos sin^2>), <cos sin^2> = (<cos> - <cos 3x>)/4.
    const double shrink3 = std::sin(3 * m * std::numbers::pi * h) / (m * std::sin(3 * std::numbers::pi * h));
    const double mcs2 = 0.25 * (mc - std::cos(3 * kTwoPi * c) * shrink3);
    const double nu2 = u0 * u0 * (2 * (1 - mc2) + mcs2);
    const double T = T0 + mass * (nu2 - nu * nu / n) / (D * n);
    for (std::size_t i = 0; i < grid.size(); ++i) {
      EXPECT_NEAR(r[b].at(names::number_density).value[i], n, 1e-14);
      EXPECT_NEAR(r[b].at(names::packing_fraction).value[i], 0.5 * n, 1e-14);
      EXPECT_NEAR(r[b].at(names::velocity_z).value[i], nu / n, 1e-14);
      EXPECT_NEAR(r[b].at(names::temperature).value[i], T, 1e-13);
      EXPECT_NEAR(r[b].at(names::nT).value[i], n * T, 1e-13);
    }
    EXPECT_DOUBLE_EQ(std::get<double>(r[b].metadata.at("phase.lo")), kTwoPi * b / bins);
    EXPECT_DOUBLE_EQ(std::get<double>(r[b].metadata.at("phase.hi")), kTwoPi * (b + 1) / bins);
  }
  // The velocity's change across a bin is temperature: at u0 = 1.5 it is a visible part of T.
  EXPECT_GT(r[2].at(names::temperature).value[0] - T0, 1e-3);
}

TEST(PhaseAverager, RefusesEmptyBinsAndOtherGrids) {
  const fields::Grid grid = fields::Grid::uniform_1d(0, 2, 2);
  compare::PhaseAverager avg(4, grid, 2, 1.0);
  avg.add(0.1, profile(grid, 1, 1, 0));
  EXPECT_THROW((void)avg.results(), Error);
  EXPECT_THROW(avg.add(0.3, profile(fields::Grid::uniform_1d(0, 2, 4), 1, 1, 0)), Error);
  EXPECT_THROW(avg.add(1.0, profile(grid, 1, 1, 0)), Error);
}

// Same phase convention on both sides: phase 0 at t = 0, the floor rising there, z_w = +A at a
// quarter period, for both shapes.
TEST(PhaseConvention, EngineAndContinuumFloorsMoveAlike) {
  for (auto [pshape, cshape] : {std::pair{particles::DriveShape::Sine, continuum::FloorShape::sine},
                                std::pair{particles::DriveShape::Biparabolic, continuum::FloorShape::biparabolic}}) {
    const particles::vibration::FloorMotion engine(pshape, 0.1, 30.0);
    continuum::FloorDrive floor;
    floor.shape = cshape;
    floor.amplitude = 0.1;
    floor.frequency = 30.0;
    const double T = floor.period();
    EXPECT_DOUBLE_EQ(engine.period(), T);
    EXPECT_EQ(engine.position(0.0), 0.0);
    EXPECT_GT(engine.velocity(0.0), 0.0);
    EXPECT_NEAR(floor.position(0.25 * T), 0.1, 1e-15);
    for (int k = 0; k < 50; ++k) {
      const double t = 7.3 * T * k / 50;
      EXPECT_NEAR(engine.position(t), floor.position(t), 1e-14) << t;
      EXPECT_NEAR(engine.velocity(t), floor.velocity(t), 1e-12) << t;
      EXPECT_NEAR(engine.phase(t) / kTwoPi, std::fmod(t / T, 1.0), 1e-12) << t;
    }
  }
}

TEST(PhaseSampling, MidpointsOfTheCasePhases) {
  const auto s = compare::phase_sampling(column());
  ASSERT_EQ(s.bins, 8);
  ASSERT_EQ(s.phases.size(), 40u);
  for (std::size_t j = 0; j < 40; ++j) {
    EXPECT_NEAR(s.phases[j], (static_cast<double>(j) + 0.5) / 40, 1e-15);
    // The coarse-grainer's bin (floor(phase B)): five phases in every bin, none near an edge.
    EXPECT_EQ(static_cast<std::size_t>(s.phases[j] * 8), j / 5);
  }
  const config::Case plain = column(std::vector<std::string>{});
  EXPECT_EQ(plain.coarsegrain.phase_bins, 0) << config::to_toml(plain);
  EXPECT_THROW((void)compare::phase_sampling(plain), Error);  // no bins
}

// The moving-floor continuum on the particles' grid: the lab frame, z from the floor's rest level.
// A resolved floor carries the gas: at a quarter period (z_w = +A) nothing lies below A, at three
// quarters (z_w = -A) part of the lowest cell lies below z = 0, off the grid. A floor at rest keeps
// its lowest face at 0. wall_offset = "centres" shifts everything up by d/2.
TEST(ContinuumPhaseFields, TheMovingFloorContinuumIsInTheLabFrame) {
  const config::Case c = column();
  const double A = c.drive.amplitude, N = 300.0 / 25.0;
  const fields::Grid fine = fields::Grid::uniform_1d(0, 30, 600);  // 0.05 d bins
  auto mass = [&](const fields::FieldSet& f) {
    double m = 0;
    for (double n : f.at(names::number_density).value) m += n * 0.05;
    return m;
  };
  for (const bool resolved : {true, false}) {
    const auto p = compare::dynamic_params(c, "kinetic", 30, resolved, 1e-6);
    EXPECT_EQ(p.floor_resolved, resolved);
    EXPECT_EQ(p.bottom, continuum::BottomWall::moving_floor);
    EXPECT_EQ(p.initial, continuum::InitialProfile::steady);
    const double T = p.floor.period();
    continuum::DynamicRun run(p);
    std::vector<continuum::DynamicSolution> at;
    run.advance(0.75 * T, {0.25 * T, 0.75 * T}, [&](const continuum::DynamicFrame& f) { at.push_back(f.profile); });
    ASSERT_EQ(at.size(), 2u);
    const auto up = compare::continuum_phase_fields(c, at[0], fine);
    const auto down = compare::continuum_phase_fields(c, at[1], fine);
    if (resolved) {
      EXPECT_NEAR(at[0].z_faces.front(), A, 1e-9);
      EXPECT_NEAR(at[1].z_faces.front(), -A, 1e-9);
      EXPECT_EQ(up.at(names::number_density).value[0], 0.0);  // [0, 0.05]
      EXPECT_EQ(up.at(names::number_density).value[1], 0.0);  // [0.05, 0.1]
      EXPECT_GT(up.at(names::number_density).value[2], 0.0);
      EXPECT_NEAR(mass(up), N, 1e-9 * N);
      EXPECT_LT(mass(down), N - 1e-3);  // the gas below z = 0 is off the grid
    } else {
      EXPECT_EQ(at[0].z_faces.front(), 0.0);
      EXPECT_EQ(at[1].z_faces.front(), 0.0);
      EXPECT_GT(up.at(names::number_density).value[0], 0.0);
      EXPECT_NEAR(mass(up), N, 1e-9 * N);
      EXPECT_NEAR(mass(down), N, 1e-9 * N);
    }
    // The case's wall offset shifts the profile as it shifts the steady one.
    config::Case centred = column();
    centred.continuum.wall_offset = config::WallOffset::centres;
    const auto shifted = compare::continuum_phase_fields(centred, at[0], fine);
    for (std::size_t i = 0; i + 10 < fine.nz(); ++i) {
      const double v = up.at(names::number_density).value[i];  // the same cell, up to the shift's round-off
      EXPECT_NEAR(shifted.at(names::number_density).value[i + 10], v, 1e-13 * std::abs(v)) << i;
    }
    EXPECT_EQ(shifted.at(names::number_density).value[9], 0.0);
  }
  config::Case thermal = config::load_case("leidenfrost");
  EXPECT_THROW((void)compare::dynamic_params(thermal, "rivas2015", 30, true, 1e-6), InputError);
}

// Physics identity: with the same number of frames in every bin, the mean over the bins of the
// continuum's phase-averaged density is its time average over whole periods, exactly for the
// frames used (round-off) and up to the quadrature of the phases (40 midpoints per period) against a
// finely resolved time average of the same run; the periodic state is reached and judged converged.
TEST(PhaseContinuum, AllBinsTogetherAreTheTimeAverageOverWholePeriods) {
  const config::Case c = column();
  const fields::Grid grid = fields::Grid::uniform_1d(0, 30, 30);
  compare::PhaseContinuumOptions o;
  o.cells = 30;
  o.warmup_periods = 40;
  o.block_periods = 5;
  o.max_periods = 60;
  o.tolerance = 1e-2;
  const auto r = compare::run_phase_continuum(c, "kinetic", grid, o);
  ASSERT_EQ(r.bins.size(), 8u);
  EXPECT_TRUE(r.converged) << r.block_change.back();
  EXPECT_LT(std::abs(r.budget_residual), 1e-4);
  const double T = 2 * std::numbers::pi / c.drive.frequency;
  const int first = r.periods - r.averaged_periods;

  // The same run again, every frame of the last block (40 phases) and a fine grid of times.
  auto p = compare::dynamic_params(c, "kinetic", 30, true, o.rtol);
  p.t_max = (o.max_periods + 1) * T;
  continuum::DynamicRun run(p);
  run.advance(first * T, {}, {});
  const int fine = 400;
  std::vector<double> times;
  for (int k = 0; k < r.averaged_periods * fine; ++k) times.push_back(first * T + (k + 0.5) * T / fine);
  std::vector<double> mean(grid.size(), 0.0);
  run.advance(r.periods * T, times, [&](const continuum::DynamicFrame& f) {
    const auto prof = compare::continuum_phase_fields(c, f.profile, grid);
    const double w = 1.0 / static_cast<double>(times.size());
    for (std::size_t i = 0; i < grid.size(); ++i) mean[i] += prof.at(names::number_density).value[i] * w;
  });
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    double over_bins = 0;
    for (const auto& b : r.bins) over_bins += b.at(names::number_density).value[i] / static_cast<double>(r.bins.size());
    worst = std::max(worst, std::abs(over_bins - mean[i]));
    scale = std::max(scale, mean[i]);
  }
  EXPECT_LT(worst, 1e-3 * scale) << worst << " of " << scale;
}

TEST(PhaseChange, LargestRelativeL2ChangeOfDensityAndTemperature) {
  const fields::Grid grid = fields::Grid::uniform_1d(0, 2, 2);
  compare::PhaseAverager a(1, grid, 3, 1.0), b(1, grid, 3, 1.0);
  a.add(0.5, profile(grid, 1.0, 2.0, 0.0));
  b.add(0.5, profile(grid, 1.0, 2.2, 0.0));
  EXPECT_NEAR(compare::phase_change(a.results(), b.results()), 0.2 / 2.2, 1e-12);
  EXPECT_EQ(compare::phase_change(b.results(), b.results()), 0.0);
}

}  // namespace
}  // namespace gw
