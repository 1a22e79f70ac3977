#pragma once
// Scaling studies (thesis ch. 5 and Fig. 6.3): a reference case, the macroscopically
// equivalent family S_d from gw/studies/scaling.hpp, one separate process per member, and a report
// on a common grid in reference units. `scaling --case X --d 1,1/2,1/4` is the front end
// (apps/scaling.cpp); docs/scaling.md describes the mapping and the report.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gw/analysis/convection.hpp"
#include "gw/analysis/fit.hpp"
#include "gw/studies/scaling.hpp"
#include "gw/studies/vibrated.hpp"
#include "gw/config/case.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::studies {

// ---- Case <-> scaling::System --------------------------------------------------------------

/// The reference System of a case. A thermal-wall column (lateral boundaries periodic, open top,
/// constant restitution): T0 = k_B T0 / m (drive.temperature / system.mass). A vibrated box
/// (drive.type = "vibration", thesis sec. 5.4): A_f = drive.amplitude, w_f = drive.frequency,
/// lateral boundaries periodic or elastic, elastic floor (collision.wall_restitution_floor = 1:
/// the laws assume that only particle-particle collisions dissipate), open top, constant
/// restitution; `container` says how its base follows d (column: D_e = 1; wide: l_x fixed,
/// D_e = 2). Throws gw::InputError naming the key for anything else.
scaling::System system_of(const config::Case& c, scaling::Container container = scaling::Container::column);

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
  std::string label;  // e.g. "d-0.25"; "S-20-d-0.25" in a study over S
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
  bool vibrated() const { return reference.drive.type == config::DriveType::vibration; }
};

/// How a study is built beyond the d list.
struct PlanOptions {
  scaling::Container container = scaling::Container::column;
  /// Vibrated only: shaking strengths S (thesis Fig. 5.5); each gives one family over d with
  /// drive.amplitude kept and drive.frequency = sqrt(S g d) / A. Empty: the reference's S.
  std::vector<double> strengths;
};

/// Builds the family for diameters `ds` (units of the reference diameter), fixes the common grid
/// height (the reference's z_max, else from its continuum solution like `compare`) and names
/// every member. Throws gw::InputError for invalid d (the generator's message).
Plan make_plan(const config::Case& reference, const std::vector<double>& ds, const std::filesystem::path& output,
               const std::string& name, const PlanOptions& options = {});

/// Parses a comma-separated list of positive shaking strengths ("10,15,20"); throws
/// gw::InputError naming `what` for an empty list, a bad token, a non-positive or repeated value.
std::vector<double> parse_strength_list(std::string_view list, const std::string& what = "--S");

/// The generator's table (every parameter, N, cost) for the plan.
std::string table(const Plan& plan);

/// Writes every member's resolved case (config::to_toml, full precision) into <study>/cases/.
void write_cases(const Plan& plan);

/// A member is complete when its marker file exists (written after all its outputs) and holds the
/// member's resolved case (so a rerun with other parameters does not reuse old outputs).
bool member_done(const Member& m);
std::filesystem::path done_marker(const Member& m);

/// Runs one member in this process (what a worker process does): run_case (thermal) or
/// run_vibrated_member with `fields` ("z" | "xz", vibrated only) into its output directory, then
/// the marker. Used by `scaling --member`.
void run_member(const std::filesystem::path& case_file, const std::filesystem::path& output_dir,
                const std::string& fields = "z");

struct RunOptions {
  std::vector<std::string> command;  // worker command; "--member <case> --member-output <dir>" is appended
  int jobs = 1;                      // at most this many worker processes at once
  bool progress = true;              // progress line on a terminal (silent in CI)
};

/// Runs every member not yet done as a separate process (posix_spawn + waitpid), at most
/// options.jobs at once; each worker's stdout/stderr go to <output_dir>/log.txt. Returns the
/// number of members run (skipped ones excluded). Throws gw::Error naming the failed members and
/// their logs; on Ctrl-C the workers are stopped (they write nothing half-done) and it throws.
std::size_t run_members(const Plan& plan, const RunOptions& options);

// ---- Analysis -------------------------------------------------------------------------------

/// ||a - b||_2 / ||b||_2 over the cells where mask is true (NaN cells excluded).
double relative_l2(const std::vector<double>& a, const std::vector<double>& b, const std::vector<bool>& mask);

