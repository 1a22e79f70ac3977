// solve: the continuum side of a case alone, one field file per closure set.
//
//   solve --case leidenfrost                 # native grid of the steady solver
//   solve --case leidenfrost --bin 1         # cell averages on a uniform grid of 1 d bins
//   solve --case leidenfrost --dynamic       # time-dependent run for run.duration from the steady state
//   solve --dynamic --initial uniform --every 5 --set run.duration=2000
//   solve --dynamic --initial output/leidenfrost/particles.h5
//   solve --dynamic --resume                 # continue after Ctrl-C (or --stop-at)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/progress.hpp"
#include "gw/common/provenance.hpp"
#include "gw/common/version.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/compare/setup.hpp"
#include "gw/config/cli.hpp"
#include "gw/continuum/dynamic_run.hpp"
#include "gw/continuum/models.hpp"
#include "gw/continuum/history.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/runs/run.hpp"
#include "gw/studies/dynamic_checkpoint.hpp"

namespace {

namespace fs = std::filesystem;
namespace gc = gw::continuum;

struct DynamicOptions {
  std::string initial = "steady";  // steady | uniform | a field file
  double every = 0.0;              // 0: run.sample_interval (at most kDefaultFrames frames)
  bool resume = false;
  double stop_at = std::numeric_limits<double>::quiet_NaN();
};

/// Frames of a run without --every; a longer sample interval is used beyond this.
constexpr double kDefaultFrames = 1000;
/// Frames at most: they are kept in memory (with 1000 cells about 11 kB each: the Eulerian fields
/// and the native face heights) and each checkpoint writes them all.
constexpr double kMaxFrames = 20000;

// --------------------------------------------- steady --------------------------------------------

int solve_steady_case(const gw::config::Case& c, double bin, int argc, char** argv, const std::string& output) {
  const fs::path dir = fs::path(output) / c.info.name;
  gw::ensure_writable_directory(dir);
  const gw::OutputLock lock(dir);
  for (const auto& closure : c.continuum.closures) {
    const auto sol = gw::continuum::solve_steady(gw::compare::steady_params(c, closure));
    gw::fields::FieldSet fs;
    if (bin > 0) {
      const double top = sol.z_of_sigma(1e-5 * sol.sigma_faces.back());
      // A grid far finer than the solution's own (a few hundred cells) is a typo, and a huge
      // one would end in std::bad_alloc: refuse it.
      constexpr double kMaxBins = 1e6;
      if (!(std::ceil(top / bin) <= kMaxBins))
        throw gw::InputError(fmt::format("--bin {:g}: {:.3g} bins over the bed's height {:.4g} (at most {:g})", bin,
                                         std::ceil(top / bin), top, kMaxBins));
      const auto cells = static_cast<std::size_t>(std::ceil(top / bin));
      fs = sol.fields(gw::fields::Grid::uniform_1d(0.0, static_cast<double>(cells) * bin, cells));
    } else {
      fs = sol.native_fields();
    }
    fs.provenance = gw::make_provenance("continuum", "solve");
    fs.provenance.case_name = c.info.name;
    fs.provenance.case_toml = gw::config::to_toml(c);
    fs.provenance.seed = c.run.seed;
    fs.provenance.command_line = gw::join_command_line(argc, argv);
    const auto file = dir / ("continuum-" + closure + ".h5");
    gw::fields::write(fs, file.string());
    std::cout << fmt::format("{}: closure {}: n(0) = {:.6g}, T(top) = {:.6g}, wall heat flux = {:.6g}, "
                             "{} Newton iterations, {:.3g} s -> {}\n",
                             c.info.name, closure, sol.wall_density, sol.top_temperature(), sol.wall_heat_flux,
                             sol.stats.newton_iterations, sol.stats.seconds, file.string());
  }
  return 0;
}

// -------------------------------------------- dynamic --------------------------------------------

/// The dynamic solver's parameters for one closure of the case: the steady mapping (units, N,
/// cells, the thermal wall), the initial state, and no steady-state bounds (a fixed duration).
gc::DynamicParams dynamic_params(const gw::config::Case& c, const std::string& closure, const std::string& initial) {
  gc::SteadyParams s = gw::compare::steady_params(c, closure);
  // A vibrated case: the floor moves with the drive (the bottom-wall row of its shape); the steady
  // state the run starts from is then the period-averaged one.
  if (c.drive.type == gw::config::DriveType::vibration)
    gc::set_moving_floor(s, c.drive.shape, c.drive.amplitude, c.drive.frequency, c.collision.wall_restitution_floor);
  gc::DynamicParams p = gc::dynamic_params(s);
  p.t_max = std::max(c.run.duration, 1.0);  // solve_dynamic's bound, only validated here: advance() stops at the duration
  // A fixed-duration run ends at run.duration; a bound on the steps still catches a stalled one.
  p.max_steps = 10000000;
  if (initial == "steady") {
    p.initial = gc::InitialProfile::steady;
  } else if (initial == "uniform") {
    p.initial = gc::InitialProfile::uniform;
  } else {
    p.initial = gc::InitialProfile::file;
    p.initial_file = initial;
  }
  return p;
}

/// Output times k * every up to the duration, and the duration itself.
std::vector<double> output_times(double duration, double every) {
  std::vector<double> t;
  const auto n = static_cast<std::size_t>(std::floor(duration / every * (1.0 + 1e-12)));
  for (std::size_t k = 1; k <= n; ++k) t.push_back(std::min(static_cast<double>(k) * every, duration));
  if (t.empty() || t.back() < duration) t.push_back(duration);
  return t;
}

double frame_interval(const gw::config::Case& c, double every) {
  const double duration = c.run.duration;
  if (every > 0) {
    if (duration / every > kMaxFrames)
      throw gw::InputError(fmt::format("--every {:g}: {:.3g} frames over run.duration = {:g} (at most {:g})", every,
                                       duration / every, duration, kMaxFrames));
    return every;
  }
  if (duration / c.run.sample_interval <= kDefaultFrames) return c.run.sample_interval;
  gw::log::info("{}: run.sample_interval = {:g} gives {:.3g} frames over {:g}; writing one every {:g} (--every "
                "sets it)",
                c.info.name, c.run.sample_interval, duration / c.run.sample_interval, duration,
                duration / kDefaultFrames);
  return duration / kDefaultFrames;
}

/// Progress on a terminal: simulated time, steps/s, time left (silent in CI and when stderr is
/// not a terminal, like the particle runs').
class StepProgress {
 public:
  StepProgress(std::string label, double t0, double total)
      : label_(std::move(label)), t0_(t0), total_(total), enabled_(gw::Progress::terminal_wanted()) {}
  ~StepProgress() { finish(); }
  StepProgress(const StepProgress&) = delete;
  StepProgress& operator=(const StepProgress&) = delete;
  void update(double t, std::int64_t steps) {
    t_ = t;
    steps_ = steps;
    if (!enabled_ || std::chrono::steady_clock::now() - last_ < std::chrono::milliseconds(250)) return;
    draw(false);
    last_ = std::chrono::steady_clock::now();
  }
  void finish() {
    if (!enabled_ || done_) return;
    done_ = true;
    draw(true);
  }

