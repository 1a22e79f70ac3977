// Deviation measures and the agreement check on constructed fields with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "gw/compare/report.hpp"

using namespace gw;
using namespace gw::compare;
namespace names = gw::fields::names;

namespace {

fields::Field make(const std::string& name, std::vector<double> v, std::vector<double> e = {}) {
  fields::Field f;
  f.name = name;
  f.units = "1";
  f.value = std::move(v);
  f.error = std::move(e);
  return f;
}

// Grid of 6 unit cells: z centres 0.5 .. 5.5.
fields::FieldSet particle_set(double phi_scale) {
  fields::FieldSet fs;
  fs.grid = fields::Grid::uniform_1d(0, 6, 6);
  fs.add(make(names::packing_fraction, {0.5, 0.6, 0.5, 0.2, 0.1, 0.001}, std::vector<double>(6, 0.01)));
  for (auto& v : fs.find(names::packing_fraction)->value) v *= phi_scale;
  fs.add(make(names::temperature, {30, 20, 10, 12, 14, 16}, std::vector<double>(6, 1.0)));
  return fs;
}

}  // namespace

TEST(Regions, ClassifiesByPackingAndExcludesWallLayerAndEmptyTop) {
  auto fs = particle_set(1.0);
  RegionRule rule;  // wall_layer 1, dense >= 0.3, min 0.01
  auto m = classify(fs.grid, fs.at(names::packing_fraction).value, rule);
  std::vector<bool> dense = {false, true, true, false, false, false};
  std::vector<bool> dilute = {false, false, false, true, true, false};
  EXPECT_EQ(m.dense, dense);
  EXPECT_EQ(m.dilute, dilute);
}

