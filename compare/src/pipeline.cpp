#include "gw/compare/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "chunked_run.hpp"
#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/progress.hpp"
#include "gw/compare/plot.hpp"
#include "gw/compare/setup.hpp"
#include "gw/compare/units.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/particles/h5md.hpp"
#include "gw/particles/simulation.hpp"

namespace gw::compare {
namespace fs = std::filesystem;

Tolerances tolerances(const config::Case& c) {
  Tolerances t;
  for (const auto& [field, tol] : c.check.fields) t[field] = {tol.dense, tol.dilute};
  return t;
}

void check_stop_at(double stop_at) {
  if (!(std::isfinite(stop_at) && stop_at >= 0))
    throw InputError(fmt::format("--stop-at {}: must be a simulated time >= 0", stop_at));
}

std::string plot_title(const config::Case& c) {
  std::string t = fmt::format("{}: N = {}", c.info.name, c.system.n_particles);
  if (c.drive.type == config::DriveType::thermal) t += fmt::format(", T0 = {:g} m g d", c.drive.temperature);
  if (c.drive.type == config::DriveType::vibration)
    t += fmt::format(", A = {:g} d, w = {:g} (g/d)^1/2", c.drive.amplitude, c.drive.frequency);
  t += fmt::format(", r = {:g}", c.collision.restitution);
  if (c.continuum.restitution != c.collision.restitution)
    t += fmt::format(" (continuum r = {:g})", c.continuum.restitution);
  return t;
}

RegionRule region_rule(const config::Case& c) {
  RegionRule r;
  r.wall_layer = c.check.wall_layer;
  r.dense_threshold = c.check.dense_threshold;
  r.min_packing = c.check.min_packing;
  return r;
}

namespace {

Provenance provenance_for(const config::Case& c, const PipelineOptions& o, std::string source) {
  Provenance p = make_provenance(std::move(source), o.program);
  p.case_name = c.info.name;
  p.case_toml = config::to_toml(c);
  p.seed = c.run.seed;
  p.command_line = o.command_line;
  return p;
}

// ---------------------------------------------------------------- checkpoints
//
// <output_dir>/checkpoint/ holds generation g of the run state: engine-<g>.h5 (the engine),
// cg-<g>-<k>.h5 (coarse-grainer of closure k, averaging phase only) and manifest.json, written
// last and atomically, which names them. The manifest is the commit point: a crash while writing
// generation g+1 leaves generation g valid. Older generations are deleted after the manifest.

constexpr int kCheckpointFormat = 1;

struct Manifest {
  int generation = 0;
  std::string phase;             // "equilibration" | "averaging"
  std::string case_toml;         // the resolved case the state belongs to
  std::string engine;            // file names inside the checkpoint directory
  std::vector<std::string> coarse_grainers;
  std::uint64_t events_at_averaging = 0;  // engine events when averaging started
  double wall_seconds = 0.0;              // wall time of all earlier processes
  double time = 0.0;                      // simulated time (particle units), for messages
};

Manifest read_manifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  std::ifstream in(file);
  if (!in) throw InputError("checkpoint " + file.string() + " cannot be read");
  try {
    nlohmann::json j;
    in >> j;
    if (j.at("format").get<int>() != kCheckpointFormat)
      throw InputError("checkpoint " + file.string() + " has another format; remove " + dir.string());
    Manifest m;
    m.generation = j.at("generation").get<int>();
    m.phase = j.at("phase").get<std::string>();
    m.case_toml = j.at("case_toml").get<std::string>();
    m.engine = j.at("engine").get<std::string>();
    m.coarse_grainers = j.at("coarse_grainers").get<std::vector<std::string>>();
    m.events_at_averaging = j.at("events_at_averaging").get<std::uint64_t>();
    m.wall_seconds = j.at("wall_seconds").get<double>();
    m.time = j.at("time").get<double>();
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("checkpoint " + file.string() + " is malformed (" + e.what() + "); remove " + dir.string());
  }
}

void write_manifest(const fs::path& dir, const Manifest& m) {
  nlohmann::json j;
  j["format"] = kCheckpointFormat;
  j["generation"] = m.generation;
  j["phase"] = m.phase;
  j["case_toml"] = m.case_toml;
  j["engine"] = m.engine;
  j["coarse_grainers"] = m.coarse_grainers;
  j["events_at_averaging"] = m.events_at_averaging;
  j["wall_seconds"] = m.wall_seconds;
  j["time"] = m.time;
  write_text_atomically(dir / "manifest.json", j.dump(2) + "\n");
}

/// First line where two resolved cases differ (for the refusal message).
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return "no difference";
    if (!ga || !gb || la != lb)
      return "checkpoint: '" + (ga ? la : std::string("<end>")) + "', now: '" + (gb ? lb : std::string("<end>")) + "'";
  }
}

