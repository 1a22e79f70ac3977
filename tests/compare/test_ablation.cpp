// The ablation table on a continuum's own steady state as the "particles": the set that produced
// them is the base (deviation 0), every swap moves the deviations, ingredients two sets share are
// not swapped, and the report carries the table.
#include <gtest/gtest.h>

#include <cmath>

#include "gw/compare/ablation.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/compare/report.hpp"
#include "gw/compare/setup.hpp"
#include "gw/continuum/steady.hpp"

namespace gw::compare {
namespace {

TEST(Ablation, FromTheSetThatMadeTheFields) {
  const auto c = config::load_case("leidenfrost", {"continuum.closures=[\"garzo-dufty\", \"kinetic\"]"});
  const auto grid = fields::Grid::uniform_1d(0.0, 41.0, 41);
  const fields::FieldSet own = continuum::solve_steady(steady_params(c, "kinetic")).fields(grid);
  const RegionRule rule = region_rule(c);
  std::vector<ClosureComparison> compared;
  for (const auto& name : c.continuum.closures)
    compared.push_back(
        compare_closure(own, continuum::solve_steady(steady_params(c, name)).fields(grid), name, rule, {}));

  const auto a = ablation_of(c, own, compared, rule);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->base, "kinetic");
  EXPECT_NEAR(deviation_score(a->base_deviations), 0.0, 1e-12);
  // kinetic and garzo-dufty differ at r = 0.95 in the equation of state (the (1 + r) factor),
  // conductivity, mu and dissipation: four rows, each with a non-zero deviation.
  ASSERT_EQ(a->rows.size(), 4u);
  for (const auto& row : a->rows) {
    EXPECT_EQ(row.donor, "garzo-dufty");
    EXPECT_EQ(row.closure, "kinetic+" + row.ingredient + ":garzo-dufty");
    if (!row.failure.empty()) continue;
    EXPECT_GT(deviation_score(row.deviations), 1e-4) << row.ingredient;
  }
  EXPECT_TRUE(a->same.empty());
  const std::string md = ablation_markdown(*a);
  EXPECT_NE(md.find("| `kinetic` | 0.000 | 0.000 | 0.000 | 0.000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| dissipation from `garzo-dufty` |"), std::string::npos) << md;
}

TEST(Ablation, SharedIngredientsAreNotSwapped) {
  const auto c = config::load_case("leidenfrost");
  const auto grid = fields::Grid::uniform_1d(0.0, 41.0, 41);
  const fields::FieldSet own = continuum::solve_steady(steady_params(c, "rivas2015")).fields(grid);
  // rivas2015 and kinetic both have no density-gradient heat flux: mu is the same (zero).
  const auto a = ablate(c, own, "rivas2015", {}, {"kinetic"}, region_rule(c));
  ASSERT_EQ(a.same.size(), 1u);
  EXPECT_EQ(a.same.front(), "mu of kinetic");
  EXPECT_EQ(a.rows.size(), 3u);
}

TEST(Ablation, BoundaryRowsSwapTheWallConditionAndTheWallOffset) {
  // The base set's own solution as the "particles": each boundary swap moves it away, and the
  // table names the swapped setting; a case that has the jump swaps back to Dirichlet.
  const auto c = config::load_case("leidenfrost", {"continuum.wall=dirichlet"});
  const auto grid = fields::Grid::uniform_1d(0.0, 41.0, 41);
  const fields::FieldSet own = continuum::solve_steady(steady_params(c, "rivas2015")).fields(grid);
  const RegionRule rule = region_rule(c);
  const auto base = compare_closure(own, own, "rivas2015", rule, {});
  const auto kinetic = continuum::solve_steady(steady_params(c, "kinetic")).fields(grid);
  std::vector<ClosureComparison> compared{base, compare_closure(own, kinetic, "kinetic", rule, {})};
  const auto a = ablation_of(c, own, compared, rule);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->base, "rivas2015");
  ASSERT_EQ(a->boundary_rows.size(), 2u);
  const auto& wall = a->boundary_rows[0];
  const auto& offset = a->boundary_rows[1];
  EXPECT_EQ(wall.ingredient, "wall condition");
  EXPECT_EQ(wall.donor, "temperature-jump");
  EXPECT_EQ(offset.ingredient, "wall offset");
  EXPECT_EQ(offset.donor, "centres");
  for (const auto* r : {&wall, &offset}) {
    EXPECT_EQ(r->closure, "rivas2015");
    ASSERT_TRUE(r->failure.empty()) << r->failure;
    EXPECT_GT(deviation_score(r->deviations), 1e-3) << r->ingredient;
  }
  // The jump cools the gas at the wall: the temperature moves most in the dilute (hot) layer.
  EXPECT_GT(wall.deviations.at("temperature").at(Region::dilute), 0.02);
  const std::string md = ablation_markdown(*a);
  EXPECT_NE(md.find("| wall condition `temperature-jump` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| wall offset `centres` |"), std::string::npos) << md;
  // Swapped the other way round from a case that has both.
  const auto cj =
      config::load_case("leidenfrost", {"continuum.wall=temperature-jump", "continuum.wall_offset=centres"});
  const auto b = ablate(cj, own, "rivas2015", a->base_deviations, {"rivas2015"}, rule);
  ASSERT_EQ(b.boundary_rows.size(), 2u);
  EXPECT_EQ(b.boundary_rows[0].donor, "dirichlet");
  EXPECT_EQ(b.boundary_rows[1].donor, "wall");
  // Back to the set's own Dirichlet wall at z = 0 for one of the two: not zero, since the other
  // setting still differs.
  EXPECT_GT(deviation_score(b.boundary_rows[0].deviations), 1e-3);
  EXPECT_GT(deviation_score(b.boundary_rows[1].deviations), 1e-3);
}

TEST(Ablation, OneSetHasNoTable) {
  const auto c = config::load_case("leidenfrost");
  EXPECT_FALSE(ablation_of(c, {}, std::vector<ClosureComparison>(1), region_rule(c)).has_value());
}

}  // namespace
}  // namespace gw::compare
