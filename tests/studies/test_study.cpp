// Scaling studies: the case <-> scaling::System mapping, the plan, and (validation / long builds
// of this file) a real three-size study of the quasi-elastic column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <algorithm>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gw/analysis/statistics.hpp"
#include "gw/common/error.hpp"
#include "gw/config/case.hpp"
#include "gw/studies/analysis.hpp"
#include "gw/studies/plan.hpp"
#include "gw/studies/report.hpp"
#include "gw/studies/scaling.hpp"
#include "gw/studies/vibrated.hpp"
#include "gw/studies/workers.hpp"
#if !defined(GW_STUDY_VALIDATION) && !defined(GW_STUDY_LONG)
#include "gw/compare/plot.hpp"
#include "plot.hpp"
#endif

namespace fs = std::filesystem;
using namespace gw;
namespace st = gw::studies;
namespace sc = gw::studies::scaling;

namespace {

// Per process: the unit, validation and long builds of this file (and other checkouts on the same
// machine) run at the same time and must not share (or delete) each other's directories.
std::vector<fs::path>& scratch_dirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}

[[maybe_unused]] fs::path scratch(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("gw-test-study-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  scratch_dirs().push_back(dir);
  return dir;
}

// The directories are removed after a fully passing run and kept for inspection otherwise.
struct ScratchCleanup : ::testing::Environment {
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    std::error_code ec;
    for (const auto& d : scratch_dirs()) fs::remove_all(d, ec);
  }
};
[[maybe_unused]] const auto* const kScratchCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

}  // namespace

#if !defined(GW_STUDY_VALIDATION) && !defined(GW_STUDY_LONG)

TEST(StudyMapping, ReferenceSystemOfTheQuasiElasticColumn) {
  const auto c = config::load_case("column-quasielastic");
  const auto s = st::system_of(c);
  EXPECT_EQ(s.dimension, 2);
  EXPECT_EQ(s.d, 1.0);
  EXPECT_EQ(s.N, 60);
  EXPECT_EQ(s.lx, 5.0);
  EXPECT_EQ(s.r, 0.99);
  EXPECT_EQ(s.container, sc::Container::column);
  EXPECT_EQ(s.drive, sc::Drive::thermal_wall);
  EXPECT_EQ(s.T0, 10.0);
  EXPECT_EQ(s.v_min, 0.0);
}

TEST(StudyMapping, MemberCaseFollowsTheLawsAndMapsBack) {
  auto ref = config::load_case("column-quasielastic", {"collision.v_min=1e-6", "collision.tc=0.01"});
  const auto s1 = st::system_of(ref);
  const auto sd = sc::rescale(s1, 0.5);
  const auto c = st::case_of(ref, sd, "half");
  EXPECT_EQ(c.info.name, "half");
  EXPECT_FALSE(c.info.check);
  EXPECT_EQ(c.system.diameter, 0.5);
  EXPECT_EQ(c.system.mass, 0.25);  // d^2 at equal material density (2D)
  EXPECT_EQ(c.system.lateral_size, std::vector<double>{2.5});
  EXPECT_EQ(c.system.n_particles, 120);
  // 1 - r^2 loses ~1e-16 absolute (relative 1e-14 here) from r near 1.
  EXPECT_NEAR(1.0 - c.collision.restitution * c.collision.restitution, 0.25 * (1.0 - 0.99 * 0.99), 1e-15);
  EXPECT_EQ(c.continuum.restitution, c.collision.restitution);
  EXPECT_EQ(c.drive.temperature, 2.5);  // k_B T0 = m (k_B T0 / m) = 0.25 x 10
  EXPECT_DOUBLE_EQ(c.collision.v_min, 1e-6 * std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(c.collision.tc, 0.005);
  EXPECT_EQ(c.initial.temperature, 0.25 * ref.initial.temperature);
  // Hydrodynamic parameters are invariant in reference units.
  EXPECT_EQ(c.run.duration, ref.run.duration);
  EXPECT_EQ(c.run.sample_interval, ref.run.sample_interval);
  EXPECT_EQ(c.coarsegrain.bin_width, ref.coarsegrain.bin_width);
  // Back to a System: the same member (T0/m invariant).
  const auto back = st::system_of(c);
  EXPECT_EQ(back.d, sd.d);
  EXPECT_EQ(back.N, sd.N);
  EXPECT_EQ(back.lx, sd.lx);
  EXPECT_EQ(back.r, sd.r);
  EXPECT_EQ(back.T0, 10.0);
  EXPECT_EQ(back.v_min, sd.v_min);
  // And the resolved case is what its file loads as.
  EXPECT_EQ(config::parse_case(config::to_toml(c), "half.toml"), c);
}

TEST(StudyMapping, ThreeDimensionalColumn) {
  const auto ref = config::load_case("column-3d");
  const auto c = st::case_of(ref, sc::rescale(st::system_of(ref), 0.5), "c3");
  EXPECT_EQ(c.system.mass, 0.125);
  EXPECT_EQ(c.system.lateral_size, (std::vector<double>{2.5, 2.5}));
  EXPECT_EQ(c.system.n_particles, 200);  // [N]_d = d^-1 in a column
  EXPECT_EQ(c.drive.temperature, 30.0 * 0.125);
}

TEST(StudyMapping, RefusesWhatTheStudyCannotRunNamingTheKey) {
  auto expect_key = [](const config::Case& c, const std::string& key) {
    try {
      st::system_of(c);
      FAIL() << "expected a refusal naming " << key;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + key + "'"), std::string::npos) << e.what();
    }
  };
  auto c = config::load_case("column-quasielastic", {"system.lateral_boundary=[\"elastic\"]"});
  expect_key(c, "system.lateral_boundary");
  c = config::load_case("column-quasielastic", {"system.top=\"wall\"", "system.height=100"});
  expect_key(c, "system.top");
  // Vibrated boxes: walls and floor must not dissipate (the laws assume it, thesis sec. 5.4).
  c = config::load_case("column-vibrated", {"system.lateral_boundary=[\"dissipative\", \"elastic\"]",
                                            "system.wall_restitution=0.9"});
  expect_key(c, "system.lateral_boundary");
  c = config::load_case("column-vibrated", {"collision.wall_restitution_floor=0.9"});
  expect_key(c, "collision.wall_restitution_floor");
  // At the reference's size only (a study over S) no law applies: the walls are kept as they are.
  const auto dbc = config::load_case("column-vibrated", {"system.lateral_boundary=[\"dissipative\", \"elastic\"]",
                                                         "system.wall_restitution=0.9",
                                                         "collision.wall_restitution_floor=0.9", "collision.wall_tc=true"});
  EXPECT_NO_THROW(st::system_of(dbc, sc::Container::column, true));
  st::PlanOptions po;
  po.strengths = {9.0, 16.0};
  const auto plan = st::make_plan(dbc, {1.0}, scratch("dbc"), "dbc", po);
  ASSERT_EQ(plan.members.size(), 2u);
  for (const auto& m : plan.members) {
    EXPECT_EQ(m.resolved.system.lateral_boundary, dbc.system.lateral_boundary);
    EXPECT_EQ(m.resolved.system.wall_restitution, 0.9);
    EXPECT_EQ(m.resolved.collision.wall_restitution_floor, 0.9);
    EXPECT_TRUE(m.resolved.collision.wall_tc);
  }
  EXPECT_THROW(st::make_plan(dbc, {1.0, 0.5}, scratch("dbc2"), "dbc2", po), InputError) << "other sizes: refused";
  c = config::load_case("column-vibrated",
                        {"collision.normal=\"velocity-dependent\"", "collision.r0=0.9", "collision.v0=1"});
  expect_key(c, "collision.normal");
  // A wide (convection) study needs a vibrated box.
  try {
    st::system_of(config::load_case("column-quasielastic"), sc::Container::wide);
    FAIL() << "a thermal-wall wide study must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'drive.type'"), std::string::npos) << e.what();
  }
}