/// One particle run: the engine, its coarse-grainers and trajectory writer, and the checkpoint
/// bookkeeping. Runs in chunks of simulated time so it can look at the wall clock; chunking does
/// not change the trajectory (run_until only moves the clock, particles keep their own times).
template <int D>
class ParticleRun {
 public:
  ParticleRun(const config::Case& c, const std::vector<std::unique_ptr<continuum::Closure>>& eos, double z_max,
              const PipelineOptions& o)
      : c_(c), eos_(eos), z_max_(z_max), o_(o), dir_(checkpoint_dir(o)), case_toml_(config::to_toml(c)),
        times_(particle_times(c)), start_(std::chrono::steady_clock::now()) {
    if (std::isfinite(o.stop_at)) stop_at_ = units::scale_of(c).to_particle(o.stop_at, units::time);
    if (o.resume && fs::exists(dir_ / "manifest.json")) {
      resume();
    } else {
      if (o.resume) log::info("{}: no checkpoint in {}; starting from the beginning", c.info.name, dir_.string());
      if (!o.resume && fs::exists(dir_)) {
        log::warn("{}: replacing the checkpoint in {} (use --resume to continue it instead)", c.info.name,
                  dir_.string());
        remove_checkpoint(o);
      }
      const auto params = particle_params<D>(c);
      sim_ = std::make_unique<particles::Simulation<D>>(params, initial_state<D>(c, params));
    }
    events_start_ = sim_->stats().events;
    open_trajectory();
  }

  ParticleResult run() {
    if (phase_ == "equilibration") {
      advance(times_.equilibration, "equilibration");
      start_averaging();
    }
    advance(times_.end, "averaging");
    if (h5md_) h5md_->close();
    if (o_.time_series) particles::write_time_series_csv<D>(o_.output_dir / "timeseries.csv", sim_->time_series());
    return result();
  }

 private:
  const config::Case& c_;
  const std::vector<std::unique_ptr<continuum::Closure>>& eos_;
  double z_max_;
  const PipelineOptions& o_;
  fs::path dir_;
  std::string case_toml_;
  ParticleTimes times_;
  std::chrono::steady_clock::time_point start_;
  double stop_at_ = std::numeric_limits<double>::quiet_NaN();
  std::unique_ptr<particles::Simulation<D>> sim_;
  std::vector<std::unique_ptr<coarsegrain::CoarseGrainer<D>>> cg_;
  std::unique_ptr<particles::H5mdWriter<D>> h5md_;
  std::string phase_ = "equilibration";
  Manifest last_;  // the checkpoint on disk (generation 0: none yet)
  bool resumed_ = false;
  std::uint64_t events_at_averaging_ = 0, events_start_ = 0;
  double earlier_wall_ = 0.0;

  double wall_seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  double case_time() const { return units::scale_of(c_).to_case(sim_->time(), units::time); }