 private:
  void draw(bool final) const {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double frac = total_ > t0_ ? (t_ - t0_) / (total_ - t0_) : 1.0;
    const double left = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
    std::fprintf(stderr, "\r%s: t = %.6g / %.6g (%5.1f%%), %.3g steps/s, %s %.0f s   ", label_.c_str(), t_, total_,
                 100.0 * t_ / total_, elapsed > 0 ? static_cast<double>(steps_) / elapsed : 0.0,
                 final ? "elapsed" : "left", final ? elapsed : left);
    if (final) std::fputc('\n', stderr);
    std::fflush(stderr);
  }
  std::string label_;
  double t0_, total_, t_ = 0.0;
  std::int64_t steps_ = 0;
  bool enabled_, done_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
};

/// The checkpoint of one closure's run is <output>/<case>/checkpoint-dynamic-<closure>/.
using gw::studies::DynamicCheckpoint;

/// Grid of the frames: the particle side's bins (coarsegrain.bin_width up to coarsegrain.z_max,
/// or compare's automatic height from the steady bed when z_max = 0).
gw::fields::Grid frame_grid(const gw::config::Case& c, const std::string& closure) {
  const double top = c.coarsegrain.z_max > 0
                         ? c.coarsegrain.z_max
                         : gw::compare::grid_height(c, gc::solve_steady(gw::compare::steady_params(c, closure)));
  const auto bins = static_cast<std::size_t>(std::max(1.0, std::round(top / c.coarsegrain.bin_width)));
  return gw::fields::Grid::uniform_1d(0.0, static_cast<double>(bins) * c.coarsegrain.bin_width, bins);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct ClosureRun {
  std::string closure;
  gc::DynamicParams params;
  std::unique_ptr<gc::DynamicRun> fresh;  // built before anything is written: validates the input
  gw::fields::Grid grid;
};

int solve_dynamic_case(const gw::config::Case& c, const DynamicOptions& o, int argc, char** argv,
                       const std::string& output) {
  const double duration = c.run.duration;
  const double every = frame_interval(c, o.every);
  const std::vector<double> times = output_times(duration, every);
  std::vector<ClosureRun> runs;
  for (const auto& closure : c.continuum.closures) {
    ClosureRun r;
    r.closure = closure;
    r.params = dynamic_params(c, closure, o.initial);
    r.fresh = std::make_unique<gc::DynamicRun>(r.params);
    r.grid = frame_grid(c, closure);
    runs.push_back(std::move(r));
  }

  const fs::path dir = fs::path(output) / c.info.name;
  gw::ensure_writable_directory(dir);
  const gw::OutputLock lock(dir);
  gw::install_interrupt_handler();
  gw::Provenance prov = gw::make_provenance("continuum", "solve");
  prov.case_name = c.info.name;
  prov.case_toml = gw::config::to_toml(c);
  prov.seed = c.run.seed;
  prov.command_line = gw::join_command_line(argc, argv);

  for (ClosureRun& r : runs) {
    const std::string label = c.info.name + " " + r.closure;
    const std::string key = gw::config::to_toml(c) + fmt::format("\n# solve --dynamic\nclosure = \"{}\"\ninitial = \"{}\"\n"
                                                                 "every = {:.17g}\n",
                                                                 r.closure, o.initial, every);
    DynamicCheckpoint checkpoint(dir / ("checkpoint-dynamic-" + r.closure), label, key);
    gc::DynamicState saved;
    gc::DynamicHistory history(r.grid);
    double restarts = 0;
    std::unique_ptr<gc::DynamicRun> run;
    if (checkpoint.resume(o.resume, saved, history)) {
      run = std::make_unique<gc::DynamicRun>(r.params, saved);
      restarts = checkpoint.value("restarts") + 1;
    } else {
      run = std::move(r.fresh);
      history.add(run->frame());
    }

    gw::log::info("{}: simulating t = {:.6g} to {:g} ({} cells, frames every {:g})", label, run->time(), duration,
                  r.params.cells, every);
    const auto wall0 = std::chrono::steady_clock::now();
    auto last_checkpoint = wall0;
    bool stopped_at = false;
    StepProgress progress(label, run->time(), duration);
    const auto keep_going = [&](double t, std::int64_t steps) {
      progress.update(t, steps - saved.steps);  // steps of this process
      if (std::isfinite(o.stop_at) && t >= o.stop_at) stopped_at = true;
      if (stopped_at || gw::interrupted()) return false;
      if (c.run.checkpoint_interval > 0 && seconds_since(last_checkpoint) >= c.run.checkpoint_interval) {
        checkpoint.save(run->state(), history, restarts, seconds_since(last_checkpoint));
        last_checkpoint = std::chrono::steady_clock::now();
      }
      return true;
    };
    const bool finished =
        run->advance(duration, times, [&](const gc::DynamicFrame& f) { history.add(f); }, keep_going);
    progress.update(run->time(), run->steps() - saved.steps);  // the last step too
    progress.finish();
    if (!finished) {
      checkpoint.save(run->state(), history, restarts, seconds_since(last_checkpoint));
      throw gw::Error(fmt::format("{}: interrupted at t = {:.6g}{}; checkpoint in {}; run the same command with "
                                  "--resume to continue",
                                  label, run->time(), stopped_at ? " (--stop-at)" : "", checkpoint.dir().string()));
    }

    const gc::DynamicStats st = run->stats();
    std::map<std::string, gw::fields::Attribute> md;
    md["solver"] = std::string("dynamic, fixed duration (Lagrangian mass coordinates, CVODE BDF)");
    md["closure"] = r.closure;
    md["initial"] = o.initial;
    md["duration"] = duration;
    md["every"] = every;
    md["cells"] = static_cast<std::int64_t>(r.params.cells);
    md["T0"] = r.params.T0;
    md["filling"] = r.params.filling;
    md["restitution"] = r.params.restitution;
    md["rtol"] = r.params.rtol;
    md["atol"] = r.params.atol;
    md["steps"] = static_cast<std::int64_t>(st.steps);
    md["restarts"] = static_cast<std::int64_t>(restarts);
    md["grid"] = std::string("Eulerian: coarsegrain.bin_width bins up to coarsegrain.z_max; native face heights "
                             "in /lagrangian/z_faces");
    const fs::path h5 = dir / ("continuum-dynamic-" + r.closure + ".h5");
    const fs::path csv = dir / ("timeseries-dynamic-" + r.closure + ".csv");
    {
      // The field history, its sidecar and the time series replace an earlier result together.
      gw::OutputTransaction result(dir);
      gc::write_history(history, h5, prov, md);
      gc::write_history_csv(history, csv, prov);
      result.commit();
    }
    checkpoint.remove();
    const gc::HistoryRow& a = history.rows().front();
    const gc::HistoryRow& b = history.rows().back();
    const double budget = (b.total_energy - a.total_energy) - (b.wall_heat_in - a.wall_heat_in) +
                          (b.dissipated - a.dissipated);
    std::cout << fmt::format("{}: closure {}: t = {:g}, {} frames, {} steps{}, z_cm {:.6g} -> {:.6g}, energy budget "
                             "residual {:.3g} of heat throughput {:.6g}, {:.3g} s -> {}\n",
                             c.info.name, r.closure, b.t, history.frames(), st.steps,
                             restarts > 0 ? fmt::format(" ({:g} restarts)", restarts) : "", a.centre_of_mass,
                             b.centre_of_mass, budget, b.wall_heat_in - a.wall_heat_in,
                             seconds_since(wall0),
                             h5.string());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  gw::fields::quiet_hdf5_errors();  // our messages name the file; the library stack buries them
  CLI::App app{"Solve the 1D granular hydrodynamics of a case for each of its closure sets: the steady state, or "
               "(--dynamic) a time-dependent run for run.duration.",
               "solve"};
  gw::config::CommonOptions common;
  common.case_name = "leidenfrost";
  gw::config::add_common_options(app, common);
  double bin = 0.0;
  bool dynamic = false;
  DynamicOptions dyn;
  app.add_option("--bin", bin, "write cell averages on a uniform grid of this spacing (0 = native grid)")
      ->check(gw::config::non_negative_number());
  app.add_flag("--dynamic", dynamic, "integrate the time-dependent equations for run.duration (docs/continuum-dynamic.md)");
  app.add_option("--initial", dyn.initial, "--dynamic: initial state 'steady' (default), 'uniform', or a field file "
                                           "(1D profile: number_density, temperature, optional velocity_z)");
  app.add_option("--every", dyn.every, "--dynamic: simulated time between frames (default run.sample_interval)")
      ->check(gw::config::positive_number());
  app.add_flag("--resume", dyn.resume, "--dynamic: continue from <output>/<case>/checkpoint-dynamic-<closure>/ if "
                                       "there is one");
  app.add_option("--stop-at", dyn.stop_at, "--dynamic, for tests: save a checkpoint and stop as if interrupted at this "
                                           "time");

  return gw::config::run_main(app, argc, argv, [&]() -> int {
    const bool dynamic_only = app.count("--initial") + app.count("--every") + app.count("--resume") +
                                  app.count("--stop-at") > 0;
    if (!dynamic && dynamic_only) throw gw::InputError("--initial, --every, --resume and --stop-at need --dynamic");
    if (dynamic && app.count("--bin") > 0)
      throw gw::InputError("--bin does not apply to --dynamic (its frames use the case's coarsegrain grid)");
    if (app.count("--stop-at") > 0) gw::compare::check_stop_at(dyn.stop_at);
    const auto c = common.load_case();
    return dynamic ? solve_dynamic_case(c, dyn, argc, argv, common.output)
                   : solve_steady_case(c, bin, argc, argv, common.output);
  });
}