TEST(StudyVibratedMapping, ColumnReferenceAndMemberRoundTrip) {
  const auto ref = config::load_case("column-vibrated");
  const auto s1 = st::system_of(ref);
  EXPECT_EQ(s1.dimension, 3);
  EXPECT_EQ(s1.N, 300);
  EXPECT_EQ(s1.lx, 5.0);
  EXPECT_EQ(s1.ly, 5.0);
  EXPECT_EQ(s1.r, 0.9);
  EXPECT_EQ(s1.drive, sc::Drive::vibration);
  EXPECT_EQ(s1.container, sc::Container::column);
  EXPECT_EQ(s1.A_f, 0.1);
  EXPECT_EQ(s1.w_f, 30.0);
  EXPECT_EQ(s1.v_min, 1e-10);
  const auto sd = sc::rescale(s1, 0.25);
  const auto c = st::case_of(ref, sd, "quarter");
  EXPECT_EQ(c.system.diameter, 0.25);
  EXPECT_EQ(c.system.mass, 0.25 * 0.25 * 0.25);
  EXPECT_EQ(c.system.lateral_size, (std::vector<double>{1.25, 1.25}));
  EXPECT_EQ(c.system.n_particles, 1200);  // [N]_d = d^-1 in a column
  EXPECT_DOUBLE_EQ(c.drive.amplitude, 0.025);           // [A_f]_d = d
  EXPECT_DOUBLE_EQ(c.drive.frequency, 60.0);            // [w_f]_d = d^-1/2
  EXPECT_DOUBLE_EQ(c.drive.strength, 9.0);              // S invariant
  EXPECT_DOUBLE_EQ(c.run.sample_interval, 0.5 * ref.run.sample_interval);  // 0.05 T at every d
  EXPECT_NEAR(c.run.sample_interval * c.drive.frequency / (2 * M_PI), 0.05, 1e-15);
  EXPECT_NEAR(1.0 - c.collision.restitution * c.collision.restitution, 0.0625 * 0.19, 1e-15);
  EXPECT_DOUBLE_EQ(c.collision.tc, 0.25 * ref.collision.tc);
  EXPECT_DOUBLE_EQ(c.collision.v_min, 0.5e-10);
  EXPECT_EQ(c.run.duration, ref.run.duration);  // hydrodynamic times invariant
  // Case -> System gives the member back, and S_d -> S_1 gives the reference.
  const auto back = st::system_of(c);
  EXPECT_EQ(back.N, sd.N);
  EXPECT_EQ(back.A_f, sd.A_f);
  EXPECT_EQ(back.w_f, sd.w_f);
  EXPECT_EQ(back.r, sd.r);
  const auto one = sc::rescale(back, 1.0);
  EXPECT_EQ(one.N, 300);
  EXPECT_NEAR(one.A_f, 0.1, 1e-15);
  EXPECT_NEAR(one.w_f, 30.0, 1e-13);
  EXPECT_NEAR(one.r, 0.9, 1e-14);
  EXPECT_EQ(config::parse_case(config::to_toml(c), "quarter.toml"), c);
}

TEST(StudyVibratedMapping, WideBoxKeepsLxAndScalesN) {
  const auto ref = config::load_case("wide-box");
  const auto s1 = st::system_of(ref, sc::Container::wide);
  EXPECT_EQ(s1.N, 3000);
  EXPECT_EQ(sc::effective_dimension(s1), 2);
  const auto c = st::case_of(ref, sc::rescale(s1, 0.5), "half");
  EXPECT_EQ(c.system.lateral_size, (std::vector<double>{50.0, 2.5}));
  EXPECT_EQ(c.system.n_particles, 12000);  // [N]_d = d^-2
  const auto back = st::system_of(c, sc::Container::wide);
  EXPECT_EQ(back.lx, 50.0);
  EXPECT_EQ(back.N, 12000);
}

