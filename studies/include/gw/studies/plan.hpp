#pragma once
// Scaling studies (thesis ch. 5 and Fig. 6.3): a reference case, the macroscopically
// equivalent family S_d from gw/studies/scaling.hpp, one separate process per member, and a report
// on a common grid in reference units. `scaling --case X --d 1,1/2,1/4` is the front end
// (apps/scaling.cpp); docs/scaling.md describes the mapping and the report.
//
// This header: the members and their cases (the plan). The member processes are in
// gw/studies/workers.hpp, the report data in gw/studies/analysis.hpp, its files in
// gw/studies/report.hpp.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "gw/config/case.hpp"
#include "gw/studies/scaling.hpp"

namespace gw::studies {

// ---- Case <-> scaling::System --------------------------------------------------------------

/// The reference System of a case. A thermal-wall column (lateral boundaries periodic, open top,
/// constant restitution): T0 = k_B T0 / m (drive.temperature / system.mass). A vibrated box
/// (drive.type = "vibration", thesis sec. 5.4): A_f = drive.amplitude, w_f = drive.frequency,
/// lateral boundaries periodic or elastic, elastic floor (collision.wall_restitution_floor = 1:
/// the laws assume that only particle-particle collisions dissipate), open top, constant
/// restitution; `container` says how its base follows d (column: D_e = 1; wide: l_x fixed,
/// D_e = 2). Throws gw::InputError naming the key for anything else. `reference_size_only`: every
/// member has the reference's diameter (a study over S only), where no scaling law applies, so
/// dissipative side walls and floor are allowed too (members keep the reference's walls).
scaling::System system_of(const config::Case& c, scaling::Container container = scaling::Container::column,
                          bool reference_size_only = false);

/// Particle mass of a member with diameter d: m_ref (d / d_ref)^D (same material density, (5.5)).
double member_mass(const config::Case& reference, double d);

/// The resolved case of S_d in the reference's units: diameter, mass, lateral sizes, N, r, T0
/// (k_B T0 = m_d T0), v_min from `s`; also initial temperature (k_B T / m invariant), continuum
/// restitution (eps law), and the TC time t_c ~ d (a microscopic time, mean free path / speed).
/// Times, bins, kernel width, z_max and the check section stay as in the reference (they are
/// hydrodynamic, invariant). Vibrated: drive.amplitude = A_f and drive.frequency = w_f of `s`
/// (drive.strength S invariant), and run.sample_interval x (d / d_ref)^(1/2) so that z_cm is
/// sampled at the same fraction of the drive period (0.05 T). Throws gw::InputError if the
/// continuum restitution has no S_d.
config::Case case_of(const config::Case& reference, const scaling::System& s, const std::string& name);

// ---- The plan -----------------------------------------------------------------------------

struct Member {
  std::string label;  // e.g. "d-0.25"; "S-20-d-0.25" in a study over S; "d-0.25-seed-3" with seeds
  std::string group;  // the label without the seed: the members of one system, analysed together
  scaling::System system;
  bool vibrated = false;    // runs run_vibrated_member (gw/studies/vibrated.hpp), not run_case
  std::string fields = "z"; // vibrated: "z" (column profiles) or "xz" (wide-box maps)
  double strength = 0.0;    // vibrated: shaking strength S of this member
  config::Case resolved;
  std::filesystem::path case_file;   // <study>/cases/<label>.toml
  std::filesystem::path output_dir;  // <study>/runs/<label>
};

struct Plan {
  std::string name;               // study name
  std::filesystem::path dir;      // <output>/<name>
  config::Case reference;         // with coarsegrain.z_max fixed to the common grid height
  scaling::System reference_system;
  std::vector<Member> members;    // in the order of the d list
  double z_max = 0.0;             // common grid [0, z_max] in bins of reference.coarsegrain.bin_width
  scaling::Container container = scaling::Container::column;
  std::vector<double> strengths;  // vibrated studies over S (empty: the reference's S only)
  std::size_t seeds = 1;          // independent runs per system (seeds run.seed .. run.seed + seeds - 1)
  std::string command_line;       // the command that made the study, for the reports' provenance
  bool vibrated() const { return reference.drive.type == config::DriveType::vibration; }
};

/// How a study is built beyond the d list.
struct PlanOptions {
  scaling::Container container = scaling::Container::column;
  /// Vibrated only: shaking strengths S (thesis Fig. 5.5); each gives one family over d with
  /// drive.amplitude kept and drive.frequency = sqrt(S g d) / A. Empty: the reference's S.
  std::vector<double> strengths;
  /// Independent runs of every system, seeds run.seed + k (`scaling --seeds K`): the report's
  /// errors are then the seed-to-seed standard errors. 1: one run each, named without the seed.
  std::size_t seeds = 1;
};

/// The container of a study from `choice` (`scaling --container`): "column", "wide", or "auto":
/// wide for a study over S (`strengths` not empty: a convection study) or a 3D box with
/// l_x >= 4 l_y (the wide-box geometry of thesis Fig. 5.1), else column. Throws gw::InputError
/// naming --container for anything else.
scaling::Container choose_container(const config::Case& reference, const std::vector<double>& strengths,
                                    const std::string& choice);

/// The study's name (its output subdirectory): `given`, or "<case>-scaling" when it is empty.
/// Throws gw::InputError naming --study unless it is a plain file name.
std::string study_name(const config::Case& reference, const std::string& given);

/// Builds the family for diameters `ds` (units of the reference diameter), fixes the common grid
/// height (the reference's z_max, else from its continuum solution like `compare`) and names
/// every member; the seeds of one system are consecutive members of one group. Throws
/// gw::InputError for invalid d (the generator's message), or naming --seeds for 0 seeds or
/// seeds that would wrap.
Plan make_plan(const config::Case& reference, const std::vector<double>& ds, const std::filesystem::path& output,
               const std::string& name, const PlanOptions& options = {});

/// Parses a comma-separated list of positive shaking strengths ("10,15,20"); throws
/// gw::InputError naming `what` for an empty list, a bad token, a non-positive or repeated value.
std::vector<double> parse_strength_list(std::string_view list, const std::string& what = "--S");

/// The generator's table (every parameter, N, cost) for the plan: one row per system, and a line
/// with the seeds when there are several.
std::string table(const Plan& plan);

/// Writes every member's resolved case (config::to_toml, full precision) into <study>/cases/.
void write_cases(const Plan& plan);

}  // namespace gw::studies
