#pragma once
// One particle run: the engine, the state its observers carry, the chunked loop with progress,
// Ctrl-C / SIGTERM / SIGHUP, periodic checkpoints, and one resume policy. Every program that runs
// the engine for a result (compare, simulate, lfo, scaling members, vibrated members) drives it
// through a Run, so they checkpoint and resume the same way.
//
// Checkpoint directory layout (docs/ARCHITECTURE.md, "Checkpoints"): generation g of the state is
// engine-<g>.h5 plus one file per part (<part>-<g>.h5), and manifest.json, written last and
// atomically, names them. The manifest is the commit point: a crash while writing generation g+1
// leaves generation g valid. Older generations are deleted once the new manifest is in place.
//
// Resume policy:
//   - resume requested, checkpoint present: continue it if its manifest format, program version
//     and key (the resolved case and whatever else decides the result) equal this run's; else
//     refuse with gw::InputError naming the difference. Nothing is deleted.
//   - resume requested, no checkpoint: start from the beginning (logged).
//   - no resume, checkpoint present: it is replaced, with a warning naming it.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gw/particles/simulation.hpp"

namespace gw::runs {

/// Version of manifest.json. Readers refuse any other.
inline constexpr int kManifestFormat = 2;

/// What manifest.json records.
struct Manifest {
  int format = kManifestFormat;
  std::string version;     // gw version that wrote it
  std::string git_commit;  // commit of that build (informational: a mismatch is only reported)
  std::string key;         // must equal the resuming run's key
  int generation = 0;      // 0: no checkpoint yet
  std::string stage;       // the caller's name of where the run was (e.g. "equilibration")
  std::string engine;      // file names inside the checkpoint directory
  std::map<std::string, std::string> parts;
  std::map<std::string, double> values;  // the caller's bookkeeping (counters, earlier costs)
  double wall_seconds = 0.0;  // wall time of all processes up to this checkpoint
  double cpu_seconds = 0.0;   // CPU time of all processes up to this checkpoint
  double time = 0.0;          // simulated time (particle units)
};

/// Reads <dir>/manifest.json; gw::InputError naming the file if it is unreadable or malformed.
Manifest read_manifest(const std::filesystem::path& dir);
/// Writes <dir>/manifest.json atomically.
void write_manifest(const std::filesystem::path& dir, const Manifest& m);
/// Removes a checkpoint directory (after its run's results are written); a failure is logged.
void remove_checkpoint(const std::filesystem::path& dir);
/// First line where two keys differ ("checkpoint: '...', now: '...'"), for refusal messages.
std::string first_difference(const std::string& checkpoint, const std::string& now);
/// The manifest of a checkpoint that a run with `key` (named `label` in messages) may resume:
/// gw::InputError for another manifest format, program version or key (the first difference
/// named). Another git commit is only the caller's warning.
Manifest read_resumable_manifest(const std::filesystem::path& dir, const std::string& key, const std::string& label);

struct Options {
  std::filesystem::path checkpoint_dir;
  std::string label;    // names the run in messages (the case name)
  std::string key;      // resolved case text (plus anything else that decides the result)
  bool resume = false;  // see the policy above
  /// Wall seconds between periodic checkpoints; 0: only when interrupted.
  double checkpoint_interval = 0.0;
  /// Simulated time (particle units) at which to stop as if interrupted; NaN: never (tests).
  double stop_at = std::numeric_limits<double>::quiet_NaN();
  bool progress = false;  // progress line on a terminal (never in CI)
  /// What the user does to continue after an interruption (ends the message).
  std::string resume_hint = "run the same command with --resume to continue";
  /// Particle -> case time units, for messages only.
  std::function<double(double)> case_time = [](double t) { return t; };
};

/// A piece of run state besides the engine (a coarse-grainer, an accumulator of the caller),
/// saved into every checkpoint generation once added.
struct Part {
  std::string name;  // file-name stem: letters, digits, '-', '_'
  std::function<void(const std::filesystem::path&)> save;
};

template <int D>
class Run {
 public:
  using Engine = particles::Simulation<D>;

  /// Resumes the checkpoint in options.checkpoint_dir (policy above) or builds the engine with
  /// `make`. Installs the interrupt handler.
  Run(Options options, const std::function<std::unique_ptr<Engine>()>& make);

  Engine& engine() { return *engine_; }
  const Engine& engine() const { return *engine_; }
  /// Replaces the engine (the next member of an ensemble); observers must be added again.
  /// Checkpoints continue in the same directory with the next generation.
  void replace_engine(std::unique_ptr<Engine> engine);

  bool resumed() const { return resumed_; }
  /// The stage recorded in the resumed checkpoint, or set_stage's last value ("" for a fresh run).
  const std::string& stage() const { return stage_; }
  void set_stage(std::string stage) { stage_ = std::move(stage); }
  /// The file of part `name` in the resumed checkpoint, if it has one.
  std::optional<std::filesystem::path> saved_part(const std::string& name) const;
  /// Saved into every checkpoint from now on. A part of the same name replaces the earlier one.
  void add_part(Part part);
  /// Caller's bookkeeping carried through checkpoints (0 if never set).
  void set_value(const std::string& name, double value) { values_[name] = value; }
  double value(const std::string& name) const;

  /// Runs the engine to t_end (particle units) in chunks of about a quarter second of wall time:
  /// progress, periodic checkpoints, and on Ctrl-C (or stop_at) a checkpoint and gw::Error
  /// "<label>: interrupted at t = ... during <what>; ... <resume_hint>". Chunking does not change
  /// the trajectory, so a resumed run continues bit for bit.
  void advance(double t_end, const std::string& what);
  /// Writes a checkpoint generation now.
  void save_checkpoint();
  /// The run has its result: removes the checkpoint directory.
  void finish();

  /// Wall and CPU seconds of all processes of this run (earlier ones from the checkpoint).
  double wall_seconds() const;
  double cpu_seconds() const;
  double wall_seconds_this_process() const;
  std::uint64_t events_this_process() const { return engine_->stats().events - events_start_; }

 private:
  Options opt_;
  std::unique_ptr<Engine> engine_;
  Manifest last_;  // the checkpoint on disk (generation 0: none)
  bool resumed_ = false;
  std::string stage_;
  std::vector<Part> parts_;
  std::map<std::string, double> values_;
  std::uint64_t events_start_ = 0;
  double wall0_ = 0.0, cpu0_ = 0.0;  // this process's clocks at the start
  double earlier_wall_ = 0.0, earlier_cpu_ = 0.0;

  bool try_resume();
  [[noreturn]] void stop(const std::string& why, const std::string& what);
};

extern template class Run<2>;
extern template class Run<3>;

}  // namespace gw::runs