TEST(StudyVibratedPlan, FamiliesOverStrengthAndResolvedCases) {
  const auto ref = config::load_case("wide-box");
  st::PlanOptions po;
  po.container = sc::Container::wide;
  po.strengths = st::parse_strength_list("9,25");
  const auto plan = st::make_plan(ref, sc::parse_d_list("1,1/2"), scratch("vplan"), "w", po);
  ASSERT_EQ(plan.members.size(), 4u);
  EXPECT_EQ(plan.members[0].label, "S-9-d-1");
  EXPECT_EQ(plan.members[3].label, "S-25-d-0.5");
  for (const auto& m : plan.members) {
    EXPECT_TRUE(m.vibrated);
    EXPECT_EQ(m.fields, "xz");
    EXPECT_DOUBLE_EQ(m.resolved.drive.strength, m.strength);
    EXPECT_DOUBLE_EQ(m.resolved.drive.amplitude, 0.1 * m.system.d);
    // w = sqrt(S g d) / A at d and 0.05 T sampling for every S and d.
    EXPECT_NEAR(m.resolved.drive.frequency, std::sqrt(m.strength * m.system.d) / (0.1 * m.system.d), 1e-12);
    EXPECT_NEAR(m.resolved.run.sample_interval * m.resolved.drive.frequency / (2 * M_PI), 0.05, 1e-14);
  }
  EXPECT_DOUBLE_EQ(plan.members[0].resolved.drive.frequency, 30.0);
  st::write_cases(plan);
  for (const auto& m : plan.members) EXPECT_EQ(config::load_case_file(m.case_file), m.resolved);
  // A study over S needs a vibrated case; a vibrated study needs a fixed grid height.
  EXPECT_THROW(st::make_plan(config::load_case("column-quasielastic"), {1.0}, scratch("vplan2"), "x", po),
               InputError);
  EXPECT_THROW(st::make_plan(config::load_case("column-vibrated", {"coarsegrain.z_max=0"}), {1.0},
                             scratch("vplan3"), "x"),
               InputError);
  // Windows of C need x-z maps: refused for a column study before anything runs.
  EXPECT_THROW(st::make_plan(config::load_case("column-vibrated", {"check.convection_window=0.5"}), {1.0},
                             scratch("vplan4"), "x"),
               InputError);
  EXPECT_THROW(st::parse_strength_list("9,,3"), InputError);
  EXPECT_THROW(st::parse_strength_list("9,-1"), InputError);
  EXPECT_THROW(st::parse_strength_list("9,9"), InputError);
  EXPECT_THROW(st::parse_strength_list("x"), InputError);
}

TEST(StudyPlan, RejectsInvalidDiameterWithTheGeneratorsMessage) {
  const auto ref = config::load_case("column-quasielastic", {"coarsegrain.z_max=60"});
  try {
    st::make_plan(ref, {1.0, 8.0}, scratch("reject"), "x");
    FAIL() << "d = 8 > 1/sqrt(1 - 0.99^2) = 7.09 must be rejected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("7.08"), std::string::npos) << e.what();
  }
}

TEST(StudyPlan, WritesResolvedMemberCasesOnACommonGrid) {
  const auto ref = config::load_case("column-quasielastic");
  const auto dir = scratch("plan");
  const auto plan = st::make_plan(ref, sc::parse_d_list("1,1/2,1/4"), dir, "p");
  ASSERT_EQ(plan.members.size(), 3u);
  EXPECT_GT(plan.z_max, 20.0);  // the 12-layer bed is ~30 d high
  EXPECT_EQ(std::fmod(plan.z_max, ref.coarsegrain.bin_width), 0.0);
  st::write_cases(plan);
  for (const auto& m : plan.members) {
    EXPECT_EQ(m.resolved.coarsegrain.z_max, plan.z_max);
    EXPECT_EQ(m.resolved.coarsegrain.bin_width, ref.coarsegrain.bin_width);
    EXPECT_EQ(config::load_case_file(m.case_file), m.resolved) << m.case_file;
    EXPECT_FALSE(st::member_done(m));
  }
  EXPECT_EQ(plan.members[2].label, "d-0.25");
  EXPECT_EQ(plan.members[2].resolved.system.n_particles, 240);
  EXPECT_NE(st::table(plan).find("0.25"), std::string::npos);
}

TEST(StudyAnalysis, RelativeL2MaskAndTotals) {
  EXPECT_DOUBLE_EQ(st::relative_l2({1, 2, 100}, {1, 1, 1}, {true, true, false}), std::sqrt(1.0 / 2.0));
  const auto g = fields::Grid::uniform_1d(0, 4, 4);
  EXPECT_EQ(st::bed_mask(g, {0.5, 0.5, 0.005, 0.5}, 1.0, 0.01), (std::vector<bool>{false, true, false, true}));
  fields::FieldSet fs;
  fs.grid = g;
  fs.add({"number_density", "", "", false, {1, 1, 2, 0}, {}, {}});
  fs.add({"temperature", "", "", true, {2, 2, 5, NAN}, {}, {}});
  fs.add({"dissipation", "", "", false, {0.5, 0.25, 0.25, 0}, {}, {}});
  EXPECT_DOUBLE_EQ(st::total_dissipation(fs), 1.0);
  EXPECT_DOUBLE_EQ(st::total_temperature_per_mass(fs, 2.0), (2 + 2 + 10) / 4.0 / 2.0);
}

