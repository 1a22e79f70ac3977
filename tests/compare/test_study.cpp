// Scaling studies: the case <-> scaling::System mapping, the power-law fit, the plan, and (validation
// / long builds of this file) a real three-size study of the quasi-elastic column.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "gw/common/error.hpp"
#include "gw/compare/scaling.hpp"
#include "gw/compare/study.hpp"
#include "gw/config/case.hpp"

namespace fs = std::filesystem;
using namespace gw;
namespace st = gw::compare::study;
namespace sc = gw::compare::scaling;

namespace {

[[maybe_unused]] fs::path scratch(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("gw-test-study-" + name);
  fs::remove_all(dir);
  return dir;
}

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
  auto c = config::load_case("column-quasielastic");
  c.drive.type = config::DriveType::vibration;
  c.drive.amplitude = 0.1;
  c.drive.frequency = 30;
  expect_key(c, "drive.type");
  c = config::load_case("column-quasielastic", {"system.lateral_boundary=[\"elastic\"]"});
  expect_key(c, "system.lateral_boundary");
  c = config::load_case("column-quasielastic", {"system.top=\"wall\"", "system.height=100"});
  expect_key(c, "system.top");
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

TEST(StudyFit, ExactPowerLawGivesTheExactExponent) {
  const std::vector<double> d{1, 0.5, 0.25, 0.125};
  std::vector<double> y;
  for (double x : d) y.push_back(0.3 * std::pow(x, 0.75));
  const auto f = st::fit_power_law(d, y);
  EXPECT_NEAR(f.exponent, 0.75, 1e-13);
  EXPECT_NEAR(f.prefactor, 0.3, 1e-13);
  EXPECT_NEAR(f.exponent_error, 0.0, 1e-13);
  EXPECT_EQ(f.points, 4u);
}

TEST(StudyFit, StandardErrorOfTheExponent) {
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
  const auto f = st::fit_power_law(x, y);
  EXPECT_NEAR(f.exponent, -0.5, 1e-12);
  const double sxx = 5.0 * l2 * l2;  // sum of (1.5^2 + 0.5^2) x 2 x l2^2
  EXPECT_NEAR(f.exponent_error, std::sqrt(4 * e * e / 2.0 / sxx), 1e-12);
  EXPECT_TRUE(std::isnan(st::fit_power_law({1, 2}, {1, 4}).exponent_error));
  EXPECT_THROW(st::fit_power_law({1}, {1}), Error);
  EXPECT_THROW(st::fit_power_law({1, 2}, {1, 0}), Error);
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
