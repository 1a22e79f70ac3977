#pragma once
// The case: everything a run needs, read from data/cases/<name>.toml, validated and resolved.
//
// A Case is plain data. Every field holds its resolved value (defaults applied, derived values
// computed: both n_particles and filling_layers, all three of amplitude/frequency/strength), so
// consumers never re-derive anything. Units: d = m = g = 1 (see docs/case-files.md for every key,
// its unit, default and range).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gw/common/model.hpp"

namespace gw::config {

// The case's own structure: which tables and keys exist. The physics models a case names
// (collision laws, side walls, drive shapes, kernels, closures) are not listed here: they are rows
// of the registries their modules own (gw/common/model.hpp), and a Case holds their names.
enum class Top { open, wall };
enum class DriveType { thermal, vibration, none };
enum class InitialType { lattice, file };
/// What a passing check means, so reports can say it: the tolerances record today's measured gap
/// (model error; a pass is a regression guard), or they are set for agreement within noise.
enum class CheckBasis { measured_gap, agreement };
/// The continuum's condition at a thermal wall: T = T0, or the kinetic temperature jump of its
/// Knudsen layer (rows "thermal" and "temperature-jump" of continuum::bottom_walls()).
enum class ContinuumWall { dirichlet, temperature_jump };
/// Where the continuum's domain starts when set against the particles: at the wall z = 0, or at
/// z = d/2, the lowest position of a particle centre (the profiles are shifted up by d/2).
enum class WallOffset { wall, centres };
/// The continuum's energy input at a vibrating floor: eq. (5.29), the saw-tooth limit n u^2
/// sqrt(2 m T) with u = A w ("saw-tooth"), or the period average of the collision heat of the
/// drive's own floor motion with a half-Maxwellian gas ("collisions", rows moving-floor-<shape>).
enum class ContinuumFloor { saw_tooth, collisions };
/// What the continuum makes of rough (Walton) pairs: the smooth closures at the effective
/// restitution of the rough pairs with the spin slaved to the translation
/// (continuum::rough_pair_balance), or at the normal restitution alone (the tangential impulse
/// ignored). No effect for smooth particles.
enum class RoughPairs { effective_restitution, normal_only };

/// The spelling used in case files.
std::string_view to_string(Top v);
std::string_view to_string(DriveType v);
std::string_view to_string(InitialType v);
std::string_view to_string(CheckBasis v);
std::string_view to_string(ContinuumWall v);
std::string_view to_string(WallOffset v);
std::string_view to_string(ContinuumFloor v);
std::string_view to_string(RoughPairs v);

/// A row of a module's model registry, by name, with its parameter values (case units, every
/// parameter of the row resolved).
struct ModelChoice {
  std::string name;
  model::Values values;
  double operator[](std::string_view key) const;  // gw::Error if the row has no such value
  bool operator==(const ModelChoice&) const = default;
};

/// Random close packing is not the limit here: these are the crystalline close-packing fractions
/// (hexagonal disks, fcc spheres), the absolute upper bound for any packing fraction.
inline constexpr double close_packing_2d = 0.9069;
inline constexpr double close_packing_3d = 0.7405;
double close_packing(int dimension);

struct CaseInfo {
  std::string name;         // default: file stem
  std::string description;
  bool check = false;       // part of `compare --all --check`
  bool operator==(const CaseInfo&) const = default;
};

struct System {
  int dimension = 2;                      // 2 (disks) or 3 (spheres)
  std::vector<double> lateral_size;       // D-1 entries: [l_x] or [l_x, l_y]
  std::vector<std::string> lateral_boundary; // D-1 rows of particles::wall_laws()
  double wall_restitution = 1.0;          // dissipative side walls and a dissipative floor
  Top top = Top::open;
  double height = 0.0;                    // box height; only for Top::wall (0 when open)
  std::int64_t n_particles = 0;           // N = round(filling_layers * base_area() / diameter^(D-1))
  double filling_layers = 0.0;            // F = N diameter^(D-1) / base_area(): monolayers, consistent with N
  double diameter = 1.0;
  double mass = 1.0;
  double gravity = 1.0;