// The deviation's error is the first-order propagation of both profiles' errors: against finite
// differences of relative_l2 for every cell of both profiles.
TEST(StudyAnalysis, DeviationErrorIsTheLinearPropagation) {
  const std::vector<bool> mask{true, true, true, false};
  const st::Profile exact{{3.0, 0.0, 4.0, 9.0}, {}};
  // Against an exact profile only a's errors count: a - b = (1, 0, 0), |b| = 5 -> D = 1/5,
  // dD/da = (1/5, 0, 0), so the error is 0.5 / 5.
  const auto d1 = st::relative_deviation({{4.0, 0.0, 4.0, 5.0}, {0.5, 0.2, 0.1, 7.0}}, exact, mask);
  EXPECT_DOUBLE_EQ(d1.value, 0.2);
  EXPECT_NEAR(d1.error, 0.1, 1e-15);
  const st::Profile a{{1.3, 0.8, 2.5, 1.0}, {0.05, 0.02, 0.04, 1.0}}, b{{1.1, 0.9, 2.2, 1.0}, {0.03, 0.01, 0.06, 1.0}};
  const auto d = st::relative_deviation(a, b, mask);
  double var = 0;
  for (const auto* p : {&a, &b})
    for (std::size_t i = 0; i < 3; ++i) {
      const double h = 1e-6;
      auto up = a, dn = a, bu = b, bd = b;
      (p == &a ? up : bu).value[i] += h;
      (p == &a ? dn : bd).value[i] -= h;
      const double g = (st::relative_l2(up.value, bu.value, mask) - st::relative_l2(dn.value, bd.value, mask)) / (2 * h);
      var += g * g * p->error[i] * p->error[i];
    }
  EXPECT_DOUBLE_EQ(d.value, st::relative_l2(a.value, b.value, mask));
  EXPECT_NEAR(d.error, std::sqrt(var), 1e-8 * std::sqrt(var));
  EXPECT_EQ(st::relative_deviation(a, a, mask).error, 0.0) << "a profile against itself";
  EXPECT_TRUE(std::isnan(st::relative_deviation(a, {{0, 0, 0, 0}, {}}, mask).value)) << "no reference norm";
}

// Runs whose cells move together (a_k = b + c_k u): the deviation from b is |u| / |b| times the
// mean c, so its seed-to-seed error is |u| / |b| times the standard error of the c_k, exactly (the
// jackknife is exact for a linear statistic). Propagating the cells' own errors as independent
// gives sqrt(cells) times less for a uniform u.
TEST(StudyAnalysis, SeedDeviationKeepsTheCellsCorrelations) {
  const std::vector<bool> mask(4, true);
  const st::Profile b{{1.0, 2.0, 3.0, 4.0}, {}};
  const std::vector<double> c{0.1, 0.3, 0.2, 0.25};
  std::vector<st::Profile> runs;
  for (double ck : c) {
    st::Profile a{b.value, std::vector<double>(4, 0.0)};
    for (double& v : a.value) v += ck;  // u = (1, 1, 1, 1)
    runs.push_back(a);
  }
  const double nb = std::sqrt(1.0 + 4.0 + 9.0 + 16.0), nu = 2.0;
  const auto d = st::seed_deviation(runs, {b}, mask);
  EXPECT_NEAR(d.value, nu / nb * analysis::mean(c), 1e-14);
  EXPECT_NEAR(d.error, nu / nb * analysis::standard_error(c), 1e-14);
  const auto independent = st::relative_deviation(st::seed_mean(runs), b, mask);
  EXPECT_NEAR(independent.error, d.error / 2.0, 1e-14) << "the propagation treats the 4 cells as independent";
  // Both sides with runs: the two jackknife variances add (b's runs the same shape, shifted).
  std::vector<st::Profile> b_runs;
  for (double ck : c) {
    st::Profile p = b;
    for (double& v : p.value) v -= 0.01 * ck;
    b_runs.push_back(p);
  }
  const auto both = st::seed_deviation(runs, b_runs, mask);
  EXPECT_GT(both.error, d.error);
  EXPECT_THROW(st::seed_deviation({}, {b}, mask), Error);
}

// Seeds are averaged cell by cell with the seed-to-seed standard error; one seed keeps its errors.
TEST(StudyAnalysis, SeedMeanGivesTheSeedToSeedStandardError) {
  const st::Profile one{{1.0, 2.0}, {0.1, 0.2}};
  const auto m1 = st::seed_mean({one});
  EXPECT_EQ(m1.value, one.value);
  EXPECT_EQ(m1.error, one.error);
  const auto m = st::seed_mean({{{1.0, 2.0, 1.0}, {}}, {{3.0, 2.0, NAN}, {}}, {{5.0, 2.0, 1.0}, {}}});
  EXPECT_DOUBLE_EQ(m.value[0], 3.0);
  EXPECT_DOUBLE_EQ(m.error[0], 2.0 / std::sqrt(3.0));  // sample std 2 over sqrt(3)
  EXPECT_DOUBLE_EQ(m.value[1], 2.0);
  EXPECT_EQ(m.error[1], 0.0);
  EXPECT_TRUE(std::isnan(m.value[2]) && std::isnan(m.error[2])) << "a cell empty in one seed";
}

// Profiles linear in d extrapolate to their d = 0 values exactly; with equal errors s at
// d = 1, 1/2, 1/4 the intercept's error is s sqrt(sum d^2 / (n sum d^2 - (sum d)^2)) = s sqrt(1.5).
TEST(StudyAnalysis, ExtrapolationToZeroIsExactForProfilesLinearInD) {
  const std::vector<double> d{1.0, 0.5, 0.25}, c{0.4, 0.3, 0.1}, g{-0.2, 0.05, 0.02};
  std::vector<st::Profile> systems;
  for (double dk : d) {
    st::Profile p{{}, {0.01, 0.01, 0.0}};  // the last cell has no usable error
    for (std::size_t i = 0; i < c.size(); ++i) p.value.push_back(c[i] + dk * g[i]);
    systems.push_back(p);
  }
  const std::vector<bool> mask{true, true, false};
  const auto e = st::extrapolate_to_zero(d, systems, mask);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(e.profile.value[i], c[i], 1e-14);
    EXPECT_NEAR(e.profile.error[i], 0.01 * std::sqrt(1.5), 1e-15);
  }
  EXPECT_TRUE(std::isnan(e.profile.value[2]));
  EXPECT_NEAR(e.chi2, 0.0, 1e-20);
  EXPECT_EQ(e.dof, 2u) << "one degree of freedom in each of the two cells of the mask";
  EXPECT_THROW(st::extrapolate_to_zero({1.0}, {systems[0]}, mask), Error);
}

