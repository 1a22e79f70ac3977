#pragma once
// `compare --case X`: solve the continuum model for every closure the case names, simulate the
// particles, coarse-grain them onto the same grid, and report the deviations.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "gw/compare/report.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/closure.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::compare {

struct PipelineOptions {
  std::filesystem::path output_dir;  // everything of this case goes here
  std::string program = "compare";
  std::string command_line;
  bool check = false;       // evaluate the case's tolerances
  bool progress = true;     // progress line on a terminal (never in CI)
  // Checkpoints (<output_dir>/checkpoint/): saved every run.checkpoint_interval wall seconds
  // (0 = only on Ctrl-C) during equilibration and averaging, removed after a successful run.
  bool resume = false;      // continue from the checkpoint if there is one (same resolved case only)
  /// What an interrupted run tells the user to do (empty: the driver's "--resume" advice); study
  /// members, which always resume, say to rerun the study.
  std::string resume_hint;
  /// For tests: once the simulated time (case units) reaches stop_at, save a checkpoint and stop
  /// exactly as for Ctrl-C. NaN = never; ignored if the run resumes beyond it.
  double stop_at = std::numeric_limits<double>::quiet_NaN();
  bool time_series = false; // also write timeseries.csv (the engine's built-in series)
  bool trajectory = false;  // also write trajectory.h5 (H5MD) when run.trajectory_interval > 0
};

/// Refuses a --stop-at time (case units) that is negative or not finite, with gw::InputError: it
/// would stop before the run starts or never.
void check_stop_at(double stop_at);

/// The particle side of a case: coarse-grained fields (one set per equation of state, same
/// samples) in case units, and what the run cost.
struct ParticleResult {
  std::vector<fields::FieldSet> per_closure;
  /// The first and second half of the averaging window (no equation of state), for the
  /// stationarity test; absent with fewer than 4 blocks.
  std::optional<std::pair<fields::FieldSet, fields::FieldSet>> halves;
  /// The fields of each block alone (no equation of state, engine units: only their correlations
  /// between cells are used), for the stationarity test's correlated cells.
  std::vector<fields::FieldSet> blocks;
  /// An ensemble's members, each with its own block errors (no equation of state), in member
  /// order, for the check of those errors against the run-to-run scatter (error_check.hpp);
  /// empty for fewer than min_error_check_runs members.
  std::vector<fields::FieldSet> members;
  /// The fields of each drive-phase bin (coarsegrain.phase_bins > 0; no equation of state), in
  /// case units.
  std::vector<fields::FieldSet> phases;
  RunSummary run;                       // events = events of the averaging phase
  std::uint64_t total_events = 0;       // whole run (equilibration included)
  std::uint64_t pair_collisions = 0, wall_collisions = 0;
  std::uint64_t events_this_process = 0;  // excludes the part before a resumed checkpoint
  double wall_seconds_this_process = 0.0;
  bool resumed = false;
};

/// Height (case units) of compare's coarse-graining grid: the case's z_max (with a warning if the
/// continuum bed `sol` reaches higher), else where `sol` holds all but 1e-5 of its mass (rounded up
/// to whole bins, plus two bins of margin).
double grid_height(const config::Case& c, const continuum::SteadySolution& sol);
/// Height of the grid of a particle run alone (simulate): the case's z_max; gw::InputError naming
/// coarsegrain.z_max when the case leaves it 0.
double case_grid_height(const config::Case& c);

/// Equilibration, then averaging with one coarse-grainer whose fields are formed once per equation
/// of state (eos in case units), with checkpoints and resume as described in PipelineOptions. Writes only
/// timeseries.csv / trajectory.h5 if asked; the fields are returned. Ctrl-C (or stop_at): saves
/// a checkpoint and throws gw::Error saying "interrupted" and how to resume.
ParticleResult simulate_particles(const config::Case& c,
                                  const std::vector<std::unique_ptr<continuum::Closure>>& eos,
                                  double z_max, const PipelineOptions& options);

/// Writes <output_dir>/run.json (atomically): provenance of the run (program, version, commit,
/// seed, command line, resolved case) and its summary (events, collisions, repairs, wall time,
/// the files written). The provenance sidecar of timeseries.csv and trajectory.h5.
void write_run_json(const config::Case& c, const PipelineOptions& options, const ParticleResult& result,
                    const std::vector<std::string>& files);

/// <output_dir>/checkpoint
std::filesystem::path checkpoint_dir(const PipelineOptions& options);
/// Removes the checkpoint directory (after a successful run).
void remove_checkpoint(const PipelineOptions& options);

/// Title of the comparison plots: the case name, N, the drive (T0, or A and w) and r, and the
/// continuum's r when it differs from the particles'.
std::string plot_title(const config::Case& c);

/// Tolerances of a case in the report's terms.
Tolerances tolerances(const config::Case& c);
RegionRule region_rule(const config::Case& c);

/// Runs the whole comparison and writes into options.output_dir: particles.h5, continuum-<closure>.h5
/// (each with an .xmf sidecar), report.json, report.md (both with the a priori test of every closure,
/// a_priori.hpp), profiles.{png,svg}, deviations.{png,svg}, a_priori.{png,svg}.
/// Every file is written atomically. Throws gw::Error (or gw::InputError) on failure; on Ctrl-C the
/// run stops, nothing but the checkpoint is written, and the error says so (and how to resume).
Report run_case(const config::Case& c, const PipelineOptions& options);

// ---- Ensembles of independent runs (`compare --runs R`, driven by gw/studies/ensemble.hpp) ----------

/// A member's coarse-grainer state (<member_dir>/particle-state.h5) and counters (member.json).
std::filesystem::path member_state_file(const std::filesystem::path& member_dir);
std::filesystem::path member_summary_file(const std::filesystem::path& member_dir);

/// One member of an ensemble: the particle run of `c` (its own seed) on the grid
/// [0, c.coarsegrain.z_max] (the ensemble's, fixed by its parent: gw::InputError if 0), with
/// checkpoints and resume as simulate_particles; writes only the member's state and counters into
/// options.output_dir, each atomically, and removes its checkpoint. Holds that directory's lock.
void simulate_member(const config::Case& c, const PipelineOptions& options);

/// compare's grid height for `c` (from its first closure's steady state unless the case sets it):
/// the z_max an ensemble's members are given.
double ensemble_grid_height(const config::Case& c);

/// The comparison of an ensemble of independent runs of `c`: the continuum once, the members'
/// states merged in the order of `member_dirs` (coarsegrain::CoarseGrainer::merge: the error bars
/// are the run-to-run spread, a jackknife over runs), and the files of run_case written into
/// options.output_dir. The caller holds that directory's lock (it also holds it while the
/// members run). There is no stationarity test of the merged window (blocks are runs).
Report run_ensemble_case(const config::Case& c, const std::vector<std::filesystem::path>& member_dirs,
                         const PipelineOptions& options);

}  // namespace gw::compare
