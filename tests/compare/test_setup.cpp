// particle_params: the rough-particle case keys reach the engine's SystemParams and WallSpec
// (pairs: beta0, mu, mu_d; every real wall: beta_w, mu_w). Exact: the values are copied.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "gw/compare/setup.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/closure.hpp"
#include "gw/particles/simulation.hpp"

namespace gw {
namespace {

using particles::WallKind;

// A closed 3D box with one periodic and one walled lateral axis, a resting dissipative floor and
// a lid: every kind of wall the rough keys apply to, and a periodic axis they must not touch.
const std::string closed_box = R"(
[system]
dimension = 3
lateral_size = [6.0, 5.0]
lateral_boundary = ["periodic", "dissipative"]
wall_restitution = 0.9
top = "wall"
height = 30
n_particles = 40
[collision]
tangential = "walton"
restitution = 0.85
tangential_restitution = 0.4
friction = 0.3
wall_restitution_floor = 0.8
wall_restitution_lid = 0.7
v_min = 1e-3
[drive]
type = "none"
[run]
duration = 1
[continuum]
closures = ["kinetic"]
)";

config::Case closed_case(const std::vector<std::string>& sets) {
  return config::parse_case(closed_box, "cases/closed.toml", sets);
}

TEST(RoughSetup, OwnWallAndDynamicFrictionKeysReachTheEngine) {
  const auto c = closed_case({"collision.friction_dynamic=0.125", "collision.wall_tangential_restitution=-0.25",
                              "collision.wall_friction=0.75"});
  const auto p = compare::particle_params<3>(c);
  ASSERT_TRUE(p.rough);
  EXPECT_EQ(p.tangential_restitution, 0.4);
  EXPECT_EQ(p.friction, 0.3);
  EXPECT_EQ(p.friction_dynamic, 0.125);
  // Periodic x: no contact, smooth defaults.
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(p.walls[0][s].kind, WallKind::Periodic);
    EXPECT_EQ(p.walls[0][s].tangential_restitution, -1.0);
    EXPECT_EQ(p.walls[0][s].friction, 0.0);
  }
  // Side walls in y, floor and lid: the wall keys (each keeps its own normal restitution).
  const std::vector<std::pair<int, int>> real{{1, 0}, {1, 1}, {2, 0}, {2, 1}};
  for (const auto& [axis, side] : real) {
    const auto& w = p.walls[axis][side];
    EXPECT_EQ(w.kind, WallKind::Dissipative) << axis << side;
    EXPECT_EQ(w.tangential_restitution, -0.25) << axis << side;
    EXPECT_EQ(w.friction, 0.75) << axis << side;
  }
  EXPECT_EQ(p.walls[1][0].restitution, 0.9);
  EXPECT_EQ(p.walls[2][0].restitution, 0.8);
  EXPECT_EQ(p.walls[2][1].restitution, 0.7);
  // The engine accepts the mapped parameters (its constructor validates every Walton pair).
  EXPECT_NO_THROW(particles::Simulation<3>(p, compare::initial_state<3>(c, p)));
}

TEST(RoughSetup, DefaultsGiveWallsThePairsValues) {
  const auto p = compare::particle_params<3>(closed_case({}));
  EXPECT_EQ(p.friction_dynamic, 0.3);  // = friction
  for (int axis = 1; axis < 3; ++axis)
    for (int s = 0; s < 2; ++s) {
      EXPECT_EQ(p.walls[axis][s].tangential_restitution, 0.4) << axis << s;
      EXPECT_EQ(p.walls[axis][s].friction, 0.3) << axis << s;
    }
  EXPECT_EQ(p.walls[0][0].tangential_restitution, -1.0);  // periodic
}