// Runs shifted along u = (1, 1, 1, 1) by E + s d + c_gk: the d -> 0 profile is b + (E + sum_g
// w_g mean_k c_gk) u, with w_g the weighted line's intercept coefficients, so the deviation is
// |E + sum_g w_g mean c_g| |u| / |b| and its jackknife error |u| / |b| times the standard error
// of z_k = sum_g w_g c_gk over the seeds k (a linear statistic: the jackknife is exact).
TEST(StudyAnalysis, ExtrapolatedDeviationAndItsJackknifeError) {
  const std::vector<bool> mask(4, true);
  const st::Profile b{{1.0, 2.0, 3.0, 4.0}, {}};
  const std::vector<double> d{1.0, 0.5, 0.25};
  const double s = 0.3;
  const std::vector<std::vector<double>> c{{0.01, -0.02, 0.03, 0.0}, {0.02, 0.0, -0.01, 0.015}, {-0.005, 0.01, 0.02, 0.0}};
  const double nb = std::sqrt(30.0), nu = 2.0;
  // Weighted intercept coefficients: w_g = W_g (Sxx - d_g Sx) / D, W_g = 1 / se(c_g)^2.
  std::vector<double> W;
  double S = 0, Sx = 0, Sxx = 0;
  for (std::size_t g = 0; g < d.size(); ++g) {
    const double se = analysis::standard_error(c[g]);
    W.push_back(1.0 / (se * se));
    S += W[g];
    Sx += W[g] * d[g];
    Sxx += W[g] * d[g] * d[g];
  }
  const double D = S * Sxx - Sx * Sx;
  std::vector<double> w;
  for (std::size_t g = 0; g < d.size(); ++g) w.push_back(W[g] * (Sxx - d[g] * Sx) / D);
  for (const double E : {0.0, 0.2}) {
    std::vector<std::vector<st::Profile>> runs(d.size());
    for (std::size_t g = 0; g < d.size(); ++g)
      for (double ck : c[g]) {
        st::Profile p = b;
        for (double& v : p.value) v += E + s * d[g] + ck;
        runs[g].push_back(p);
      }
    std::vector<double> z(4, 0.0);
    double zbar = 0;
    for (std::size_t k = 0; k < 4; ++k)
      for (std::size_t g = 0; g < d.size(); ++g) z[k] += w[g] * c[g][k];
    for (std::size_t g = 0; g < d.size(); ++g) zbar += w[g] * analysis::mean(c[g]);
    const auto dev = st::extrapolated_deviation(d, runs, b, mask);
    EXPECT_NEAR(dev.value, std::abs(E + zbar) * nu / nb, 1e-13) << "E = " << E;
    EXPECT_NEAR(dev.error, analysis::standard_error(z) * nu / nb, 1e-13) << "E = " << E;
    // The gap at d = 1 is mostly the s d term; only E survives d -> 0.
    const auto at_one = st::seed_deviation(runs[0], {b}, mask);
    EXPECT_GT(at_one.value, 0.25 * nu / nb);
    EXPECT_EQ(st::is_closure_error(dev, 0.0), E > 0) << "E = " << E;
  }
  // A floor of noise above the d -> 0 gap is no closure error.
  EXPECT_FALSE(st::is_closure_error({0.05, 0.001}, 0.03));
  EXPECT_TRUE(st::is_closure_error({0.05, 0.001}, 0.02));
}

// A finished member counts as done for a case that differs only in its continuum or check
// sections (the particle outputs do not depend on them), not for other particle parameters.
TEST(StudyPlan, DoneMembersAreReusedForAnotherContinuumOnly) {
  const auto ref = config::load_case("column-quasielastic");
  const auto plan = st::make_plan(ref, {1.0}, scratch("reuse"), "reuse");
  st::Member m = plan.members.front();
  fs::create_directories(m.output_dir);
  std::ofstream(m.output_dir / "particles.h5") << "";
  std::ofstream(st::done_marker(m)) << config::to_toml(m.resolved);
  EXPECT_TRUE(st::member_done(m));
  st::Member other_closure = m;
  other_closure.resolved.continuum.closures = {"kinetic"};
  other_closure.resolved.check.min_packing = 0.02;
  EXPECT_TRUE(st::member_done(other_closure));
  st::Member other_run = m;
  other_run.resolved.run.duration *= 2;
  EXPECT_FALSE(st::member_done(other_run));
  st::Member other_seed = m;
  other_seed.resolved.run.seed += 1;
  EXPECT_FALSE(st::member_done(other_seed));
}

// A study over S whose C* never reaches 1 has no onset: its convection plot still draws (the S*
// panel says so) instead of failing the study after its report is written.
TEST(StudyPlots, ConvectionPlotWithoutAnOnset) {
  st::VibratedReport r;
  r.name = "no-onset";
  for (double S : {11.2, 20.0}) {
    st::VibratedMemberResult m;
    m.d = 1.0;
    m.S = S;
    m.has_C = true;
    m.C = 0.05 * S / 11.2;
    m.C_error = 0.01;
    r.members.push_back(m);
  }
  st::OnsetResult none;
  none.d = 1.0;  // onset.found = false
  r.onsets.push_back(none);
  const auto dir = scratch("no-onset");
  fs::create_directories(dir);
  try {
    const auto images = st::write_convection_plot(dir, r);
    EXPECT_FALSE(images.empty());
  } catch (const Error& e) {
    EXPECT_FALSE(compare::plotting_available()) << "gnuplot is there but failed: " << e.what();
  }
}

// A study whose first strength resolves no w0 (every peak on the edge) still draws its LFO plot:
// the w0 panel says so instead of failing the study after its report is written.
TEST(StudyPlots, LfoPlotWithoutAResolvedW0) {
  st::VibratedReport r;
  r.name = "no-w0";
  st::VibratedMemberResult m;
  m.d = 1.0;
  m.S = 36.5;
  m.a0 = 0.25;
  m.a0_error = 0.02;
  m.w0_resolved = false;
  r.members.push_back(m);
  const auto dir = scratch("no-w0");
  fs::create_directories(dir);
  try {
    EXPECT_FALSE(st::write_lfo_scaling_plot(dir, r).empty());
  } catch (const Error& e) {
    EXPECT_FALSE(compare::plotting_available()) << "gnuplot is there but failed: " << e.what();
  }
}

