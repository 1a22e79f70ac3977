#pragma once
// The reports of a study: what analyse and analyse_vibrated (gw/studies/analysis.hpp) compute,
// and its files (report.json, report.md).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gw/analysis/convection.hpp"
#include "gw/analysis/fit.hpp"
#include "gw/common/provenance.hpp"

namespace gw::studies {

// ---- Thermal-wall studies ---------------------------------------------------------------------

/// A relative L2 deviation with its error.
struct Deviation {
  double value = 0.0, error = 0.0;
};

/// The gap between the particles and one continuum closure set: its deviation from every system
/// (member order; each against its own continuum, with its own wall jump and offset) and from the
/// particles' profiles extrapolated to d -> 0 (against the d -> 0 continuum: Dirichlet wall, no
/// offset; docs/scaling.md "Closure error or finite number"). `floor` is the relative L2 norm of
/// the extrapolated profile's errors, the deviation that noise alone would give.
struct ClosureGap {
  std::string closure;
  std::vector<Deviation> phi, T;
  Deviation phi_limit, T_limit;
  double phi_floor = 0.0, T_floor = 0.0;
};

/// What a d -> 0 gap says: a closure error if it exceeds twice its error and twice the noise floor,
/// else it is within noise and the gap at finite d is a finite-number effect.
bool is_closure_error(const Deviation& limit, double floor);

/// One system of a thermal study, over its seeds: profiles averaged over the seeds, errors the
/// seed-to-seed standard errors (seeds >= 2) or the run's own block errors (one seed). Every
/// *_error of a deviation is propagated from the profiles' errors to first order.
struct MemberResult {
  double d = 0.0;
  std::int64_t N = 0;
  double r = 0.0;
  double mass = 0.0;
  std::size_t seeds = 1;
  double phi_vs_continuum = 0.0, phi_vs_continuum_error = 0.0;  // relative L2 of packing fraction, bed without wall layer
  double T_vs_continuum = 0.0, T_vs_continuum_error = 0.0;      // same for k_B T / m
  double phi_vs_finest = 0.0, phi_vs_finest_error = 0.0;        // against the smallest d of the study (0 for itself)
  double T_vs_finest = 0.0, T_vs_finest_error = 0.0;
  double phi_error = 0.0;         // relative L2 norm of the standard errors (statistical size)
  double total_dissipation = 0.0, total_dissipation_error = 0.0;  // I_d
  double total_temperature = 0.0, total_temperature_error = 0.0;  // k_B T_t / m
  std::uint64_t events = 0;       // summed over the seeds
  double wall_seconds = 0.0;      // summed over the seeds
  // The runs' averaging windows (their own reports' "stationarity"): the longest tau_int
  // (samples), the fewest blocks, whether every run's blocks were >= 10 tau_int, and every failed
  // first-half/second-half test as "<member>: <field> <region>: ...".
  double tau_int = 0.0;
  std::int64_t blocks = 0;
  bool blocks_adequate = true;
  std::vector<std::string> stationarity_flags;
};

struct StudyReport {
  std::string name, reference_case, closure;
  std::vector<MemberResult> members;
  std::size_t seeds = 1;  // runs per system
  /// Deviation from the continuum vs d, weighted by the deviations' errors (unweighted when a
  /// deviation has no usable error).
  std::optional<analysis::PowerLawFit> phi_convergence, T_convergence;
  /// Every closure of the reference case (the first is `closure`). The d -> 0 profiles are
  /// weighted straight lines in d through each cell (>= 2 sizes); chi2/dof of those cell fits over
  /// the bed (NaN with two sizes: the lines are exact).
  std::vector<ClosureGap> gaps;
  double phi_extrapolation_chi2_per_dof = std::numeric_limits<double>::quiet_NaN();
  double T_extrapolation_chi2_per_dof = std::numeric_limits<double>::quiet_NaN();
  /// chi^2 of the cell fits below its 99.9 % quantile: lines in d describe the sizes (else the
  /// d -> 0 values are no measurement and get no verdict).
  bool phi_linear_in_d = true, T_linear_in_d = true;
  double continuum_total_temperature = 0.0;
  std::vector<std::filesystem::path> plots;
  Provenance provenance;  // the study's reference case, base seed, program and command
};

// ---- Vibrated studies (docs/scaling.md "Vibrated studies") ----------------------------------------

/// One system of a vibrated study over its seeds: means over the seeds; errors the seed-to-seed
/// standard errors (seeds >= 2) or the run's block errors (one seed).
struct VibratedMemberResult {
  std::string label;                // the group: d-0.5, S-20-d-0.5
  std::size_t seeds = 1;
  double d = 0.0, S = 0.0;
  std::int64_t N = 0;
  double r = 0.0, mass = 0.0, A_f = 0.0, w_f = 0.0;  // reference units
  double a0 = 0.0, a0_error = 0.0;  // LFO amplitude std(z_cm) [d_ref]
  double a0_block_error = 0.0;      // the block errors of the seeds combined: sqrt(sum e^2) / seeds
  double w0 = 0.0, w0_error = 0.0;  // LFO angular frequency [sqrt(g/d_ref)], over the resolved seeds
  double I0 = 0.0;
  std::size_t w0_seeds = 1;         // seeds whose spectral peak is resolved
  bool w0_resolved = true;          // false: no seed's peak is off the edge of the search range
  std::size_t w0_unmeasured = 0;    // seeds whose blocks have no spectral bin in the search range
  std::string w0_not_measured;      // "<member>: why" for the last of them
  double a0_whole = 0.0;            // std(z_cm) of the whole series (a0 is the blocks' own, averaged)
  double drift_z = 0.0;             // halves of the series' mean z_cm apart, in standard errors (largest |.| of the seeds)
  std::size_t drifting = 0;         // seeds with |drift_z| > 3
  bool stationary = true;           // no seed drifts
  bool has_C = false;               // x-z members: convection intensity (eq. 5.39) [sqrt(g d_ref)]
  double C = 0.0, C_error = 0.0, C_z = 0.0;
  double C_star = 0.0, C_star_error = 0.0;  // C / (A_f w_f): the convection against the shaking velocity
  double C_noise = 0.0;  // the C of the cells' errors alone (analysis::ConvectionIntensity::noise), seed mean
  /// The rolls' amplitude (analysis::roll_amplitude, the wall modes 1 .. kRollModes) with its
  /// error and noise floor, seed means [sqrt(g d_ref)]; mode and row z of the last seed.
  double roll = 0.0, roll_error = 0.0, roll_noise = 0.0, roll_z = 0.0;
  std::size_t roll_mode = 0;
  bool has_C_window = false;  // check.convection_window > 0: <C> over windows of that length
  double C_window_length = 0.0;  // [sqrt(d_ref/g)]
  double C_window = 0.0, C_window_error = 0.0, C_window_star = 0.0, C_window_star_error = 0.0;
  double total_temperature = 0.0, total_temperature_error = 0.0;  // z members: k_B T_t / m (Fig. 5.3b)
  std::uint64_t events = 0;         // summed over the seeds, as the CPU seconds
  double cpu_seconds = 0.0, events_per_cpu_second = 0.0;
  double periods_per_cpu_second = 0.0;  // drive periods of S_d simulated per CPU second
};

/// A long average leaves in C only rolls that persist, which need not reach A w: the second onset
/// is where C rises above this many times its noise floor.
inline constexpr double kOnsetNoiseMultiple = 5.0;
/// Wall modes in the rolls' amplitude: up to two roll pairs across the box.
inline constexpr std::size_t kRollModes = 4;

/// The onset of convection of one size: S* where C* = C / (A w) crosses 1 (thesis ch. 4), S
/// where C / C_noise crosses kOnsetNoiseMultiple, and (with check.convection_window) S where the
/// windows' C* crosses 1, each with its grid bracket and the drive frequency w = sqrt(S g d) / A
/// there (the thesis' w_c).
struct OnsetResult {
  double d = 0.0;
  analysis::Onset onset;
  double w_star = std::numeric_limits<double>::quiet_NaN(), w_star_error = std::numeric_limits<double>::quiet_NaN();
  analysis::Onset above_noise;
  double w_above_noise = std::numeric_limits<double>::quiet_NaN();
  double w_above_noise_error = std::numeric_limits<double>::quiet_NaN();
  bool has_window = false;
  analysis::Onset window;
  double w_window = std::numeric_limits<double>::quiet_NaN(), w_window_error = std::numeric_limits<double>::quiet_NaN();
};

struct VibratedReport {
  std::string name, reference_case, container;
  std::size_t seeds = 1;  // runs per system
  std::vector<VibratedMemberResult> members;  // plan order
  std::optional<analysis::PowerLawFit> a0_fit, w0_fit;  // weighted, over d, at each d the first S (column studies)
  std::vector<OnsetResult> onsets;                      // S* per d (studies over several S)
  double min_packing = 0.0;                             // rows used for C
  std::vector<std::filesystem::path> plots;
  Provenance provenance;
};

// ---- Files ------------------------------------------------------------------------------------

std::string to_json(const StudyReport& r);
std::string to_markdown(const StudyReport& r);
std::string to_json(const VibratedReport& r);
std::string to_markdown(const VibratedReport& r);

/// Makes the plots of a report and returns the images it wrote.
using MakePlots = std::function<std::vector<std::filesystem::path>()>;

/// Writes report.json and report.md into `dir`; then, if gnuplot is there, `make_plots()` (its
/// images become the report's plots) and both files again, now naming the plots.
void write_report(const std::filesystem::path& dir, StudyReport& rep, const MakePlots& make_plots);
void write_report(const std::filesystem::path& dir, VibratedReport& rep, const MakePlots& make_plots);

}  // namespace gw::studies