/// Cells of the bed: centre at or above wall_layer and reference packing >= min_packing.
std::vector<bool> bed_mask(const fields::Grid& grid, const std::vector<double>& reference_packing,
                           double wall_layer, double min_packing);

/// Thesis Fig. 5.3 quantities of one profile (case units): total dissipation I_d = integral of
/// the dissipation density over z (per unit base), and total temperature per mass k_B T_t / m =
/// integral n T dz / (m integral n dz), the mean kinetic temperature per particle.
double total_dissipation(const fields::FieldSet& fs);
double total_temperature_per_mass(const fields::FieldSet& fs, double mass);

struct MemberResult {
  double d = 0.0;
  std::int64_t N = 0;
  double r = 0.0;
  double mass = 0.0;
  double phi_vs_continuum = 0.0;  // relative L2 of packing fraction, bed without wall layer
  double T_vs_continuum = 0.0;    // same for k_B T / m
  double phi_vs_finest = 0.0;     // against the smallest d of the study (0 for itself)
  double T_vs_finest = 0.0;
  double phi_error = 0.0;         // relative L2 norm of the standard errors (statistical size)
  double total_dissipation = 0.0; // I_d
  double total_temperature = 0.0; // k_B T_t / m
  std::uint64_t events = 0;
  double wall_seconds = 0.0;
};

struct StudyReport {
  std::string name, reference_case, closure;
  std::vector<MemberResult> members;
  std::optional<analysis::PowerLawFit> phi_convergence, T_convergence;  // deviation from continuum vs d (unweighted)
  double continuum_total_temperature = 0.0;
  std::vector<std::filesystem::path> plots;
};

/// Reads every member's particle field file (checks the common grid), solves the continuum once
/// for the reference (first closure), computes the report and writes report.json, report.md and
/// profiles.{png,svg} (if gnuplot is there) into the study directory.
StudyReport analyse(const Plan& plan);

std::string to_json(const StudyReport& r);
std::string to_markdown(const StudyReport& r);

// ---- Vibrated studies (docs/scaling.md "Vibrated studies") ----------------------------------------

struct VibratedMemberResult {
  std::string label;
  double d = 0.0, S = 0.0;
  std::int64_t N = 0;
  double r = 0.0, mass = 0.0, A_f = 0.0, w_f = 0.0;  // reference units
  double a0 = 0.0, a0_error = 0.0;  // LFO amplitude std(z_cm) [d_ref], block error
  double w0 = 0.0, w0_error = 0.0;  // LFO angular frequency [sqrt(g/d_ref)], block error
  double I0 = 0.0;
  bool w0_resolved = true;          // false: the spectral peak sits on the edge of the search range
  bool has_C = false;               // x-z members: convection intensity (eq. 5.39) [sqrt(g d_ref)]
  double C = 0.0, C_error = 0.0, C_z = 0.0;
  double total_temperature = 0.0;   // z members: k_B T_t / m (Fig. 5.3b)
  std::uint64_t events = 0;
  double cpu_seconds = 0.0, events_per_cpu_second = 0.0;
  double periods_per_cpu_second = 0.0;  // drive periods of S_d simulated per CPU second
};

struct OnsetResult {
  double d = 0.0;
  analysis::Onset onset;
};

struct VibratedReport {
  std::string name, reference_case, container;
  std::vector<VibratedMemberResult> members;  // plan order
  std::optional<analysis::PowerLawFit> a0_fit, w0_fit;  // weighted, over d, at each d the first S (column studies)
  std::vector<OnsetResult> onsets;                      // S* per d (studies over several S)
  double min_packing = 0.0;                             // rows used for C
  std::vector<std::filesystem::path> plots;
};

/// Reads every vibrated member (member.json, fields.h5), computes a0, w0 (with the power-law fits
/// over d when there are >= 2 sizes), C for x-z members and S* per d (>= 2 strengths), and writes
/// report.json, report.md and the plots: lfo.{png,svg} (a0 and w0 vs d), profiles.{png,svg}
/// (z members), convection.{png,svg} (C vs S per d, S* vs d).
VibratedReport analyse_vibrated(const Plan& plan);
std::string to_json(const VibratedReport& r);
std::string to_markdown(const VibratedReport& r);

}  // namespace gw::studies