// With windows of C the report carries C_window per member and the windows' own onset, in the
// JSON and the markdown, and the plot draws them beside C.
TEST(StudyReport, WindowsOfCAndTheirOnset) {
  st::VibratedReport r;
  r.name = "windows";
  for (double S : {9.0, 11.2, 14.0}) {
    st::VibratedMemberResult m;
    m.d = 1.0;
    m.S = S;
    m.A_f = 0.1;
    m.w_f = std::sqrt(S) / 0.1;
    m.has_C = true;
    m.C = 0.05;
    m.C_error = 0.01;
    m.has_C_window = true;
    m.C_window_length = 0.5;
    m.C_window_star = 0.8 + 0.1 * (S - 9.0);  // crosses 1 at S = 11
    m.C_window_star_error = 0.01;
    m.C_window = m.C_window_star * m.A_f * m.w_f;
    m.C_window_error = 0.01 * m.A_f * m.w_f;
    r.members.push_back(m);
  }
  st::OnsetResult on;
  on.d = 1.0;
  on.has_window = true;
  on.window = analysis::critical_strength({9.0, 11.2, 14.0}, {0.8, 1.02, 1.3}, {0.01, 0.01, 0.01}, 1.0);
  on.w_window = std::sqrt(on.window.S_star) / 0.1;
  r.onsets.push_back(on);
  const auto j = nlohmann::json::parse(st::to_json(r));
  EXPECT_DOUBLE_EQ(j["members"][1]["C_window_star"].get<double>(), 1.02);
  EXPECT_TRUE(j["onsets"][0]["window"]["found"].get<bool>());
  EXPECT_NEAR(j["onsets"][0]["window"]["S"].get<double>(), 9.0 + 2.2 * 0.2 / 0.22, 1e-12);
  EXPECT_FALSE(j["onsets"][0]["above_noise"]["found"].get<bool>());
  EXPECT_TRUE(j["members"][0].contains("roll_noise"));
  const auto md = st::to_markdown(r);
  EXPECT_NE(md.find("window 0.5:"), std::string::npos) << md;
  EXPECT_NE(md.find("S (C_window* = 1)"), std::string::npos) << md;
  const auto dir = scratch("windows");
  fs::create_directories(dir);
  try {
    EXPECT_FALSE(st::write_convection_plot(dir, r).empty());
  } catch (const Error& e) {
    EXPECT_FALSE(compare::plotting_available()) << "gnuplot is there but failed: " << e.what();
  }
}

// --seeds K: K consecutive members per system, seeds run.seed + k, one table row per system.
TEST(StudyPlan, SeedsMakeConsecutiveMembersOfOneGroup) {
  const auto ref = config::load_case("column-quasielastic", {"run.seed=7"});
  st::PlanOptions po;
  po.seeds = 3;
  const auto plan = st::make_plan(ref, sc::parse_d_list("1,1/2"), scratch("seeds"), "s", po);
  ASSERT_EQ(plan.members.size(), 6u);
  EXPECT_EQ(plan.seeds, 3u);
  const char* labels[] = {"d-1-seed-7", "d-1-seed-8", "d-1-seed-9", "d-0.5-seed-7", "d-0.5-seed-8", "d-0.5-seed-9"};
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(plan.members[k].label, labels[k]);
    EXPECT_EQ(plan.members[k].group, k < 3 ? "d-1" : "d-0.5");
    EXPECT_EQ(plan.members[k].resolved.run.seed, 7 + k % 3);
    EXPECT_EQ(plan.members[k].system.d, k < 3 ? 1.0 : 0.5);
  }
  const std::string t = st::table(plan);
  EXPECT_NE(t.find("every system runs 3 times, seeds 7 .. 9"), std::string::npos) << t;
  const auto single = st::make_plan(ref, sc::parse_d_list("1,1/2"), scratch("seeds1"), "s");
  ASSERT_EQ(single.members.size(), 2u);
  EXPECT_EQ(single.members[0].label, "d-1") << "one seed keeps the plain names";
  po.seeds = 0;
  EXPECT_THROW(st::make_plan(ref, {1.0}, scratch("seeds0"), "s", po), InputError);
  po.seeds = 2;
  EXPECT_THROW(st::make_plan(config::load_case("column-quasielastic", {"run.seed=18446744073709551615"}), {1.0},
                             scratch("seedswrap"), "s", po),
               InputError);
}

#endif

#if defined(GW_STUDY_VALIDATION) || defined(GW_STUDY_LONG)