TEST(Deviation, ExactValuesForAKnownOffset) {
  auto p = particle_set(1.0);
  auto c = particle_set(1.0);
  // Continuum temperature 2 below the particles everywhere: |p - c| = 2 = 2 standard errors.
  for (auto& v : c.find(names::temperature)->value) v -= 2.0;
  auto m = classify(p.grid, p.at(names::packing_fraction).value, RegionRule{});
  auto d = deviation(p.at(names::temperature), c.at(names::temperature), m, Region::dense, 1e-12);
  EXPECT_EQ(d.cells, 2u);
  // cells 1, 2: particles 20, 10; continuum 18, 8.
  EXPECT_DOUBLE_EQ(d.relative_l2, std::sqrt(8.0 / (18.0 * 18.0 + 8.0 * 8.0)));
  EXPECT_DOUBLE_EQ(d.max_abs, 2.0);
  EXPECT_DOUBLE_EQ(d.max_relative, 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(d.rms_sigma, 2.0);
  EXPECT_DOUBLE_EQ(d.max_sigma, 2.0);
}

TEST(Check, PassesWithinToleranceAndFailsTheRightFieldOutside) {
  auto p = particle_set(1.0);
  auto c = particle_set(1.0);
  for (auto& v : c.find(names::temperature)->value) v *= 1.5;  // model error in T only
  Tolerances tol;
  tol[names::packing_fraction] = {0.01, 0.01};
  tol[names::temperature] = {0.1, 0.1};
  auto cc = compare_closure(p, c, "test", RegionRule{}, tol);
  ASSERT_EQ(cc.checks.size(), 4u);
  Report r;
  r.case_name = "constructed";
  r.closures.push_back(cc);
  r.checked = true;
  auto f = r.failures();
  ASSERT_EQ(f.size(), 2u);
  for (const auto& ck : f) {
    EXPECT_EQ(ck.field, names::temperature);
    EXPECT_NEAR(ck.value, 1.0 / 3.0, 1e-12);  // |p - 1.5 p| / |1.5 p|
  }
  EXPECT_FALSE(r.passed());
  EXPECT_NE(failure_summary(r).find("temperature dense"), std::string::npos);
}

TEST(Check, ToleranceOnAMissingFieldOrEmptyRegionFails) {
  auto p = particle_set(0.1);  // no dense cells at all
  auto c = particle_set(0.1);
  Tolerances tol;
  tol[names::packing_fraction] = {0.5, std::nullopt};
  tol[names::mach_number] = {std::nullopt, 0.1};  // not provided by either side
  auto cc = compare_closure(p, c, "test", RegionRule{}, tol);
  ASSERT_EQ(cc.checks.size(), 2u);
  EXPECT_FALSE(cc.checks[0].pass);
  EXPECT_FALSE(cc.checks[1].pass);
}

TEST(Check, WithoutTolerancesSaysSoInsteadOfPass) {
  // A check that evaluated nothing must not read as a pass.
  auto p = particle_set(1.0);
  Report r;
  r.case_name = "untoleranced";
  r.closures.push_back(compare_closure(p, particle_set(1.0), "test", RegionRule{}, {}));
  r.checked = true;
  EXPECT_FALSE(r.has_tolerances());
  EXPECT_EQ(r.check_result(), "no tolerances");
  const auto table = terminal_table(r);
  EXPECT_NE(table.find("check: no tolerances"), std::string::npos) << table;
  EXPECT_EQ(table.find("PASS"), std::string::npos) << table;
  const auto json = to_json(r);
  EXPECT_NE(json.find("\"result\": \"no tolerances\""), std::string::npos) << json;
  EXPECT_EQ(json.find("\"passed\""), std::string::npos) << json;
  EXPECT_NE(to_markdown(r).find("no tolerances"), std::string::npos);

  Tolerances tol;
  tol[names::temperature] = {0.1, 0.1};
  r.closures.front() = compare_closure(p, particle_set(1.0), "test", RegionRule{}, tol);
  EXPECT_TRUE(r.has_tolerances());
  EXPECT_EQ(r.check_result(), "pass");
  EXPECT_NE(terminal_table(r).find("check: PASS"), std::string::npos);
  EXPECT_NE(to_json(r).find("\"passed\": true"), std::string::npos);
}

TEST(Report, JsonAndMarkdownCarryTheNumbers) {
  auto p = particle_set(1.0);
  auto c = particle_set(1.0);
  for (auto& v : c.find(names::temperature)->value) v -= 2.0;
  Report r;
  r.case_name = "constructed";
  r.provenance.case_toml = "[case]\nname = \"constructed\"\n";
  r.closures.push_back(compare_closure(p, c, "test", RegionRule{}, {}));
  auto json = to_json(r);
  EXPECT_NE(json.find("\"rms_sigma\": 2.0"), std::string::npos) << json;
  auto md = to_markdown(r);
  EXPECT_NE(md.find("| temperature | dense | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("name = \"constructed\""), std::string::npos);
  // The repair count is explained where it is shown.
  EXPECT_NE(md.find("0 numerical repairs.\n\nNumerical repairs are events"), std::string::npos) << md;
}

TEST(Report, SaysWhatAPassMeansForTheCase) {
  auto p = particle_set(1.0);
  auto c = particle_set(1.0);
  for (auto& v : c.find(names::temperature)->value) v -= 2.0;  // 2 standard errors everywhere
  Tolerances tol;
  tol[names::temperature] = {0.5, 0.5};
  Report r;
  r.case_name = "constructed";
  r.checked = true;
  r.closures.push_back(compare_closure(p, c, "test", RegionRule{}, tol));
  ASSERT_TRUE(r.passed());
  const std::string gap = "within today's measured gap plus a margin: a regression guard";
  EXPECT_EQ(check_verdict(r), "PASS (within today's measured gap)");
  EXPECT_NE(terminal_table(r).find("check: PASS\n  PASS means every deviation is " + gap), std::string::npos)
      << terminal_table(r);
  EXPECT_NE(pass_meaning(r).find("differ by up to 2 standard errors rms"), std::string::npos) << pass_meaning(r);
  EXPECT_NE(to_markdown(r).find("**Check: PASS.** PASS means every deviation is " + gap), std::string::npos);
  EXPECT_NE(to_json(r).find("\"check_basis\": \"measured_gap\""), std::string::npos);
  r.basis = config::CheckBasis::agreement;
  EXPECT_EQ(check_verdict(r), "PASS (agreement)");
  EXPECT_NE(terminal_table(r).find("PASS means the particles and the continuum agree"), std::string::npos);
  EXPECT_NE(to_markdown(r).find("PASS means the particles and the continuum agree"), std::string::npos);
  EXPECT_EQ(terminal_table(r).find("measured gap"), std::string::npos);
}

TEST(Report, EmptyRegionShowsADashNotZeros) {
  auto p = particle_set(0.1);  // no dense cells at all
  auto c = particle_set(0.1);
  for (auto& v : c.find(names::temperature)->value) v -= 2.0;
  Report r;
  r.case_name = "constructed";
  r.closures.push_back(compare_closure(p, c, "test", RegionRule{}, {}));
  const auto table = terminal_table(r);
  // dense relL2, dense sigma: "-"; dilute (2 cells, T off by 2 standard errors): numbers.
  EXPECT_NE(table.find("temperature                   -             -"), std::string::npos) << table;
  EXPECT_NE(table.find("             2\n"), std::string::npos) << table;
  EXPECT_NE(table.find("packing_fraction              -             -             0             0"),
            std::string::npos) << table;
  const auto md = to_markdown(r);
  EXPECT_NE(md.find("| temperature | dense | 0 | - | - | - | - | - |"), std::string::npos) << md;
}