  /// l_x in 2D, l_x l_y in 3D.
  double base_area() const;
  /// Disk area pi d^2/4 in 2D, sphere volume pi d^3/6 in 3D.
  double particle_volume() const;
  bool operator==(const System&) const = default;
};

/// The pair law is a normal law composed with a tangential law (particles::normal_laws() and
/// particles::tangential_laws()).
struct Collision {
  ModelChoice normal{"constant", {}};
  ModelChoice tangential{"smooth", {}};
  double restitution = 1.0;             // normal restitution r (the continuum's r by default)
  double tc = 0.0;                      // TC model time, 0 = off
  double v_min = 0.0;                   // velocity cut-off (r = 1 below it), 0 = off
  double wall_restitution_floor = 1.0;  // elastic/dissipative floors
  double wall_restitution_lid = 1.0;    // lid of a closed box (system.top = "wall"), fixed or vibrated
  bool wall_tc = false;                 // the TC model at dissipative walls too (needs tc > 0)
  bool operator==(const Collision&) const = default;
};

struct Drive {
  DriveType type = DriveType::thermal;
  double temperature = 0.0;  // thermal only: T0 (per degree of freedom, units m g d)
  std::string shape = "sine";  // vibration only: a row of particles::drive_shapes()
  double amplitude = 0.0;    // vibration only: A
  double frequency = 0.0;    // vibration only: angular w
  double strength = 0.0;     // vibration only: S = A^2 w^2 / (g d)
  bool operator==(const Drive&) const = default;
};

struct Initial {
  InitialType type = InitialType::lattice;
  double packing = 0.3;      // packing fraction of the initial lattice bed
  double temperature = 1.0;  // initial granular temperature
  std::string file;          // type = file: H5MD file, absolute path (resolved against the case dir)
  bool operator==(const Initial&) const = default;
};

struct Run {
  double equilibration = 1000.0;   // sim time before averaging
  double duration = 0.0;           // sim time averaged (required)
  double long_duration = 1e5;      // what `--long` uses instead of duration
  double sample_interval = 1.0;    // sim time between samples
  double sample_phase = -1.0;      // vibration only: drive phase of the samples in periods, [0, 1); -1 = not given
  std::uint64_t seed = 1;
  double checkpoint_interval = 300.0;  // wall-clock seconds, 0 = off
  double trajectory_interval = 0.0;    // sim time, 0 = off
  // Unit attributes of the trajectory: "reduced" (H5MD units module, d and tau = sqrt(d/g)) or
  // "none" (for readers that refuse units outside their own table, MDAnalysis among them).
  std::string trajectory_units = "reduced";
  bool operator==(const Run&) const = default;
};

struct Coarsegrain {
  std::string kernel = "heaviside";  // a row of coarsegrain::kernels()
  double width = 1.0;      // kernel width in d
  double bin_width = 1.0;  // grid spacing in d
  double z_max = 0.0;      // 0 = automatic from the data
  int blocks = 0;          // 0 = automatic block length
  int phase_bins = 0;      // vibration only: > 0 also averages the fields in this many bins of the drive phase
  bool operator==(const Coarsegrain&) const = default;
};

struct Continuum {
  std::vector<std::string> closures{"rivas2015"};  // rows of continuum::closure_registry()
  int cells = 1000;
  double prandtl = 1.0;
  double restitution = 1.0;  // restitution of the continuum model (default: collision.restitution)
  ContinuumWall wall = ContinuumWall::dirichlet;  // thermal drive only
  WallOffset wall_offset = WallOffset::wall;
  ContinuumFloor floor = ContinuumFloor::collisions;  // vibration drive only
  RoughPairs rough_pairs = RoughPairs::effective_restitution;  // rough (walton) particles only
  bool operator==(const Continuum&) const = default;
};

/// Maximum allowed relative L2 deviation of one field in the dense and the dilute region
/// (absent = not checked).
struct Tolerance {
  std::optional<double> dense;
  std::optional<double> dilute;
  bool operator==(const Tolerance&) const = default;
};

struct Check {
  double wall_layer = 1.0;       // z below this is excluded from deviations
  double dense_threshold = 0.3;  // packing fraction separating dense from dilute
  double min_packing = 0.01;     // cells more dilute than this (the empty top) are not compared
  double convection_window = 0.0;  // vibrated x-z study members: C also over windows this long (0: not)
  CheckBasis basis = CheckBasis::measured_gap;  // how the [check.<field>] tolerances were set
  std::map<std::string, Tolerance> fields;  // keys from check_fields()
  bool operator==(const Check&) const = default;
};

struct Case {
  CaseInfo info;  // [case]
  System system;
  Collision collision;
  Drive drive;
  Initial initial;
  Run run;
  Coarsegrain coarsegrain;
  Continuum continuum;
  Check check;
  bool operator==(const Case&) const = default;
};

/// A name that can be one output subdirectory: not empty, no '/' or '\\' or control
/// character, not "." or ".." (case.name, a study name).
bool is_plain_file_name(std::string_view name);
/// Field names accepted as [check.<field>].
const std::vector<std::string_view>& check_fields();

/// Parse, override, validate and resolve TOML text. `file` names the source in messages and is
/// the base for relative paths and the default case name. Throws gw::InputError.
Case parse_case(std::string_view toml_text, const std::filesystem::path& file,
                const std::vector<std::string>& sets = {});

/// Load a case file by path. Throws gw::InputError (unreadable file, syntax, validation).
Case load_case_file(const std::filesystem::path& file, const std::vector<std::string>& sets = {});

/// An existing file path, else the name of a shipped case (<data_dir>/cases/<name>.toml).
/// An unknown name is an error that lists the available cases.
Case load_case(const std::string& name_or_path, const std::vector<std::string>& sets = {});

/// Where a case name is looked up; the path need not exist.
std::filesystem::path resolve_case_path(const std::string& name_or_path);

/// $GW_DATA_DIR if set; else, for an installed program, <prefix>/share/granular-workbench (found
/// from the executable's path); else the source tree's data/ (compile-time).
std::filesystem::path data_dir();

/// Names of the shipped cases (stems of <data_dir>/cases/*.toml), sorted.
std::vector<std::string> list_cases();

/// The fully resolved case as TOML; loading it gives an identical Case.
std::string to_toml(const Case& c);

/// A key of the case schema as docs/case-files.md lists it (a test compares the two). A group of
/// keys read together (a model and its parameters, the vibration triple) is named by its first key.
struct SchemaKey {
  std::string key;                     // dotted, e.g. "run.duration"
  bool plain_number = false;           // a float with the default and range below
  std::optional<double> default_value; // plain numbers: absent = required
  std::optional<model::Range> range;   // plain numbers whose range does not depend on other keys
};
/// Every key in the order a resolved case lists them.
std::vector<SchemaKey> schema_keys();

}  // namespace gw::config