// The generated systems are equivalent where the theory says so: a quasi-elastic column (r_1 =
// 0.99) on a thermal wall, d = 1, 1/2, 1/4 (N = 60, 120, 240), each run by the `scaling` worker
// in its own process, two at a time. Their packing-fraction profiles agree within a few percent
// (relative L2 over the bed above the wall layer).
//
// Sizing (validation): 1000 + 6000 time units; d = 1/4 costs ~16x the events of d = 1 (~45 s on
// this machine), the study ~70 s of wall time on 2 cores. Statistical error: the relative L2
// norm of the profiles' standard errors is ~0.5 % (d = 1) to ~0.3 % (d = 1/4) (the report's
// "phi s.e." column), so a pair differs by ~0.6 % from noise alone. Measured systematic
// differences to d = 1/4: ~3 % for d = 1/2 and ~6 % for d = 1 (finite size: the wall layer and
// the mean free path ~ d, thesis sec. 5.4, where d = 1 also deviates most). Tolerances: 4 % for
// d = 1/2 and 8 % for d = 1, several noise levels above the measured values and far below the
// 20-50 % a broken scaling law gives (e.g. T0 not rescaled changes the bed height by ~d^-1).
TEST(StudyValidation, QuasiElasticColumnProfilesAgreeAcrossSizes) {
#ifdef GW_STUDY_LONG
  // 14x the statistics: the noise level drops to ~0.1 %, the systematic differences stay.
  const std::vector<std::string> sets{"run.equilibration=2000", "run.duration=100000"};
  const double tol_half = 0.04, tol_one = 0.08;
#else
  const std::vector<std::string> sets{"run.equilibration=1000", "run.duration=6000"};
  const double tol_half = 0.04, tol_one = 0.08;
#endif
  const auto ref = config::load_case("column-quasielastic", sets);
  const auto dir = scratch("validation");
  const auto plan = st::make_plan(ref, sc::parse_d_list("1,1/2,1/4"), dir, "column");
  st::write_cases(plan);
  st::RunOptions ro;
  ro.command = {std::string(GW_BINARY_DIR) + "/apps/scaling"};
  ro.jobs = 2;
  ro.progress = false;
  EXPECT_EQ(st::run_members(plan, ro), 3u);
  EXPECT_EQ(st::run_members(plan, ro), 0u) << "a complete study resumes with nothing to do";
  const auto rep = st::analyse(plan);
  ASSERT_EQ(rep.members.size(), 3u);
  const auto& one = rep.members[0];
  const auto& half = rep.members[1];
  const auto& quarter = rep.members[2];
  EXPECT_EQ(quarter.phi_vs_finest, 0.0);
  EXPECT_LT(half.phi_vs_finest, tol_half);
  EXPECT_LT(one.phi_vs_finest, tol_one);
  // Every member holds its N particles: integral n dz = N / l_x (case units) on the common grid.
  for (std::size_t k = 0; k < plan.members.size(); ++k) {
    const auto p = fields::read((plan.members[k].output_dir / "particles.h5").string());
    const auto& n = p.at("number_density").value;
    double integral = 0;
    for (std::size_t i = 0; i < n.size(); ++i) integral += n[i] * (p.grid.z_edges[i + 1] - p.grid.z_edges[i]);
    const double expected = static_cast<double>(plan.members[k].system.N) / plan.members[k].system.lx;
    EXPECT_NEAR(integral, expected, 1e-4 * expected) << plan.members[k].label;
  }
  // The continuum solution is the same for every member in reference units, so the deviations
  // from it are of the same size as the member-to-member ones.
  for (const auto& m : rep.members) EXPECT_LT(m.phi_vs_continuum, 0.1) << m.d;
  for (const char* f : {"report.json", "report.md"}) EXPECT_TRUE(fs::exists(plan.dir / f)) << f;
}

#endif

#if defined(GW_STUDY_VALIDATION) || defined(GW_STUDY_LONG)

// A vibrated-column study (thesis sec. 5.4, Fig. 5.4) end to end through the `scaling` workers:
// the LFO amplitude a0 = std(z_cm) and frequency w0 of every size, with block errors, and the
// power-law fits a0 ~ d^alpha, w0 ~ d^beta.
//
// Validation: d = 1, 1/2 (N = 300, 600) for 50 + 400 time units (~30 LFO periods), ~15 s CPU.
// Measured there: a0 = 0.177 +- 0.012 (d = 1), 0.130 +- 0.008 (d = 1/2); w0 ~ 0.84 +- 0.1 both.
// Long: d = 1, 1/2, 1/4 (N = 300, 600, 1200) for 200 + 3000 time units (~200 LFO periods; ~8
// min CPU). The thesis finds alpha = 1/2 and beta = 0; the block errors of a0 are ~2-3 % per
// size, which puts the statistical error of alpha from three sizes two octaves apart near 0.03;
// the check allows alpha in 0.5 +- max(3 sigma, 0.15) (sigma: the fit error scaled by the
// reduced chi^2) and |beta| <= max(3 sigma, 0.15) (w0 drifts little with d; the finite-size
// corrections of the thesis' Fig. 5.4b are of that order).
TEST(StudyVibratedValidation, ColumnStudyGivesA0AndW0WithErrors) {
#ifdef GW_STUDY_LONG
  const std::vector<std::string> sets{"run.equilibration=200", "run.duration=3000"};
  const char* ds = "1,1/2,1/4";
#else
  const std::vector<std::string> sets{"run.equilibration=50", "run.duration=400"};
  const char* ds = "1,1/2";
#endif
  const auto ref = config::load_case("column-vibrated", sets);
  const auto dir = scratch("vibrated");
  const auto plan = st::make_plan(ref, sc::parse_d_list(ds), dir, "column");
  st::write_cases(plan);
  st::RunOptions ro;
  ro.command = {std::string(GW_BINARY_DIR) + "/apps/scaling"};
  ro.jobs = 2;
  ro.progress = false;
  EXPECT_EQ(st::run_members(plan, ro), plan.members.size());
  EXPECT_EQ(st::run_members(plan, ro), 0u) << "a complete study resumes with nothing to do";
  const auto rep = st::analyse_vibrated(plan);
  std::cout << st::to_markdown(rep);  // the measured a0, w0 and fits in the test log
  ASSERT_EQ(rep.members.size(), plan.members.size());
  for (const auto& m : rep.members) {
    EXPECT_TRUE(std::isfinite(m.a0) && m.a0 > 0) << m.label;
    EXPECT_TRUE(std::isfinite(m.a0_error) && m.a0_error > 0 && m.a0_error < 0.3 * m.a0) << m.label;
    EXPECT_TRUE(std::isfinite(m.w0) && m.w0 > 0 && m.w0 < m.w_f) << m.label;
    EXPECT_TRUE(std::isfinite(m.w0_error) && m.w0_error > 0 && m.w0_error < 0.5 * m.w0) << m.label;
    EXPECT_TRUE(m.w0_resolved) << m.label;
    EXPECT_FALSE(m.has_C);
    EXPECT_GT(m.total_temperature, 0.0);
    EXPECT_GT(m.events_per_cpu_second, 0.0);
  }
  ASSERT_TRUE(rep.a0_fit && rep.w0_fit);
  EXPECT_TRUE(std::isfinite(rep.a0_fit->exponent) && std::isfinite(rep.a0_fit->exponent_error));
  EXPECT_GT(rep.a0_fit->exponent, 0.0) << "the LFO amplitude must shrink with d (thesis: d^1/2)";
#ifdef GW_STUDY_LONG
  const double sa = std::max(3 * rep.a0_fit->scaled_error, 0.15), sb = std::max(3 * rep.w0_fit->scaled_error, 0.15);
  EXPECT_NEAR(rep.a0_fit->exponent, 0.5, sa);
  EXPECT_NEAR(rep.w0_fit->exponent, 0.0, sb);
#endif
  for (const char* f : {"report.json", "report.md"}) EXPECT_TRUE(fs::exists(plan.dir / f)) << f;
}

