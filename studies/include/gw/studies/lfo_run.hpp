#pragma once
// Low-frequency oscillation runs of a vibrated case (docs/lfo.md "Running"): R independent
// seeds of the engine, the centre-of-mass series z_cm(t) sampled every 0.05 T at fixed drive
// phases, the density profile centred on z_cm accumulated after the transient, the analysis of
// gw/analysis/lfo.hpp, and the plots of the spectrum and the series.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gw/config/case.hpp"
#include "gw/analysis/lfo.hpp"
#include "gw/continuum/dynamic.hpp"

namespace gw::studies {

/// z_cm is sampled every this fraction of the drive period (thesis ch. 2: 0.05 T).
inline constexpr double kLfoSampleFraction = 0.05;

/// Throws gw::InputError naming drive.type unless the case is a vibrated bed.
void require_vibrated(const config::Case& c);

/// The continuum side of `lfo --continuum`: the time-dependent hydrodynamics of the same case with
/// the floor moving as the drive (continuum/dynamic.hpp, BottomWall::moving_floor).
struct LfoContinuumOptions {
  bool enabled = false;
  std::string closure;       // empty: the case's first continuum.closures entry
  int cells = 100;           // Lagrangian cells
  double rtol = 1e-6;        // CVODE relative tolerance (absolute: 1e-2 rtol)
  bool resolved = false;     // resolve the floor's displacement (DynamicParams::floor_resolved)
};

struct LfoRunOptions {
  std::size_t runs = 1;   // seeds run.seed, run.seed + 1, ...
  bool progress = false;  // gw::Progress line per run (only shown on a terminal, not in CI)
  // The ensemble checkpoints into checkpoint_dir (on Ctrl-C and every run.checkpoint_interval
  // wall seconds) with the finished runs; see gw/runs/run.hpp for the resume policy.
  std::filesystem::path checkpoint_dir;
  bool resume = false;
  /// For tests: stop as if interrupted at this simulated time (case units) of every run; NaN: never.
  double stop_at = std::numeric_limits<double>::quiet_NaN();
  /// Not empty (under mpirun): run_lfo runs every run as a member process, this command plus
  /// "--member <case> --member-output <dir>" (run_lfo_member), spread over the MPI ranks
  /// (gw/runs/members.hpp), and adds their results in run order: the same bits as one process.
  std::vector<std::string> member_command;
  LfoContinuumOptions continuum;
};

/// Everything the engine runs produce, in particle units (d = m = g = 1).
struct LfoEnsemble {
  std::vector<analysis::lfo::Series> runs;  // z_cm from t = 0 (the transient is still in)
  analysis::lfo::Profile profile;           // density centred on z_cm, after the transient
  analysis::lfo::ModelOptions model;        // b and xi of that profile (CentredProfile)
  double profile_outside_fraction = 0.0;     // particles outside the profile's range
  double omega_drive = 0.0;                  // angular drive frequency omega_f
  double period = 0.0;                       // T = 2 pi / omega_f
  double sample_interval = 0.0;              // kLfoSampleFraction * T
  double t_transient = 0.0;                  // run.equilibration
  std::vector<std::uint64_t> seeds;
  std::uint64_t events = 0, floor_repairs = 0;
  double wall_seconds = 0.0;
};

/// Runs the vibrated case once per seed (one after another), to run.equilibration + run.duration.
/// Throws gw::InputError for a case that is not vibrated and gw::Error if interrupted (Ctrl-C),
/// after saving the checkpoint. The checkpoint is left for the caller to remove once the results
/// are written (runs::remove_checkpoint).
LfoEnsemble run_lfo_ensemble(const config::Case& c, const LfoRunOptions& opt);

/// One run of an ensemble as a member process (`lfo --member <case> --member-output <dir>`): the
/// case (its seed is the run's) run once with its checkpoint in <dir>/checkpoint (resumed), its
/// series, costs and centred profile written to <dir>/lfo-run.h5, then the done marker. The
/// member's case files are <output>/<case>/cases/seed-<s>.toml, its directory runs/seed-<s>/.
void run_lfo_member(const std::filesystem::path& case_file, const std::filesystem::path& output_dir,
                    double stop_at = std::numeric_limits<double>::quiet_NaN());

/// Analysis options for an ensemble: transient run.equilibration, drive frequency omega_f, Welch
/// segments of `segment_length` samples (0: each run is one segment; a segment longer than the
/// analysed series is shortened to the whole run), Hann window, model b and xi from the profile.
analysis::lfo::AnalysisOptions lfo_analysis_options(const LfoEnsemble& e, std::size_t segment_length);

/// lfo::analyse of the ensemble with those options (the profile gives the model frequencies).
analysis::lfo::Analysis analyse_ensemble(const LfoEnsemble& e, std::size_t segment_length);

/// Writes spectrum.{png,svg} (log power vs omega, omega_f and omega_0 marked) and zcm.{png,svg}
/// (the analysed z_cm series of every run) into `dir` through gnuplot, each image atomically;
/// data and scripts go to dir/plot-data. Returns the images. Throws gw::Error if gnuplot fails.
/// With `continuum`, both spectra and both z_cm histories are overlaid (its series in zcm.dat's last
/// column, its spectrum in spectrum-continuum.dat).
std::vector<std::filesystem::path> write_lfo_plots(const std::filesystem::path& dir, const std::string& title,
                                                   const analysis::lfo::Analysis& a, double omega_drive,
                                                   const analysis::lfo::Analysis* continuum = nullptr);

/// The dynamic continuum of a vibrated case and closure: the steady mapping of the case, the floor of
/// its drive (continuum::set_moving_floor: drive.shape, amplitude, frequency and
/// collision.wall_restitution_floor), started from the period-averaged steady state.
continuum::DynamicParams continuum_floor_params(const config::Case& c, const std::string& closure,
                                                const LfoContinuumOptions& o);

/// Refuses (gw::InputError) a continuum that cannot run, before anything runs: the closure's name
/// and dimension, the floor's row (drive.shape) and parameters. Nothing when o.enabled is false.
void check_lfo_continuum(const config::Case& c, const LfoContinuumOptions& o);

/// The continuum's z_cm(t) and its analysis.
struct LfoContinuum {
  std::string closure;
  continuum::DynamicParams params;
  analysis::lfo::Series series;      // z_cm every kLfoSampleFraction T from t = 0, at phase 0
  analysis::lfo::Analysis analysis;  // the particles' options (transient, segments, peak search); no profile
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double budget_residual = 0.0;      // (E(t) - E(0)) - (heat in - dissipated), over the run
  double heat_in = 0.0;              // heat into the bed over the run
};

/// Where run_lfo_continuum checkpoints: like solve --dynamic (studies/dynamic_checkpoint.hpp), in
/// `dir` (empty: no checkpoint), every run.checkpoint_interval wall seconds, on Ctrl-C and at
/// `stop_at` (for tests: as if interrupted at this simulated time; NaN: never), resumed when `resume`.
/// With the bi-parabolic drive each checkpoint waits for the next kink of the floor's velocity
/// (at most half a period), where the run restarts CVODE anyway: a resumed run then gives the
/// same series bit for bit; with the sine it agrees to the integration tolerances.
struct LfoContinuumCheckpoint {
  std::filesystem::path dir;
  bool resume = false;
  double stop_at = std::numeric_limits<double>::quiet_NaN();
};

/// Runs the continuum of the case for run.equilibration + run.duration and analyses its z_cm like
/// the particles' (one series; Welch segments of `segment_length` samples). Throws gw::Error when
/// interrupted (Ctrl-C or stop_at, after saving the checkpoint) or when CVODE fails. The
/// checkpoint is left for the caller to remove once the results are written.
LfoContinuum run_lfo_continuum(const config::Case& c, const LfoContinuumOptions& o, std::size_t segment_length,
                               const LfoContinuumCheckpoint& checkpoint = {});

/// What the `lfo` program produces: the ensemble, its analysis, and which plots were written.
struct LfoResult {
  LfoEnsemble ensemble;
  analysis::lfo::Analysis analysis;
  std::string plots;  // "spectrum.{png,svg}, zcm.{png,svg}", or why there are none
  std::optional<LfoContinuum> continuum;  // --continuum
};

/// The `lfo` program's run into `dir` (<output>/<case>): run_lfo_ensemble with its checkpoint in
/// dir/checkpoint (options.checkpoint_dir is set here), analyse_ensemble, a warning when particles
/// fell outside the centred profile or the spectral peak sits on the edge of the search range,
/// then lfo.h5 (provenance with `command_line`) and the plots as one result (an OutputTransaction),
/// and the checkpoint removed. With options.continuum.enabled also the continuum
/// (run_lfo_continuum, its checkpoint in dir/checkpoint-continuum, resumed and stopped with the
/// same options.resume and options.stop_at), written to lfo-continuum.h5 and overlaid in the
/// plots. Throws as run_lfo_ensemble.
LfoResult run_lfo(const config::Case& c, const std::filesystem::path& dir, LfoRunOptions options,
                  std::size_t segment_length, const std::string& command_line);

/// The lines `lfo` prints for a result: what was analysed, w0, I0 and A0 (its error "n/a" for one
/// run), the model frequencies when the profile gives them, and what was written into `dir`.
std::string lfo_summary(const config::Case& c, const LfoResult& r, const std::filesystem::path& dir);

}  // namespace gw::studies