  void resume() {
    last_ = read_manifest(dir_);
    if (last_.case_toml != case_toml_)
      throw InputError("checkpoint " + dir_.string() + " belongs to a different case than '" + c_.info.name +
                       "' as resolved now (" + first_difference(last_.case_toml, case_toml_) +
                       "); use the same case and settings, or run without --resume to start afresh");
    sim_ = std::make_unique<particles::Simulation<D>>(dir_ / last_.engine);
    phase_ = last_.phase;
    events_at_averaging_ = last_.events_at_averaging;
    earlier_wall_ = last_.wall_seconds;
    if (phase_ == "averaging") {
      if (last_.coarse_grainers.size() != eos_.size())
        throw InputError("checkpoint " + dir_.string() + " has " + std::to_string(last_.coarse_grainers.size()) +
                         " coarse-grainers, this run needs " + std::to_string(eos_.size()));
      for (std::size_t k = 0; k < eos_.size(); ++k) {
        cg_.push_back(std::make_unique<coarsegrain::CoarseGrainer<D>>(coarsegrain::CoarseGrainer<D>::load_state(
            dir_ / last_.coarse_grainers[k], coarsegrain_options(c_, z_max_, eos_[k].get()))));
        sim_->add_observer(cg_.back().get());
      }
    } else if (phase_ != "equilibration") {
      throw InputError("checkpoint " + dir_.string() + " has an unknown phase '" + phase_ + "'");
    }
    resumed_ = true;
    log::info("{}: resuming {} at t = {:.6g} from {}", c_.info.name, phase_, case_time(), dir_.string());
  }

  void open_trajectory() {
    if (!o_.trajectory || !(c_.run.trajectory_interval > 0)) return;
    particles::H5mdOptions h;
    // A resumed run writes the rest of the trajectory into a file of its own (the writer closes
    // and renames its file when a run stops; it does not append to an existing one).
    h.path = o_.output_dir /
             (resumed_ ? fmt::format("trajectory-from-t{:.6g}.h5", case_time()) : std::string("trajectory.h5"));
    h.case_text = case_toml_;
    h.every = std::max(1, static_cast<int>(std::lround(c_.run.trajectory_interval / c_.run.sample_interval)));
    h5md_ = std::make_unique<particles::H5mdWriter<D>>(h, sim_->box(), sim_->size());
    sim_->add_observer(h5md_.get());
  }

  void start_averaging() {
    for (const auto& e : eos_) {
      cg_.push_back(std::make_unique<coarsegrain::CoarseGrainer<D>>(coarsegrain_options(c_, z_max_, e.get())));
      sim_->add_observer(cg_.back().get());
    }
    events_at_averaging_ = sim_->stats().events;
    phase_ = "averaging";
  }

  void save_checkpoint() {
    fs::create_directories(dir_);
    Manifest m;
    m.generation = last_.generation + 1;
    m.phase = phase_;
    m.case_toml = case_toml_;
    m.engine = fmt::format("engine-{}.h5", m.generation);
    sim_->save_checkpoint(dir_ / m.engine);
    for (std::size_t k = 0; k < cg_.size(); ++k) {
      m.coarse_grainers.push_back(fmt::format("cg-{}-{}.h5", m.generation, k));
      cg_[k]->save_state(dir_ / m.coarse_grainers.back());
    }
    m.events_at_averaging = events_at_averaging_;
    m.wall_seconds = earlier_wall_ + wall_seconds();
    m.time = sim_->time();
    write_manifest(dir_, m);
    if (last_.generation > 0) {  // obsolete once the manifest names the new generation
      std::error_code ec;
      fs::remove(dir_ / last_.engine, ec);
      for (const auto& f : last_.coarse_grainers) fs::remove(dir_ / f, ec);
    }
    last_ = m;
    log::debug("{}: checkpoint {} at t = {:.6g}", c_.info.name, m.generation, case_time());
  }

  [[noreturn]] void stop(const std::string& why, const std::string& label) {
    sim_->set_progress(nullptr);
    save_checkpoint();
    if (h5md_) h5md_->close();
    throw Error(fmt::format("{} at t = {:.6g} during {}; no output was written. The state is saved in {}: "
                            "run the same command with --resume to continue",
                            why, case_time(), label, dir_.string()));
  }