#endif

#if defined(GW_STUDY_VALIDATION)

// A vibrated member stopped mid-run (checkpoint) and rerun gives exactly what an uninterrupted run
// gives: the engine and coarse-grainer states are restored bit for bit (d = 1, 20 + 60 time units).
TEST(StudyVibratedValidation, InterruptedMemberResumesBitForBit) {
  const auto c = config::load_case("column-vibrated", {"run.equilibration=20", "run.duration=60"});
  const auto whole = scratch("vib-whole"), split = scratch("vib-split");
  st::VibratedRunOptions o;
  st::run_vibrated_member(c, whole, o);
  for (double stop : {10.0, 50.0}) {  // once in the transient, once while averaging
    st::VibratedRunOptions s = o;
    s.stop_at = stop;
    EXPECT_THROW(st::run_vibrated_member(c, split, s), Error);
    EXPECT_TRUE(fs::exists(split / "checkpoint" / "manifest.json"));
  }
  st::run_vibrated_member(c, split, o);
  EXPECT_FALSE(fs::exists(split / "checkpoint"));
  // Too short for the LFO error blocks: refused before anything runs, naming the key.
  const auto tiny = config::load_case("column-vibrated", {"run.equilibration=1", "run.duration=1"});
  try {
    st::run_vibrated_member(tiny, scratch("vib-tiny"), o);
    FAIL() << "expected a refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'run.duration'"), std::string::npos) << e.what();
  }
  const auto a = fields::read((whole / "fields.h5").string()), b = fields::read((split / "fields.h5").string());
  for (const char* name : {"packing_fraction", "temperature", "velocity_z"}) {
    const auto &va = a.at(name).value, &vb = b.at(name).value;  // empty cells are NaN in both
    ASSERT_EQ(va.size(), vb.size());
    for (std::size_t i = 0; i < va.size(); ++i)
      EXPECT_TRUE((std::isnan(va[i]) && std::isnan(vb[i])) || va[i] == vb[i]) << name << " cell " << i;
  }
  auto member = [](const fs::path& d) {
    std::ifstream in(d / "member.json");
    std::stringstream t;
    t << in.rdbuf();
    return t.str();
  };
  auto field = [](const std::string& json, const std::string& key) {
    const auto p = json.find("\"" + key + "\"");
    return json.substr(p, json.find(',', p) - p);
  };
  for (const char* key : {"a0", "a0_error", "w0", "w0_error", "events"})
    EXPECT_EQ(field(member(whole), key), field(member(split), key)) << key;
}

// The same for an x-z member with windows of C (a 20 x 5 narrow box, N = 1200, 10 + 20 time
// units): the windows' open sums and closed C come back from the checkpoint, so their <C> and
// count are the uninterrupted run's; window lengths the run cannot hold are refused by key.
TEST(StudyVibratedValidation, InterruptedWideMemberResumesItsWindowsBitForBit) {
  const auto c = config::load_case("convection-narrow", {"system.lateral_size=[20, 5]", "run.equilibration=10",
                                                         "run.duration=20", "check.convection_window=0.5"});
  const auto whole = scratch("vibxz-whole"), split = scratch("vibxz-split");
  st::VibratedRunOptions o;
  o.fields = st::MemberFields::xz;
  st::run_vibrated_member(c, whole, o);
  for (double stop : {5.0, 20.2}) {  // in the transient, and inside a window while averaging
    st::VibratedRunOptions s = o;
    s.stop_at = stop;
    EXPECT_THROW(st::run_vibrated_member(c, split, s), Error);
  }
  st::run_vibrated_member(c, split, o);
  auto windows = [](const fs::path& d) {
    std::ifstream in(d / "member.json");
    return nlohmann::json::parse(in).at("convection_window");
  };
  const auto a = windows(whole), b = windows(split);
  EXPECT_EQ(a, b);
  // 53 samples of T / 20 (T = 2 pi / 33.4) per window: 0.499 time units, 40 in the 20 averaged.
  EXPECT_EQ(a.at("samples_per_window").get<int>(), 53);
  EXPECT_EQ(a.at("windows").get<int>() + a.at("skipped").get<int>(), 40);
  EXPECT_GT(a.at("C").get<double>(), 0.0);
  EXPECT_GT(a.at("C_error").get<double>(), 0.0);
  std::ifstream series_file(whole / "convection_windows.json");
  const auto series = nlohmann::json::parse(series_file);
  EXPECT_EQ(series.at("C").size(), 40u);
  EXPECT_NEAR(series.at("window").get<double>(), 53 * c.run.sample_interval, 1e-15);
  for (const char* bad : {"check.convection_window=0.001", "check.convection_window=15"}) {
    const auto b2 = config::load_case("convection-narrow", {"run.duration=20", bad});
    try {
      st::run_vibrated_member(b2, scratch("vibxz-bad"), o);
      FAIL() << bad << ": expected a refusal";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'check.convection_window'"), std::string::npos) << e.what();
    }
  }
  const auto column = config::load_case("column-vibrated", {"check.convection_window=0.5"});
  EXPECT_THROW(st::run_vibrated_member(column, scratch("vib-window-z"), st::VibratedRunOptions{}), InputError);
}

#endif

// A "convergence" fit whose exponent is negative says plainly that the deviation grows as d
// shrinks; a positive one does not carry that sentence.
TEST(StudyReport, NegativeConvergenceExponentIsCalledDivergence) {
  st::StudyReport r;
  r.name = "s";
  analysis::PowerLawFit f;
  f.prefactor = 0.1;
  f.exponent = -0.4;
  f.exponent_error = 0.1;
  f.points = 3;
  r.phi_convergence = f;
  f.exponent = 0.5;
  r.T_convergence = f;
  const std::string md = st::to_markdown(r);
  EXPECT_NE(md.find("the deviation of the packing fraction grows as d shrinks"), std::string::npos) << md;
  EXPECT_EQ(md.find("the deviation of k_B T / m grows"), std::string::npos) << md;
}
