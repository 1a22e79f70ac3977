// to_toml writes the fully resolved case; loading it gives an identical Case.
#include <cmath>

#include "test_helpers.hpp"

namespace gw::config::test {
namespace {

void expect_round_trip(const Case& c) {
  const std::string text = to_toml(c);
  Case back;
  ASSERT_NO_THROW(back = parse_case(text, "resolved.toml")) << text;
  EXPECT_EQ(back, c) << text;
  EXPECT_EQ(to_toml(back), text);
}

TEST(RoundTrip, MinimalCase) { expect_round_trip(parse(minimal)); }

TEST(RoundTrip, SeedAbove2To63) {
  for (const char* seed : {"9223372036854775808", "18446744073709551615"}) {
    const Case c = parse(minimal, {std::string("run.seed=") + seed});
    EXPECT_EQ(std::to_string(c.run.seed), seed);
    expect_round_trip(c);
  }
}

TEST(RoundTrip, EveryOptionalSection) {
  const std::string text = R"(
[case]
name = "full \"quoted\" name"
description = "tab\there, newline\nthere, backslash \\ and unicode é"
check = true

[system]
dimension = 2
lateral_size = [7.3]
lateral_boundary = ["dissipative"]
wall_restitution = 0.8
top = "wall"
height = 123.456
filling_layers = 10.1
diameter = 0.9
mass = 1.3
gravity = 0.7

[collision]
normal = "velocity-dependent"
restitution = 0.91
r0 = 0.85
v0 = 0.3
tc = 1e-5
v_min = 1e-7
wall_restitution_floor = 0.99

[drive]
type = "vibration"
shape = "biparabolic"
amplitude = 0.1
strength = 3.7

[initial]
type = "file"
file = "states/bed.h5"
packing = 0.45
temperature = 2.5

[run]
equilibration = 0
duration = 333.3
long_duration = 9999.9
sample_interval = 0.1
seed = 123456789012
checkpoint_interval = 0
trajectory_interval = 2.5

[coarsegrain]
kernel = "gauss"
width = 0.7
bin_width = 0.25
z_max = 40
blocks = 16

[continuum]
closures = ["dilute", "rivas2015", "kinetic"]
cells = 4000
prandtl = 0.7
restitution = 0.8

[check]
wall_layer = 1.5
dense_threshold = 0.25
min_packing = 0.02
[check.packing_fraction]
dense = 0.05
dilute = 0.1
[check.nT]
dilute = 0.2
)";
  const Case c = parse(text);
  EXPECT_EQ(c.system.n_particles, 82);  // round(10.1 * 7.3 / 0.9) = round(81.92): F counts layers of d = 0.9
  EXPECT_DOUBLE_EQ(c.drive.frequency, std::sqrt(3.7 * 0.7 * 0.9) / 0.1);
  expect_round_trip(c);
}

TEST(RoundTrip, RoughThreeDimensional) {
  const std::string text = R"(
[system]
dimension = 3
lateral_size = [6.0, 4.5]
lateral_boundary = ["periodic", "elastic"]
n_particles = 77
[collision]
tangential = "walton"
restitution = 0.7
tangential_restitution = -0.3
friction = 0.5
[drive]
type = "none"
[run]
duration = 50
[continuum]
closures = ["kinetic"]
)";
  const Case c = parse(text);
  EXPECT_DOUBLE_EQ(c.system.filling_layers, 77.0 / 27.0);
  expect_round_trip(c);
}

TEST(RoundTrip, RoughWallAndDynamicFriction) {
  const std::string base = R"(
[system]
dimension = 2
lateral_size = [8.0]
lateral_boundary = ["dissipative"]
wall_restitution = 0.9
top = "wall"
height = 40
n_particles = 50
[collision]
tangential = "walton"
restitution = 0.8
tangential_restitution = 0.4
friction = 0.3
)";
  const std::string rest = "[drive]\ntype = \"none\"\n[run]\nduration = 10\n";
  // Defaults: the resolved text carries the pairs' values for the three keys.
  const Case defaults = parse(base + rest);
  EXPECT_CONTAINS(to_toml(defaults), "friction = 0.3\nfriction_dynamic = 0.3\nwall_tangential_restitution = 0.4\n"
                                     "wall_friction = 0.3\n");
  expect_round_trip(defaults);
  // Own values, including ones with no short decimal form.
  const Case own = parse(base + "friction_dynamic = 0.1\nwall_tangential_restitution = -0.30000000000000004\n"
                                "wall_friction = 1.7\n" + rest);
  EXPECT_EQ(own.collision.tangential["wall_tangential_restitution"], -0.30000000000000004);
  EXPECT_CONTAINS(to_toml(own), "friction_dynamic = 0.1\nwall_tangential_restitution = -0.30000000000000004\n"
                                "wall_friction = 1.7\n");
  expect_round_trip(own);
  EXPECT_NE(own, defaults);
  // A smooth case writes none of the rough keys.
  EXPECT_EQ(to_toml(parse(minimal)).find("friction"), std::string::npos);
}

// collision.wall_tc is off by default and then not written (resolved cases of runs without it
// are unchanged); on, it is written and read back.
TEST(RoundTrip, WallTcWrittenOnlyWhenOn) {
  const Case off = parse(minimal);
  EXPECT_FALSE(off.collision.wall_tc);
  EXPECT_EQ(to_toml(off).find("wall_tc"), std::string::npos);
  const Case on = parse(replace(minimal, "restitution = 0.9", "restitution = 0.9\nwall_tc = true"));
  EXPECT_TRUE(on.collision.wall_tc);
  EXPECT_NE(to_toml(on).find("wall_tc = true"), std::string::npos);
  expect_round_trip(on);
}

TEST(RoundTrip, FloatsKeepEveryBit) {
  Case c = parse(minimal, {"collision.restitution=0.1", "drive.temperature=3.0000000000000004",
                           "run.duration=1e300", "collision.tc=2.2250738585072014e-308"});
  EXPECT_EQ(c.drive.temperature, 3.0000000000000004);
  expect_round_trip(c);
  EXPECT_CONTAINS(to_toml(c), "temperature = 3.0000000000000004\n");
  EXPECT_CONTAINS(to_toml(c), "restitution = 0.1\n");
}

TEST(RoundTrip, OutputIsTheDocumentedLayout) {
  const std::string text = to_toml(parse(minimal));
  EXPECT_CONTAINS(text, "[system]\ndimension = 2\nlateral_size = [5.0]\nlateral_boundary = [\"periodic\"]\n");
  EXPECT_CONTAINS(text, "n_particles = 60\nfilling_layers = 12.0\n");
  EXPECT_CONTAINS(text, "[continuum]\nclosures = [\"rivas2015\"]\ncells = 1000\n");
  EXPECT_EQ(text.find("height"), std::string::npos);  // open top: no height
}

}  // namespace
}  // namespace gw::config::test