// A vibrated open column (the shipped rough case): moving floor and side walls get the wall
// keys, the open top is no wall.
TEST(RoughSetup, VibratedOpenColumnWalls) {
  const auto c = config::load_case("column-rough", {"collision.wall_tangential_restitution=0.5",
                                                     "collision.wall_friction=0.2", "collision.friction_dynamic=0.05"});
  const auto p = compare::particle_params<3>(c);
  EXPECT_EQ(p.friction, 0.1);
  EXPECT_EQ(p.friction_dynamic, 0.05);
  EXPECT_EQ(p.tangential_restitution, 0.95);
  for (const auto& [axis, side] : std::vector<std::pair<int, int>>{{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}}) {
    EXPECT_EQ(p.walls[axis][side].tangential_restitution, 0.5) << axis << side;
    EXPECT_EQ(p.walls[axis][side].friction, 0.2) << axis << side;
  }
  EXPECT_EQ(p.walls[2][1].kind, WallKind::Open);
  EXPECT_EQ(p.walls[2][1].friction, 0.0);
}

// 2D: the thermal floor of a rough Leidenfrost-type case gets the wall keys too (the engine
// redraws omega there; the values must still be the case's).
TEST(RoughSetup, TwoDimensionalThermalFloor) {
  const auto c = config::parse_case(R"(
[system]
dimension = 2
lateral_size = [10.0]
lateral_boundary = ["elastic"]
n_particles = 20
[collision]
tangential = "walton"
restitution = 0.9
tangential_restitution = 0.0
friction = 1.0
friction_dynamic = 0.5
wall_tangential_restitution = 1.0
wall_friction = 2.0
[drive]
type = "thermal"
temperature = 10
[run]
duration = 1
)",
                                    "cases/thermal.toml");
  const auto p = compare::particle_params<2>(c);
  EXPECT_EQ(p.friction_dynamic, 0.5);
  EXPECT_EQ(p.walls[0][0].kind, WallKind::Elastic);
  EXPECT_EQ(p.walls[1][0].kind, WallKind::Thermal);
  for (const auto& [axis, side] : std::vector<std::pair<int, int>>{{0, 0}, {0, 1}, {1, 0}}) {
    EXPECT_EQ(p.walls[axis][side].tangential_restitution, 1.0) << axis << side;
    EXPECT_EQ(p.walls[axis][side].friction, 2.0) << axis << side;
  }
  EXPECT_EQ(p.walls[1][1].kind, WallKind::Open);
}

}  // namespace
// A Case built in code names its model rows with every parameter (the reader resolves defaults
// for a file); a missing one is an error that names it, not a silent zero.
TEST(RoughSetup, CaseBuiltInCodeNeedsEveryParameterOfItsRow) {
  config::Case c = closed_case({});
  c.collision.tangential = {"walton", {{"tangential_restitution", 0.4}, {"friction", 0.3}}};
  EXPECT_THROW(
      {
        try {
          compare::particle_params<3>(c);
        } catch (const gw::Error& e) {
          EXPECT_NE(std::string(e.what()).find("walton\" has no parameter 'friction_dynamic'"), std::string::npos)
              << e.what();
          throw;
        }
      },
      gw::Error);
  c.collision.tangential.values.insert(
      {{"friction_dynamic", 0.3}, {"wall_tangential_restitution", 0.4}, {"wall_friction", 0.3}});
  const auto p = compare::particle_params<3>(c);
  EXPECT_TRUE(p.rough);
  EXPECT_EQ(p.friction_dynamic, 0.3);
  EXPECT_EQ(p.walls[1][0].tangential_restitution, 0.4);
  EXPECT_EQ(p.walls[2][0].friction, 0.3);
  const config::Case back = config::parse_case(config::to_toml(c), "resolved.toml", {});
  EXPECT_EQ(back.collision, c.collision);
}

// collision.wall_tc reaches the engine (off unless the case turns it on), with tc in particle units.
TEST(WallTcSetup, TheKeyReachesTheEngine) {
  EXPECT_FALSE(compare::particle_params<3>(closed_case({"collision.tc=1e-4"})).wall_tc);
  const auto p = compare::particle_params<3>(closed_case({"collision.tc=1e-4", "collision.wall_tc=true"}));
  EXPECT_TRUE(p.wall_tc);
  EXPECT_EQ(p.tc, 1e-4);
}

}  // namespace gw
