// Every validation rule of the case schema, and the form of its error messages.
#include <numbers>
#include <sstream>

#include "test_helpers.hpp"

namespace gw::config::test {
namespace {

TEST(CaseValidation, MinimalCaseTakesDefaults) {
  const Case c = parse(minimal);
  EXPECT_EQ(c.info.name, "test");  // file stem
  EXPECT_FALSE(c.info.check);
  EXPECT_EQ(c.system.dimension, 2);
  EXPECT_EQ(c.system.lateral_boundary, std::vector<std::string>{"periodic"});
  EXPECT_EQ(c.system.top, Top::open);
  EXPECT_EQ(c.system.n_particles, 60);
  EXPECT_DOUBLE_EQ(c.system.filling_layers, 12.0);
  EXPECT_EQ(c.system.diameter, 1.0);
  EXPECT_EQ(c.collision.normal, (ModelChoice{"constant", {}}));
  EXPECT_EQ(c.collision.tangential, (ModelChoice{"smooth", {}}));
  EXPECT_EQ(c.collision.restitution, 0.9);
  EXPECT_EQ(c.collision.wall_restitution_floor, 1.0);
  EXPECT_EQ(c.drive.type, DriveType::thermal);
  EXPECT_EQ(c.drive.temperature, 30.0);  // integer accepted where a float is expected
  EXPECT_EQ(c.initial.type, InitialType::lattice);
  EXPECT_EQ(c.initial.packing, 0.3);
  EXPECT_EQ(c.run.equilibration, 1000.0);
  EXPECT_EQ(c.run.duration, 100.0);
  EXPECT_EQ(c.run.long_duration, 1e5);
  EXPECT_EQ(c.run.seed, 1u);
  EXPECT_EQ(c.run.checkpoint_interval, 300.0);
  EXPECT_EQ(c.coarsegrain.kernel, "heaviside");
  EXPECT_EQ(c.continuum.closures, std::vector<std::string>{"rivas2015"});
  EXPECT_EQ(c.continuum.cells, 1000);
  EXPECT_EQ(c.check.wall_layer, 1.0);
  EXPECT_EQ(c.check.dense_threshold, 0.3);
  EXPECT_TRUE(c.check.fields.empty());
}

TEST(CaseValidation, OutOfRangeNamesFileKeyAndValue) {
  EXPECT_EQ(error_of(replace(minimal, "restitution = 0.9", "restitution = 1.5")),
            "cases/test.toml: key 'collision.restitution' = 1.5: must be in [0, 1]");
  EXPECT_EQ(error_of(replace(minimal, "restitution = 0.9", "restitution = -0.1")),
            "cases/test.toml: key 'collision.restitution' = -0.1: must be in [0, 1]");
  EXPECT_EQ(error_of(replace(minimal, "temperature = 30", "temperature = 0")),
            "cases/test.toml: key 'drive.temperature' = 0: must be > 0");
  EXPECT_EQ(error_of(replace(minimal, "temperature = 30", "temperature = nan")),
            "cases/test.toml: key 'drive.temperature' = nan: must be > 0");
  EXPECT_EQ(error_of(replace(minimal, "n_particles = 60", "n_particles = 0")),
            "cases/test.toml: key 'system.n_particles' = 0: must be >= 1");
  EXPECT_EQ(error_of(replace(minimal, "dimension = 2", "dimension = 4")),
            "cases/test.toml: key 'system.dimension' = 4: must be 2 or 3");
  EXPECT_EQ(error_of(with("system", "diameter = -1")),
            "cases/test.toml: key 'system.diameter' = -1: must be > 0");
  EXPECT_EQ(error_of(with("run", "seed = -3")), "cases/test.toml: key 'run.seed' = -3: must be >= 0");
  EXPECT_EQ(error_of(with("continuum", "cells = 9")), "cases/test.toml: key 'continuum.cells' = 9: must be >= 10");
  EXPECT_EQ(parse(with("continuum", "cells = 10000000")).continuum.cells, 10'000'000);
  EXPECT_EQ(error_of(with("continuum", "cells = 10000001")),
            "cases/test.toml: key 'continuum.cells' = 10000001: must be <= 1e7");
  EXPECT_EQ(error_of(with("system", "wall_restitution = 2")),
            "cases/test.toml: key 'system.wall_restitution' = 2: must be in [0, 1]");
  EXPECT_EQ(error_of(with("initial", "packing = 0.95")),
            "cases/test.toml: key 'initial.packing' = 0.95: must be in (0, 0.9069)");
  EXPECT_EQ(error_of(with("check.temperature", "dense = -0.1")),
            "cases/test.toml: key 'check.temperature.dense' = -0.1: must be >= 0");
  EXPECT_CONTAINS(error_of(with("run", "sample_interval = 200")), "key 'run.sample_interval' = 200");
  EXPECT_CONTAINS(error_of(with("collision", "tc = -1")), "key 'collision.tc' = -1: must be >= 0");
  EXPECT_CONTAINS(error_of(with("coarsegrain", "width = 0")), "key 'coarsegrain.width' = 0: must be > 0");
  EXPECT_CONTAINS(error_of(with("coarsegrain", "blocks = -1")), "key 'coarsegrain.blocks' = -1: must be >= 0");
}

TEST(CaseValidation, WrongTypes) {
  EXPECT_EQ(error_of(replace(minimal, "restitution = 0.9", "restitution = \"abc\"")),
            "cases/test.toml: key 'collision.restitution' = \"abc\": expected a number");
  EXPECT_EQ(error_of(replace(minimal, "n_particles = 60", "n_particles = 60.5")),
            "cases/test.toml: key 'system.n_particles' = 60.5: expected an integer");
  EXPECT_EQ(error_of(replace(minimal, "lateral_size = [5.0]", "lateral_size = 5.0")),
            "cases/test.toml: key 'system.lateral_size' = 5.0: expected an array of numbers");
  EXPECT_EQ(error_of(replace(minimal, "lateral_size = [5.0]", "lateral_size = [\"wide\"]")),
            "cases/test.toml: key 'system.lateral_size' = [\"wide\"]: expected an array of numbers");
  EXPECT_EQ(error_of(with("case", "check = 1")), "cases/test.toml: key 'case.check' = 1: expected true or false");
  EXPECT_EQ(error_of(with("collision", "wall_tc = 1")),
            "cases/test.toml: key 'collision.wall_tc' = 1: expected true or false");
  EXPECT_EQ(error_of(with("case", "name = 3")), "cases/test.toml: key 'case.name' = 3: expected a string");
  EXPECT_EQ(error_of(with("continuum", "closures = \"kinetic\"")),
            "cases/test.toml: key 'continuum.closures' = \"kinetic\": expected an array of strings");
  EXPECT_EQ(error_of("system = 5\n"), "cases/test.toml: key 'system' = 5: expected a table");
}

TEST(CaseValidation, BadChoices) {
  EXPECT_EQ(error_of(with("collision", "normal = \"smooth\"")),
            "cases/test.toml: key 'collision.normal' = \"smooth\": expected one of \"constant\", "
            "\"velocity-dependent\"");
  EXPECT_CONTAINS(error_of(replace(minimal, "type = \"thermal\"", "type = \"shaker\"")),
                  "key 'drive.type' = \"shaker\": expected one of");
  EXPECT_CONTAINS(error_of(with("system", "lateral_boundary = [\"hard\"]")),
                  "key 'system.lateral_boundary' = [\"hard\"]: \"hard\" is not one of");
  EXPECT_CONTAINS(error_of(with("coarsegrain", "kernel = \"box\"")), "key 'coarsegrain.kernel' = \"box\"");
  EXPECT_CONTAINS(error_of(with("system", "top = \"lid\"")), "key 'system.top' = \"lid\"");
}

TEST(CaseValidation, UnknownKeysAreErrors) {
  const auto typo = error_of(with("collision", "restitutio = 0.8"));
  EXPECT_EQ(typo,
            "cases/test.toml: unknown key 'collision.restitutio' = 0.8 (did you mean 'collision.restitution'?)");
  const auto table = error_of(minimal + "\n[sytem]\nheight = 3\n");
  EXPECT_CONTAINS(table, "cases/test.toml: unknown key 'sytem' = {height = 3}");
  EXPECT_CONTAINS(error_of(minimal + "\nextra = 1\n"), "unknown key 'run.extra'");  // after [run]
  EXPECT_CONTAINS(error_of(with("check.pressure", "dense = 0.1")), "unknown key 'check.pressure'");
  EXPECT_CONTAINS(error_of(with("check.temperature", "dense = 0.1\nmiddle = 0.2")),
                  "unknown key 'check.temperature.middle'");
  // Every unknown key is listed, one per line.
  const auto two = error_of(with("run", "durration = 5\nsed = 3"));
  EXPECT_CONTAINS(two, "unknown key 'run.durration'");
  EXPECT_CONTAINS(two, "\ncases/test.toml: unknown key 'run.sed'");
}

TEST(CaseValidation, MissingRequiredKeys) {
  EXPECT_EQ(error_of(replace(minimal, "dimension = 2\n", "")),
            "cases/test.toml: missing required key 'system.dimension'");
  EXPECT_CONTAINS(error_of(replace(minimal, "restitution = 0.9\n", "")),
                  "cases/test.toml: missing required key 'collision.restitution'");
  EXPECT_CONTAINS(error_of(replace(minimal, "temperature = 30\n", "")),
                  "cases/test.toml: missing required key 'drive.temperature'");
  EXPECT_CONTAINS(error_of(replace(minimal, "type = \"thermal\"\n", "")), "missing required key 'drive.type'");
  EXPECT_CONTAINS(error_of(replace(minimal, "duration = 100\n", "")), "missing required key 'run.duration'");
  EXPECT_CONTAINS(error_of(replace(minimal, "lateral_size = [5.0]\n", "")),
                  "missing required key 'system.lateral_size'");
  EXPECT_CONTAINS(error_of(replace(minimal, "n_particles = 60\n", "")),
                  "give exactly one of system.n_particles and system.filling_layers");
  EXPECT_CONTAINS(error_of(with("system", "top = \"wall\"")), "missing required key 'system.height'");
  EXPECT_CONTAINS(error_of(with("initial", "type = \"file\"")), "missing required key 'initial.file'");
}

TEST(CaseValidation, MisspeltRequiredKeyIsNamedWithTheMissingOne) {
  EXPECT_EQ(error_of(replace(minimal, "restitution = 0.9", "restitutio = 0.9")),
            "cases/test.toml: missing required key 'collision.restitution'\n"
            "cases/test.toml: unknown key 'collision.restitutio' = 0.9 (did you mean 'collision.restitution'?)");
  EXPECT_EQ(error_of(replace(minimal, "duration = 100", "durration = 100")),
            "cases/test.toml: missing required key 'run.duration'\n"
            "cases/test.toml: unknown key 'run.durration' = 100 (did you mean 'run.duration'?)");
  // An unrelated unknown key is left to the unknown-key check.
  EXPECT_EQ(error_of(replace(minimal, "restitution = 0.9", "colour = 0.9")),
            "cases/test.toml: missing required key 'collision.restitution'");
}

TEST(CaseValidation, LateralShapeFollowsDimension) {
  EXPECT_CONTAINS(error_of(replace(minimal, "lateral_size = [5.0]", "lateral_size = [5.0, 5.0]")),
                  "key 'system.lateral_size' = [5.0, 5.0]: expected 1 entries [l_x] for dimension 2");
  EXPECT_CONTAINS(error_of(replace(minimal, "lateral_size = [5.0]", "lateral_size = [-5.0]")),
                  "key 'system.lateral_size' = [-5.0]: entries must be > 0");
  EXPECT_CONTAINS(error_of(replace(minimal, "lateral_size = [5.0]", "lateral_size = [0.5]")),
                  "at least system.diameter");
  EXPECT_CONTAINS(error_of(with("system", "lateral_boundary = [\"periodic\", \"elastic\"]")),
                  "key 'system.lateral_boundary' = [\"periodic\", \"elastic\"]: expected 1 entries");
  const Case c = parse(with("system", "lateral_boundary = [\"dissipative\"]\nwall_restitution = 0.5"));
  EXPECT_EQ(c.system.lateral_boundary, std::vector<std::string>{"dissipative"});
  EXPECT_EQ(c.system.wall_restitution, 0.5);
}

TEST(CaseValidation, ParticleCountAndFillingLayersAreConsistent) {
  const std::string by_f = replace(minimal, "n_particles = 60", "filling_layers = 12.25");
  const Case c = parse(by_f);
  EXPECT_EQ(c.system.n_particles, 61);  // round(12.25 * 5) = round(61.25)
  EXPECT_DOUBLE_EQ(c.system.filling_layers, 61.0 / 5.0);
  // Both keys are accepted when they agree (a resolved case holds both) ...
  EXPECT_EQ(parse(with("system", "filling_layers = 12")).system.n_particles, 60);
  // ... and rejected when they do not.
  EXPECT_CONTAINS(error_of(with("system", "filling_layers = 13")),
                  "key 'system.filling_layers' = 13: inconsistent with system.n_particles = 60");
  EXPECT_CONTAINS(error_of(replace(minimal, "n_particles = 60", "filling_layers = 0.05")),
                  "key 'system.filling_layers' = 0.05: gives N = round(F * base area / d^(D-1) = 0.25) = 0 particles");
  EXPECT_CONTAINS(error_of(replace(minimal, "n_particles = 60", "filling_layers = -1")), "must be > 0");
  EXPECT_CONTAINS(error_of(replace(minimal, "n_particles = 60", "n_particles = 200000000")), "1e8");
  // 3D: F = N / (l_x l_y).
  const Case c3 = parse(replace(replace(replace(minimal, "dimension = 2", "dimension = 3"), "[5.0]", "[5.0, 4.0]"),
                                "n_particles = 60", "filling_layers = 4") +
                        "\n[continuum]\nclosures = [\"kinetic\"]\n");
  EXPECT_EQ(c3.system.n_particles, 80);
  EXPECT_DOUBLE_EQ(c3.system.base_area(), 20.0);
}

TEST(CaseValidation, ClosedBoxMustHoldTheParticles) {
  // 60 disks of area pi/4 = 47.12 in a 5 x 10 box: packing 0.94 > 0.9069.
  EXPECT_CONTAINS(error_of(with("system", "top = \"wall\"\nheight = 10")),
                  "key 'system.n_particles' = 60: N = 60 particles fill 0.9425 of the closed box");
  // 5 x 20: packing 0.47 fits, but a lattice bed at packing 0.3 would be 31.4 high.
  EXPECT_CONTAINS(error_of(with("system", "top = \"wall\"\nheight = 20")),
                  "key 'initial.packing' = 0.3 (default): a lattice bed of 60 particles at this packing is 31.42 high");
  const Case c = parse(with("system", "top = \"wall\"\nheight = 20") + "\n[initial]\npacking = 0.6\n");
  EXPECT_EQ(c.system.top, Top::wall);
  EXPECT_EQ(c.system.height, 20.0);
  EXPECT_CONTAINS(error_of(with("system", "height = 20")),
                  "key 'system.height' = 20: only allowed with system.top = \"wall\"");
}

TEST(CaseValidation, CollisionLawKeys) {
  const Case vd = parse(with("collision", "normal = \"velocity-dependent\"\nr0 = 0.7\nv0 = 0.5"));
  EXPECT_EQ(vd.collision.normal, (ModelChoice{"velocity-dependent", {{"r0", 0.7}, {"v0", 0.5}}}));
  EXPECT_EQ(vd.collision.tangential.name, "smooth");
  EXPECT_CONTAINS(error_of(with("collision", "normal = \"velocity-dependent\"\nr0 = 0.7")),
                  "missing required key 'collision.v0': required for collision.normal = \"velocity-dependent\"");
  const Case rough = parse(with("collision", "tangential = \"walton\"\ntangential_restitution = -0.5\nfriction = 0.2"));
  EXPECT_EQ(rough.collision.normal.name, "constant");
  EXPECT_EQ(rough.collision.tangential["tangential_restitution"], -0.5);
  EXPECT_EQ(rough.collision.tangential["friction"], 0.2);
  EXPECT_CONTAINS(error_of(with("collision", "tangential = \"walton\"\ntangential_restitution = -1.5\nfriction = 0.2")),
                  "key 'collision.tangential_restitution' = -1.5: must be in [-1, 1]");
  EXPECT_CONTAINS(error_of(with("collision", "tangential = \"walton\"\ntangential_restitution = 0\nfriction = -1")),
                  "key 'collision.friction' = -1: must be >= 0");
  // The two halves compose: a velocity-dependent normal law with Walton's tangential law.
  const Case both = parse(with("collision", "normal = \"velocity-dependent\"\nr0 = 0.7\nv0 = 0.5\n"
                                            "tangential = \"walton\"\ntangential_restitution = 0.5\nfriction = 0.1"));
  EXPECT_EQ(both.collision.normal.name, "velocity-dependent");
  EXPECT_EQ(both.collision.tangential["wall_friction"], 0.1);
  // Names not in the registries, and keys of another row, are errors.
  EXPECT_EQ(error_of(with("collision", "normal = \"hertz\"")),
            "cases/test.toml: key 'collision.normal' = \"hertz\": expected one of \"constant\", \"velocity-dependent\"");
  EXPECT_CONTAINS(error_of(with("collision", "tangential = \"rough\"")),
                  "key 'collision.tangential' = \"rough\": expected one of \"smooth\", \"walton\"");
  EXPECT_EQ(error_of(with("collision", "r0 = 0.5")),
            "cases/test.toml: key 'collision.r0' = 0.5: only allowed with collision.normal = "
            "\"velocity-dependent\", not collision.normal = \"constant\"");
  EXPECT_CONTAINS(error_of(with("collision", "tangential = \"walton\"\ntangential_restitution = 0\nfriction = 0\nv0 = 1")),
                  "key 'collision.v0' = 1: only allowed with collision.normal = \"velocity-dependent\"");
  EXPECT_CONTAINS(error_of(with("collision", "friction = 0.3")),
                  "key 'collision.friction' = 0.3: only allowed with collision.tangential = \"walton\"");
  // A one-key law (older case files) gets a message that says how to write it.
  EXPECT_CONTAINS(error_of(with("collision", "model = \"rough\"")),
                  "key 'collision.model' = \"rough\": not a key: the pair law is a normal law composed with a tangential law");
}

// Rough particles: dynamic friction and the walls' own roughness. Each key is optional,
// defaults to the pairs' value, has its range, and is only allowed with tangential = "walton".
TEST(CaseValidation, RoughDynamicFrictionAndWallKeys) {
  const std::string pair = "tangential = \"walton\"\ntangential_restitution = -0.5\nfriction = 0.2";
  const ModelChoice defaults = parse(with("collision", pair)).collision.tangential;
  EXPECT_EQ(defaults["friction_dynamic"], 0.2);
  EXPECT_EQ(defaults["wall_tangential_restitution"], -0.5);
  EXPECT_EQ(defaults["wall_friction"], 0.2);

  const ModelChoice own = parse(with("collision", pair + "\nfriction_dynamic = 0.15\nwall_tangential_restitution = 0.7"
                                                         "\nwall_friction = 0.6"))
                              .collision.tangential;
  EXPECT_EQ(own["friction"], 0.2);
  EXPECT_EQ(own["tangential_restitution"], -0.5);
  EXPECT_EQ(own["friction_dynamic"], 0.15);
  EXPECT_EQ(own["wall_tangential_restitution"], 0.7);
  EXPECT_EQ(own["wall_friction"], 0.6);
  // Range ends are allowed: mu_d = 0 or mu, beta_w = -1 or 1, mu_w = 0.
  const ModelChoice ends = parse(with("collision", pair + "\nfriction_dynamic = 0.2\nwall_tangential_restitution = -1"
                                                          "\nwall_friction = 0"))
                               .collision.tangential;
  EXPECT_EQ(ends["friction_dynamic"], 0.2);
  EXPECT_EQ(ends["wall_tangential_restitution"], -1.0);
  EXPECT_EQ(ends["wall_friction"], 0.0);
  EXPECT_EQ(parse(with("collision", pair + "\nfriction_dynamic = 0\nwall_tangential_restitution = 1"))
                .collision.tangential["wall_tangential_restitution"],
            1.0);

  EXPECT_EQ(error_of(with("collision", pair + "\nfriction_dynamic = 0.25")),
            "cases/test.toml: key 'collision.friction_dynamic' = 0.25: must be in [0, collision.friction = 0.2]");
  EXPECT_CONTAINS(error_of(with("collision", pair + "\nfriction_dynamic = -0.1")),
                  "key 'collision.friction_dynamic' = -0.1: must be in [0, collision.friction = 0.2]");
  EXPECT_CONTAINS(error_of(with("collision", pair + "\nwall_tangential_restitution = 1.5")),
                  "key 'collision.wall_tangential_restitution' = 1.5: must be in [-1, 1]");
  EXPECT_CONTAINS(error_of(with("collision", pair + "\nwall_tangential_restitution = -1.01")),
                  "key 'collision.wall_tangential_restitution' = -1.01: must be in [-1, 1]");
  EXPECT_CONTAINS(error_of(with("collision", pair + "\nwall_friction = -2")),
                  "key 'collision.wall_friction' = -2: must be >= 0");
  EXPECT_CONTAINS(error_of(with("collision", pair + "\nwall_friction = inf")),
                  "key 'collision.wall_friction' = inf: must be >= 0");

  for (const char* key : {"friction_dynamic", "wall_tangential_restitution", "wall_friction"}) {
    EXPECT_EQ(error_of(with("collision", std::string(key) + " = 0.1")),
              "cases/test.toml: key 'collision." + std::string(key) +
                  "' = 0.1: only allowed with collision.tangential = \"walton\", not collision.tangential = \"smooth\"")
        << key;
  }
}

std::string vibrated(const std::string& drive_keys) {
  return replace(minimal, "type = \"thermal\"\ntemperature = 30", "type = \"vibration\"\nshape = \"sine\"\n" + drive_keys);
}

TEST(CaseValidation, VibrationNeedsExactlyTwoOfThree) {
  const Case aw = parse(vibrated("amplitude = 0.5\nfrequency = 4"));
  EXPECT_DOUBLE_EQ(aw.drive.strength, 0.25 * 16.0);  // S = A^2 w^2 / (g d)
  const Case as = parse(vibrated("amplitude = 0.5\nstrength = 4"));
  EXPECT_DOUBLE_EQ(as.drive.frequency, 4.0);
  const Case ws = parse(vibrated("frequency = 4\nstrength = 4"));
  EXPECT_DOUBLE_EQ(ws.drive.amplitude, 0.5);
  EXPECT_EQ(ws.drive.shape, "sine");
  // g and d enter S.
  const Case sd = parse(replace(vibrated("amplitude = 0.5\nfrequency = 4"), "n_particles = 60",
                                "n_particles = 60\ngravity = 2\ndiameter = 0.5"));
  EXPECT_DOUBLE_EQ(sd.drive.strength, 4.0);
  EXPECT_CONTAINS(error_of(vibrated("amplitude = 0.5")), "give exactly two of drive.amplitude");
  EXPECT_CONTAINS(error_of(vibrated("amplitude = 0.5\nfrequency = 4\nstrength = 5")),
                  "key 'drive.strength' = 5: inconsistent with drive.amplitude and drive.frequency");
  EXPECT_EQ(parse(vibrated("amplitude = 0.5\nfrequency = 4\nstrength = 4")).drive.strength, 4.0);
  EXPECT_CONTAINS(error_of(vibrated("amplitude = -0.5\nfrequency = 4")), "key 'drive.amplitude' = -0.5: must be > 0");
  EXPECT_CONTAINS(error_of(replace(vibrated("amplitude = 0.5\nfrequency = 4"), "shape = \"sine\"\n", "")),
                  "missing required key 'drive.shape'");
  EXPECT_CONTAINS(error_of(vibrated("amplitude = 0.5\nfrequency = 4\ntemperature = 3")),
                  "key 'drive.temperature' = 3: only allowed with drive.type = \"thermal\"");
  EXPECT_CONTAINS(error_of(with("drive", "amplitude = 0.5")),
                  "key 'drive.amplitude' = 0.5: only allowed with drive.type = \"vibration\"");
  const Case none = parse(replace(minimal, "type = \"thermal\"\ntemperature = 30", "type = \"none\""));
  EXPECT_EQ(none.drive.type, DriveType::none);
}

// run.sample_phase: a fraction of the drive period, only with a vibration drive, and the sample
// interval k T or T / k (here w = 4, T = pi / 2).
TEST(CaseValidation, SamplePhase) {
  const double T = std::numbers::pi / 2;
  auto phased = [&](const std::string& run_keys) {
    return replace(vibrated("amplitude = 0.5\nfrequency = 4"), "duration = 100", "duration = 100\n" + run_keys);
  };
  auto fmt17 = [](double x) {
    std::ostringstream o;
    o.precision(17);
    o << x;
    return o.str();
  };
  const Case strobe = parse(phased("sample_phase = 0.25\nsample_interval = " + fmt17(2 * T)));
  EXPECT_EQ(strobe.run.sample_phase, 0.25);
  EXPECT_EQ(strobe.run.sample_interval, 2 * T);
  EXPECT_EQ(parse(to_toml(strobe)), strobe);  // the resolved case keeps the key
  // T / 20 (the thesis' 0.05 T), written to 7 digits: within the 1e-6 rule.
  EXPECT_EQ(parse(phased("sample_phase = 0\nsample_interval = 0.07853982")).run.sample_phase, 0.0);
  EXPECT_EQ(parse(vibrated("amplitude = 0.5\nfrequency = 4")).run.sample_phase, -1.0);  // not set
  EXPECT_CONTAINS(error_of(phased("sample_phase = 0.25\nsample_interval = " + fmt17(0.7 * T))),
                  "key 'run.sample_interval' = 1.0995574287564276: with run.sample_phase, run.sample_interval = "
                  "1.0995574287564276 must be a multiple k T or a fraction T / k (k = 1, 2, ...) of the drive period "
                  "T = 2 pi / drive.frequency = 1.57079632679 (to 1e-6), so that the samples stay at the phase; it is 0.7 T");
  EXPECT_CONTAINS(error_of(phased("sample_phase = 0.25")),  // the default interval 1 is 0.637 T
                  "key 'run.sample_phase' = 0.25: with run.sample_phase, run.sample_interval = 1 must be a multiple");
  EXPECT_CONTAINS(error_of(phased("sample_phase = 1.0\nsample_interval = " + fmt17(T))),
                  "key 'run.sample_phase' = 1.0: must be in [0, 1) (a fraction of the drive period)");
  EXPECT_CONTAINS(error_of(phased("sample_phase = -0.1\nsample_interval = " + fmt17(T))),
                  "key 'run.sample_phase' = -0.1: must be in [0, 1)");
  EXPECT_EQ(error_of(with("run", "sample_phase = 0.5")),
            "cases/test.toml: key 'run.sample_phase' = 0.5: only allowed with drive.type = \"vibration\", not "
            "drive.type = \"thermal\"");
  // A file's phase yields to --set drive.type=thermal (a stale key of another drive).
  const Case thermal = parse(phased("sample_phase = 0.25\nsample_interval = " + fmt17(T)),
                             {"drive.type=thermal", "drive.temperature=3"});
  EXPECT_EQ(thermal.run.sample_phase, -1.0);
}

// coarsegrain.phase_bins: only with a vibration drive, and only with stroboscopic samples that fill
// every bin alike (T / K with K a multiple of the bins, no sample on a bin edge); w = 4, T = pi / 2.
TEST(CaseValidation, PhaseBins) {
  const double T = std::numbers::pi / 2;
  auto fmt17 = [](double x) {
    std::ostringstream o;
    o.precision(17);
    o << x;
    return o.str();
  };
  auto sampled = [&](const std::string& run_keys, const std::string& bins) {
    return replace(vibrated("amplitude = 0.5\nfrequency = 4"), "duration = 100", "duration = 100\n" + run_keys) +
           "[coarsegrain]\nphase_bins = " + bins + "\n";
  };
  const std::string midpoints = "sample_interval = " + fmt17(T / 16) + "\nsample_phase = 0.03125";
  const Case c = parse(sampled(midpoints, "8"));
  EXPECT_EQ(c.coarsegrain.phase_bins, 8);
  EXPECT_EQ(parse(to_toml(c)), c);  // the resolved case keeps the key
  EXPECT_NE(to_toml(c).find("phase_bins = 8"), std::string::npos);
  // 0 is the default and is not written (resolved cases without bins keep their text).
  const Case none = parse(sampled(midpoints, "0"));
  EXPECT_EQ(none.coarsegrain.phase_bins, 0);
  EXPECT_EQ(to_toml(none).find("phase_bins"), std::string::npos);
  EXPECT_EQ(parse(vibrated("amplitude = 0.5\nfrequency = 4")).coarsegrain.phase_bins, 0);

  EXPECT_CONTAINS(error_of(sampled(midpoints, "-1")), "key 'coarsegrain.phase_bins' = -1: must be >= 0");
  EXPECT_CONTAINS(error_of(sampled(midpoints, "1001")), "key 'coarsegrain.phase_bins' = 1001: must be <= 1000");
  EXPECT_CONTAINS(error_of(sampled(midpoints, "2.5")), "coarsegrain.phase_bins");
  // Without stroboscopic samples the phases are j sample_interval / T: on the edges or uneven.
  EXPECT_CONTAINS(error_of(sampled("sample_interval = " + fmt17(T / 16), "8")),
                  "key 'coarsegrain.phase_bins' = 8: phase bins need stroboscopic samples spread evenly over the "
                  "drive period: set run.sample_phase and run.sample_interval = T / K with K a multiple of 8");
  // 12 phases per period cannot fill 8 bins alike; one phase per period fills one bin.
  EXPECT_CONTAINS(error_of(sampled("sample_interval = " + fmt17(T / 12) + "\nsample_phase = 0.01", "8")),
                  "key 'coarsegrain.phase_bins' = 8: run.sample_interval = " + fmt17(T / 12) +
                      " is 1/12 of the drive period: the samples fall on 12 phase(s) per period, which must be a "
                      "multiple of the 8 phase bins");
  EXPECT_CONTAINS(error_of(sampled("sample_interval = " + fmt17(T) + "\nsample_phase = 0.01", "2")),
                  "is 1 times of the drive period: the samples fall on 1 phase(s) per period");
  // Phase 0 with T / 16 puts every second sample on an edge of the 8 bins.
  EXPECT_CONTAINS(error_of(sampled("sample_interval = " + fmt17(T / 16) + "\nsample_phase = 0", "8")),
                  "key 'coarsegrain.phase_bins' = 8: run.sample_phase = 0 puts samples on the edges of the phase "
                  "bins (each sample's bin would be decided by round-off); use a phase between two edges, e.g. the "
                  "midpoints run.sample_phase = 0.03125");
  EXPECT_EQ(error_of(with("coarsegrain", "phase_bins = 4")),
            "cases/test.toml: key 'coarsegrain.phase_bins' = 4: only allowed with drive.type = \"vibration\", not "
            "drive.type = \"thermal\"");
}

// The lid's restitution (a closed box; with a vibration drive the lid moves with the box).
TEST(CaseValidation, LidRestitution) {
  const std::string closed = replace(vibrated("amplitude = 0.5\nfrequency = 4"), "n_particles = 60",
                                     "n_particles = 60\ntop = \"wall\"\nheight = 40");
  EXPECT_EQ(parse(closed).collision.wall_restitution_lid, 1.0);
  const Case c = parse(replace(closed, "restitution = 0.9", "restitution = 0.9\nwall_restitution_lid = 0.7"));
  EXPECT_EQ(c.collision.wall_restitution_lid, 0.7);
  EXPECT_EQ(parse(to_toml(c)), c);
  EXPECT_CONTAINS(error_of(replace(closed, "restitution = 0.9", "restitution = 0.9\nwall_restitution_lid = 1.5")),
                  "key 'collision.wall_restitution_lid' = 1.5: must be in [0, 1]");
  EXPECT_CONTAINS(error_of(with("collision", "wall_restitution_lid = 0.7")),
                  "key 'collision.wall_restitution_lid' = 0.7: only allowed with system.top = \"wall\"");
  // The file's lid yields to --set system.top=open.
  const Case opened = parse(replace(closed, "restitution = 0.9", "restitution = 0.9\nwall_restitution_lid = 0.7"),
                          {"system.top=open"});
  EXPECT_EQ(opened.system.top, Top::open);
  EXPECT_EQ(opened.collision.wall_restitution_lid, 1.0);
}

TEST(CaseValidation, ClosureMustExistInTheDimension) {
  const std::string three_d =
      replace(replace(minimal, "dimension = 2", "dimension = 3"), "lateral_size = [5.0]", "lateral_size = [5.0, 5.0]");
  const auto msg = error_of(three_d);  // default closures = ["rivas2015"]
  EXPECT_CONTAINS(msg, "cases/test.toml: key 'continuum.closures'");
  EXPECT_CONTAINS(msg, "closure \"rivas2015\" has no 3D form (system.dimension = 3)");
  EXPECT_EQ(parse(three_d + "\n[continuum]\nclosures = [\"kinetic\", \"dilute\"]\n").continuum.closures.size(), 2u);
  EXPECT_CONTAINS(error_of(with("continuum", "closures = [\"magic\"]")), "unknown closure \"magic\"");
  EXPECT_CONTAINS(error_of(with("continuum", "closures = []")), "at least one closure");
  EXPECT_CONTAINS(error_of(with("continuum", "closures = [\"kinetic\", \"kinetic\"]")), "listed twice");
}

TEST(CaseValidation, CheckTolerances) {
  const Case c = parse(minimal + "\n[check]\nwall_layer = 2\n[check.temperature]\ndense = 0.1\n"
                                 "[check.mach_number]\ndilute = 0.3\n");
  EXPECT_EQ(c.check.wall_layer, 2.0);
  ASSERT_EQ(c.check.fields.size(), 2u);
  EXPECT_EQ(c.check.fields.at("temperature").dense, 0.1);
  EXPECT_FALSE(c.check.fields.at("temperature").dilute.has_value());
  EXPECT_EQ(c.check.fields.at("mach_number").dilute, 0.3);
  EXPECT_CONTAINS(error_of(with("check", "dense_threshold = 0")), "key 'check.dense_threshold' = 0: must be in (0,");
}

TEST(CaseValidation, ContinuumRestitutionFollowsTheParticles) {
  EXPECT_EQ(parse(minimal).continuum.restitution, 0.9);
  EXPECT_EQ(parse(minimal, {"collision.restitution=0.8"}).continuum.restitution, 0.8);
  EXPECT_EQ(parse(with("continuum", "restitution = 0.7")).continuum.restitution, 0.7);
  EXPECT_CONTAINS(error_of(with("continuum", "restitution = 1.2")),
                  "key 'continuum.restitution' = 1.2: must be in [0, 1]");
  // A resolved case keeps following collision.restitution unless the two differ on purpose.
  const Case resolved = parse_case(to_toml(parse(minimal)), "resolved.toml", {"collision.restitution=0.5"});
  EXPECT_EQ(resolved.continuum.restitution, 0.5);
  const Case deliberate = parse(with("continuum", "restitution = 0.7"));
  EXPECT_EQ(parse_case(to_toml(deliberate), "resolved.toml"), deliberate);
}

TEST(CaseValidation, CheckBasisSaysWhatAPassMeans) {
  EXPECT_EQ(parse(minimal).check.basis, CheckBasis::measured_gap);
  const Case agreement = parse(with("check", "basis = \"agreement\""));
  EXPECT_EQ(agreement.check.basis, CheckBasis::agreement);
  EXPECT_EQ(parse_case(to_toml(agreement), "resolved.toml"), agreement);
  EXPECT_EQ(to_toml(parse(minimal)).find("basis"), std::string::npos) << "the default is not written";
  EXPECT_CONTAINS(error_of(with("check", "basis = \"noise\"")),
                  "'check.basis'");
  EXPECT_CONTAINS(error_of(with("check", "basis = \"noise\"")), "\"measured_gap\", \"agreement\"");
}

TEST(CaseValidation, ContinuumWallConditionAndOffset) {
  const Case d = parse(minimal);
  EXPECT_EQ(d.continuum.wall, ContinuumWall::dirichlet);
  EXPECT_EQ(d.continuum.wall_offset, WallOffset::wall);
  // Defaults are not written, so resolved cases (and checkpoint keys) of existing runs stay the same.
  EXPECT_EQ(to_toml(d).find("wall ="), std::string::npos);
  EXPECT_EQ(to_toml(d).find("wall_offset"), std::string::npos);
  const Case j = parse(with("continuum", "wall = \"temperature-jump\"\nwall_offset = \"centres\""));
  EXPECT_EQ(j.continuum.wall, ContinuumWall::temperature_jump);
  EXPECT_EQ(j.continuum.wall_offset, WallOffset::centres);
  EXPECT_EQ(parse_case(to_toml(j), "resolved.toml"), j);
  EXPECT_EQ(parse(minimal, {"continuum.wall=temperature-jump"}).continuum.wall, ContinuumWall::temperature_jump);
  EXPECT_CONTAINS(error_of(with("continuum", "wall = \"knudsen\"")),
                  "cases/test.toml: key 'continuum.wall' = \"knudsen\": expected one of \"dirichlet\", \"temperature-jump\"");
  EXPECT_CONTAINS(error_of(with("continuum", "wall_offset = \"half\"")),
                  "key 'continuum.wall_offset' = \"half\": expected one of \"wall\", \"centres\"");
  EXPECT_CONTAINS(error_of(with("continuum", "wall_offset = 0.5")), "'continuum.wall_offset' = 0.5");
  // The jump is a condition of a thermal wall; the offset applies to every floor.
  EXPECT_CONTAINS(error_of(vibrated("amplitude = 0.5\nfrequency = 4") + "\n[continuum]\nwall = \"dirichlet\"\n"),
                  "key 'continuum.wall' = \"dirichlet\": only allowed with drive.type = \"thermal\", not drive.type = \"vibration\"");
  EXPECT_EQ(parse(vibrated("amplitude = 0.5\nfrequency = 4") + "\n[continuum]\nwall_offset = \"centres\"\n")
                .continuum.wall_offset,
            WallOffset::centres);
}

TEST(CaseValidation, MinPacking) {
  EXPECT_EQ(parse(minimal).check.min_packing, 0.01);
  EXPECT_EQ(parse(with("check", "min_packing = 0")).check.min_packing, 0.0);
  EXPECT_CONTAINS(error_of(with("check", "min_packing = 0.5")),
                  "key 'check.min_packing' = 0.5: must not exceed check.dense_threshold");
  EXPECT_CONTAINS(error_of(with("check", "min_packing = -0.1")), "key 'check.min_packing' = -0.1: must be in [0,");
}

TEST(CaseValidation, InitialFileIsResolvedAgainstTheCaseDirectory) {
  const std::string text = with("initial", "type = \"file\"\nfile = \"../states/bed.h5\"");
  const Case c = parse_case(text, "/data/cases/test.toml");
  EXPECT_EQ(c.initial.file, "/data/states/bed.h5");
  EXPECT_EQ(parse_case(with("initial", "type = \"file\"\nfile = \"/abs/bed.h5\""), "/x/y.toml").initial.file,
            "/abs/bed.h5");
  EXPECT_CONTAINS(error_of(with("initial", "file = \"bed.h5\"")),
                  "key 'initial.file' = \"bed.h5\": only allowed with initial.type = \"file\"");
}

TEST(CaseValidation, SyntaxErrorsNameTheFile) {
  const auto msg = error_of("[system\ndimension = 2\n");
  EXPECT_CONTAINS(msg, "cases/test.toml: invalid TOML");
}

TEST(CaseValidation, CaseNameAndDescription) {
  const Case c = parse(minimal + "\n[case]\nname = \"bed\"\ndescription = \"a bed\"\ncheck = true\n");
  EXPECT_EQ(c.info.name, "bed");
  EXPECT_EQ(c.info.description, "a bed");
  EXPECT_TRUE(c.info.check);
  EXPECT_CONTAINS(error_of(minimal + "\n[case]\nname = \"\"\n"), "key 'case.name' = \"\": must not be empty");
}

TEST(CaseValidation, SeedCoversTheFullUnsignedRangeExactly) {
  // TOML integers are signed 64-bit and the parser saturates larger literals at 2^63 - 1, which
  // made distinct seeds give the same run.
  EXPECT_EQ(parse(with("run", "seed = 9223372036854775807")).run.seed, 9223372036854775807u);
  EXPECT_EQ(parse(with("run", "seed = 9223372036854775808")).run.seed, 9223372036854775808u);
  EXPECT_EQ(parse(with("run", "seed = 18446744073709551615")).run.seed, 18446744073709551615u);
  EXPECT_EQ(parse(with("run", "seed = 0xFFFF_FFFF_FFFF_FFFE")).run.seed, 18446744073709551614u);
  EXPECT_EQ(parse(with("run", "seed = 0")).run.seed, 0u);
  EXPECT_EQ(parse(minimal, {"run.seed=9223372036854775809"}).run.seed, 9223372036854775809u);
  EXPECT_EQ(error_of(with("run", "seed = 18446744073709551616")),
            "cases/test.toml: key 'run.seed' = 18446744073709551616: must be <= 18446744073709551615 (2^64 - 1)");
  EXPECT_EQ(error_of(minimal, {"run.seed=-1"}),
            "cases/test.toml: key 'run.seed' = -1 (from --set run.seed=-1): must be >= 0");
  EXPECT_EQ(error_of(with("run", "seed = 1.5")), "cases/test.toml: key 'run.seed' = 1.5: expected an integer");
}

TEST(CaseValidation, CaseNameIsAPlainFileName) {
  // It names the output subdirectory, so it must not lead out of --output or into subdirectories.
  EXPECT_EQ(error_of(minimal, {"case.name=../../escape"}),
            "cases/test.toml: key 'case.name' = \"../../escape\" (from --set case.name=../../escape): must be a "
            "plain file name (no '/' or '\\', not '.' or '..'): it names the output directory");
  for (const char* bad : {"a/b", "/abs", "..", ".", "a\\b", "tab\there"}) {
    EXPECT_CONTAINS(error_of(minimal, {"case.name=" + std::string(bad)}), "key 'case.name' = \"");
  }
  EXPECT_CONTAINS(error_of(minimal + "\n[case]\nname = \"a/b\"\n"), "key 'case.name' = \"a/b\": must be a plain");
  EXPECT_EQ(parse(minimal, {"case.name=my-bed_2.v1"}).info.name, "my-bed_2.v1");
}

}  // namespace
}  // namespace gw::config::test