  /// Runs the engine to t_end (particle units) with periodic checkpoints, Ctrl-C and stop_at.
  void advance(double t_end, const std::string& what) {
    const std::string label = c_.info.name + " " + what;
    std::unique_ptr<Progress> progress;
    if (o_.progress && Progress::terminal_wanted()) {
      progress = std::make_unique<Progress>(label, t_end);
      sim_->set_progress(progress.get());
    }
    detail::run_in_chunks(
        *sim_, t_end, stop_at_, c_.run.checkpoint_interval, [&](const char* why) { stop(why, label); },
        [&] { save_checkpoint(); });
    sim_->set_progress(nullptr);
    if (progress) progress->finish();
  }

  ParticleResult result() {
    ParticleResult r;
    const auto& st = sim_->stats();
    r.run.equilibration = c_.run.equilibration;
    r.run.duration = c_.run.duration;
    r.run.events = st.events - events_at_averaging_;
    r.wall_seconds_this_process = wall_seconds();
    r.run.wall_seconds = earlier_wall_ + r.wall_seconds_this_process;
    r.run.samples = static_cast<std::size_t>(cg_.front()->samples());
    r.run.numerical_repairs = st.overlapped_pairs + st.receding_pairs + st.receding_walls + st.wall_speed_floor;
    r.total_events = st.events;
    r.pair_collisions = st.pair_collisions;
    r.wall_collisions = st.wall_collisions;
    r.events_this_process = st.events - events_start_;
    r.resumed = resumed_;
    const Provenance prov = provenance_for(c_, o_, "particles");
    for (auto& g : cg_) {
      auto f = units::to_case_units(g->result(prov), units::scale_of(c_));
      f.metadata["events"] = static_cast<std::int64_t>(r.run.events);
      f.metadata["pair_collisions"] = static_cast<std::int64_t>(st.pair_collisions);
      f.metadata["wall_collisions"] = static_cast<std::int64_t>(st.wall_collisions);
      f.metadata["numerical_repairs"] = static_cast<std::int64_t>(r.run.numerical_repairs);
      f.metadata["n_particles"] = c_.system.n_particles;
      if (resumed_) f.metadata["resumed"] = std::int64_t{1};
      r.per_closure.push_back(std::move(f));
    }
    return r;
  }
};

}  // namespace

double grid_height(const config::Case& c, const continuum::SteadySolution& sol) {
  if (c.coarsegrain.z_max > 0) return c.coarsegrain.z_max;
  const double N = sol.sigma_faces.back();
  const double z = sol.z_of_sigma(1e-5 * N);
  const double bin = c.coarsegrain.bin_width;
  return (std::ceil(z / bin) + 2.0) * bin;
}

double grid_height(const config::Case& c) {
  if (c.coarsegrain.z_max > 0) return c.coarsegrain.z_max;
  return grid_height(c, continuum::solve_steady(steady_params(c, c.continuum.closures.front())));
}

void write_run_json(const config::Case& c, const PipelineOptions& o, const ParticleResult& r,
                    const std::vector<std::string>& files) {
  const Provenance p = provenance_for(c, o, "particles");
  nlohmann::json j;
  j["provenance"] = {{"source", p.source},   {"program", p.program},           {"version", p.version},
                     {"git_commit", p.git_commit}, {"created", p.created},   {"seed", p.seed},
                     {"command_line", p.command_line}, {"case_name", p.case_name}, {"case_toml", p.case_toml}};
  j["run"] = {{"equilibration", r.run.equilibration},
              {"duration", r.run.duration},
              {"events", r.total_events},
              {"events_averaging", r.run.events},
              {"samples", r.run.samples},
              {"pair_collisions", r.pair_collisions},
              {"wall_collisions", r.wall_collisions},
              {"numerical_repairs", r.run.numerical_repairs},
              {"wall_seconds", r.run.wall_seconds},
              {"events_per_second", r.wall_seconds_this_process > 0
                                        ? static_cast<double>(r.events_this_process) / r.wall_seconds_this_process
                                        : 0.0},
              {"resumed", r.resumed}};
  j["files"] = files;
  write_text_atomically(o.output_dir / "run.json", j.dump(2) + "\n");
}

