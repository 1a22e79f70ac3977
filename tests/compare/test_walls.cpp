// The case's continuum wall keys reach the continuum: continuum.wall picks the bottom-wall row,
// continuum.wall_offset shifts the continuum profile by d/2 on the particles' grid (mass kept,
// the default bit for bit what the solution gives on the grid).
#include <gtest/gtest.h>

#include <string>
#include <variant>
#include <vector>

#include "gw/compare/setup.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::compare {
namespace {

TEST(ContinuumWalls, WallKeySelectsTheBottomWallRow) {
  const auto dirichlet = steady_params(config::load_case("leidenfrost", {"continuum.wall=dirichlet"}), "rivas2015");
  EXPECT_EQ(dirichlet.bottom, continuum::BottomWall::thermal);
  EXPECT_EQ(dirichlet.T0, 30.0);
  const auto jump = steady_params(config::load_case("leidenfrost", {"continuum.wall=temperature-jump"}), "rivas2015");
  EXPECT_EQ(jump.bottom, continuum::BottomWall::temperature_jump);
  EXPECT_EQ(jump.T0, 30.0);
  EXPECT_EQ(jump.jump_coefficient, continuum::kTemperatureJumpCoefficient);
  EXPECT_EQ(steady_params(config::load_case("column-vibrated"), "kinetic").bottom, continuum::BottomWall::moving_floor);
  EXPECT_EQ(steady_params(config::load_case("column-vibrated", {"continuum.floor=saw-tooth"}), "kinetic").bottom,
            continuum::BottomWall::vibrating);
}

TEST(ContinuumWalls, OffsetShiftsTheProfileByHalfADiameterAndKeepsTheMass) {
  const auto at_wall = config::load_case("elastic-atmosphere", {"system.diameter=1.4"});
  const auto centres =
      config::load_case("elastic-atmosphere", {"system.diameter=1.4", "continuum.wall_offset=centres"});
  EXPECT_EQ(wall_offset(at_wall), 0.0);
  EXPECT_EQ(wall_offset(centres), 0.7);
  const auto sol = continuum::solve_steady(steady_params(at_wall, "kinetic"));
  // Bins of d/2 = 0.7: the centres profile in bin j + 1 is the wall profile in bin j. 1500 bins
  // reach 35 scale heights T0/(m g) of the atmosphere: both grids hold all of the bed.
  const auto grid = fields::Grid::uniform_1d(0.0, 0.7 * 1500, 1500);
  const auto a = continuum_fields(at_wall, sol, grid), b = continuum_fields(centres, sol, grid);
  const auto direct = sol.fields(grid);
  EXPECT_EQ(a.find("number_density")->value, direct.find("number_density")->value);
  EXPECT_EQ(a.find("temperature")->value, direct.find("temperature")->value);
  EXPECT_EQ(b.grid.z_edges, grid.z_edges);
  EXPECT_EQ(std::get<double>(b.metadata.at("wall_offset")), 0.7);
  const auto& na = a.find("number_density")->value;
  const auto& nb = b.find("number_density")->value;
  EXPECT_EQ(nb[0], 0.0);  // below the lowest particle centre
  for (std::size_t j = 0; j + 1 < na.size(); ++j) ASSERT_NEAR(nb[j + 1], na[j], 1e-11 * na[0]) << j;
  double mass_a = 0.0, mass_b = 0.0;
  for (std::size_t j = 0; j < na.size(); ++j) {
    mass_a += na[j] * 0.7;
    mass_b += nb[j] * 0.7;
  }
  EXPECT_NEAR(mass_b, mass_a, 1e-9 * mass_a);  // the grid holds all of both beds
  const auto& Tb = b.find("temperature")->value;
  for (std::size_t j = 1; j < Tb.size(); ++j) ASSERT_NEAR(Tb[j], 30.0, 1e-12 * 30.0);  // r = 1: isothermal
}

}  // namespace
}  // namespace gw::compare