fs::path checkpoint_dir(const PipelineOptions& o) { return o.output_dir / "checkpoint"; }

void remove_checkpoint(const PipelineOptions& o) {
  std::error_code ec;
  fs::remove_all(checkpoint_dir(o), ec);
  if (ec) log::warn("could not remove the checkpoint {}: {}", checkpoint_dir(o).string(), ec.message());
}

ParticleResult simulate_particles(const config::Case& c, const std::vector<std::unique_ptr<continuum::Closure>>& eos,
                                  double z_max, const PipelineOptions& o) {
  if (eos.empty()) throw Error("simulate_particles: at least one equation of state is needed");
  if (c.system.dimension == 2) return ParticleRun<2>(c, eos, z_max, o).run();
  return ParticleRun<3>(c, eos, z_max, o).run();
}

Report run_case(const config::Case& c, const PipelineOptions& o) {
  ensure_writable_directory(o.output_dir);
  const OutputLock lock(o.output_dir);  // held until every file is written
  install_interrupt_handler();

  // Continuum first: it is cheap, fixes the grid height, and fails fast on a bad closure choice.
  std::vector<continuum::SteadySolution> solutions;
  std::vector<std::unique_ptr<continuum::Closure>> eos;
  for (const auto& name : c.continuum.closures) {
    log::info("{}: solving the continuum model with closure '{}'", c.info.name, name);
    solutions.push_back(continuum::solve_steady(steady_params(c, name)));
    eos.push_back(continuum::make_closure(name, closure_params(c)));
  }
  const double z_max = grid_height(c, solutions.front());
  log::debug("{}: coarse-graining grid [0, {}] in bins of {}", c.info.name, z_max, c.coarsegrain.bin_width);

  log::info("{}: simulating {} particles for {} + {} time units", c.info.name, c.system.n_particles,
            c.run.equilibration, c.run.duration);
  ParticleResult pr = simulate_particles(c, eos, z_max, o);

  Report report;
  report.case_name = c.info.name;
  report.provenance = provenance_for(c, o, "comparison");
  report.run = pr.run;
  report.regions = region_rule(c);
  report.checked = o.check;
  report.basis = c.check.basis;
  const Tolerances tol = o.check ? tolerances(c) : Tolerances{};

  // The result's files replace the previous result's together, or not at all (a full disk).
  OutputTransaction result(o.output_dir);
  const fs::path particle_file = o.output_dir / "particles.h5";
  fields::write(pr.per_closure.front(), particle_file.string());
  report.particle_file = particle_file.filename().string();

  std::vector<fields::FieldSet> continuum_sets;
  for (std::size_t k = 0; k < solutions.size(); ++k) {
    fields::FieldSet cf = solutions[k].fields(pr.per_closure[k].grid);
    cf.provenance = provenance_for(c, o, "continuum");
    const fs::path file = o.output_dir / ("continuum-" + c.continuum.closures[k] + ".h5");
    fields::write(cf, file.string());
    ClosureComparison cc =
        compare_closure(pr.per_closure[k], cf, c.continuum.closures[k], report.regions, tol);
    cc.continuum_file = file.filename().string();
    report.closures.push_back(std::move(cc));
    continuum_sets.push_back(std::move(cf));
  }

  write_text_atomically(o.output_dir / "report.json", to_json(report));
  write_text_atomically(o.output_dir / "report.md", to_markdown(report));
  if (plotting_available()) {
    std::vector<NamedFieldSet> named;
    for (std::size_t k = 0; k < continuum_sets.size(); ++k)
      named.push_back({c.continuum.closures[k], &continuum_sets[k]});
    write_plots(o.output_dir, plot_title(c), pr.per_closure.front(), named);
  } else {
    log::warn("gnuplot with pngcairo/svg not found: plots skipped (scripts/install-deps.sh installs it)");
  }
  result.commit();
  remove_checkpoint(o);
  return report;
}

}  // namespace gw::compare
