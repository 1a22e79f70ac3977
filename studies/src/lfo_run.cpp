#include "gw/studies/lfo_run.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <cmath>
#include <memory>
#include <optional>
#include <numbers>
#include <sstream>
#include <utility>
#include <variant>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/progress.hpp"
#include "gw/common/provenance.hpp"
#include "gw/compare/plot.hpp"
#include "gw/compare/setup.hpp"
#include "gw/compare/units.hpp"
#include "gw/continuum/dynamic_run.hpp"
#include "gw/continuum/history.hpp"
#include "gw/continuum/models.hpp"
#include "gw/fields/hdf5.hpp"
#include "gw/particles/simulation.hpp"
#include "gw/runs/members.hpp"
#include "gw/runs/run.hpp"
#include "gw/studies/dynamic_checkpoint.hpp"

namespace gw::studies {
namespace fs = std::filesystem;
namespace lfo = analysis::lfo;
namespace units = compare::units;

void require_vibrated(const config::Case& c) {
  if (c.drive.type != config::DriveType::vibration)
    throw InputError(fmt::format("case '{}': drive.type = \"{}\", but the LFO analysis needs a vibrated bed "
                                 "(drive.type = \"vibration\", e.g. --case column-lfo)",
                                 c.info.name, config::to_string(c.drive.type)));
}

namespace {

// Profile bins of half a diameter resolve the gas-solid interface of the model (sec. 2.3); the range
// must hold the whole column around z_cm, whose solid part is ~F / packing high and whose gas part
// is a few F: +-(40 d + 4 F) keeps the outside fraction negligible for F up to ~30.
constexpr double kProfileBinWidth = 0.5;

template <int D>
double base_area(const particles::SystemParams<D>& p) {
  double a = 1.0;
  for (int k = 0; k + 1 < D; ++k) a *= p.hi[k] - p.lo[k];
  return a;
}

// Accumulates the centred profile from every sample after the transient.
template <int D>
struct ProfileObserver : particles::Observer<D> {
  double t_from = 0.0;
  lfo::CentredProfile* profile = nullptr;
  std::vector<double> heights;
  void on_sample(const particles::Snapshot<D>& s) override {
    if (s.time < t_from) return;
    heights.clear();
    for (const auto& x : s.position) heights.push_back(x[D - 1]);
    profile->add(heights, s.box.floor_z);
  }
};

void write_profile(hid_t parent, const char* name, const lfo::CentredProfile& profile) {
  namespace h5 = fields::h5;
  const auto st = profile.state();
  const auto p = h5::create_group(parent, name);
  h5::write_dataset(p.get(), "counts", st.counts, {st.counts.size()});
  h5::write_attribute(p.get(), "snapshots", static_cast<std::uint64_t>(st.snapshots));
  h5::write_attribute(p.get(), "particles", st.particles);
  h5::write_attribute(p.get(), "outside", st.outside);
  h5::write_attribute(p.get(), "sum_height", st.sum_height);
}

void read_profile(hid_t parent, const char* name, const std::string& where, lfo::CentredProfile& profile) {
  namespace h5 = fields::h5;
  const auto p = h5::open_group(parent, name, where);
  const std::string at = where + ":/" + name;
  lfo::CentredProfile::State st;
  st.counts = h5::read_doubles(p.get(), "counts", at);
  st.snapshots = h5::read_uint64_attribute(p.get(), "snapshots", at);
  st.particles = std::get<double>(h5::read_metadata_attribute(p.get(), "particles", at));
  st.outside = std::get<double>(h5::read_metadata_attribute(p.get(), "outside", at));
  st.sum_height = std::get<double>(h5::read_metadata_attribute(p.get(), "sum_height", at));
  profile.restore(st);
}

/// Adds one run's profile to the ensemble's. Every run accumulates a profile of its own and the
/// ensemble adds them in run order, so the sums (sum_height is not an integer count) are the same
/// bit for bit whether the runs ran one after another or as separate members.
void add_profile(lfo::CentredProfile& total, const lfo::CentredProfile& run) {
  auto t = total.state();
  const auto r = run.state();
  if (r.counts.size() != t.counts.size()) throw Error("lfo: profiles of runs with different bins");
  for (std::size_t i = 0; i < t.counts.size(); ++i) t.counts[i] += r.counts[i];
  t.snapshots += r.snapshots;
  t.particles += r.particles;
  t.outside += r.outside;
  t.sum_height += r.sum_height;
  total.restore(t);
}

// The ensemble's checkpoint part (and an LFO member's result): the finished runs' z_cm series and
// costs, their profile ("profile") and, in a checkpoint, the profile of the run in progress
// ("current"; its series is in the engine's own checkpoint).
void save_ensemble(const fs::path& path, const LfoEnsemble& e, const lfo::CentredProfile& profile,
                   const lfo::CentredProfile* current = nullptr) {
  namespace h5 = fields::h5;
  fields::h5::write_file_atomically(path.string(), [&](hid_t file) {
    const auto runs = h5::create_group(file, "runs");
    for (std::size_t r = 0; r < e.runs.size(); ++r) {
      const auto g = h5::create_group(runs.get(), std::to_string(r));
      h5::write_dataset(g.get(), "z_cm", e.runs[r].value, {e.runs[r].value.size()});
      h5::write_attribute(g.get(), "dt", e.runs[r].dt);
      h5::write_attribute(g.get(), "t0", e.runs[r].t0);
      h5::write_attribute(g.get(), "seed", e.seeds[r]);
    }
    h5::write_attribute(file, "events", e.events);
    h5::write_attribute(file, "floor_repairs", e.floor_repairs);
    h5::write_attribute(file, "wall_seconds", e.wall_seconds);
    write_profile(file, "profile", profile);
    if (current) write_profile(file, "current", *current);
  });
}

void load_ensemble(const fs::path& path, std::size_t finished, LfoEnsemble& e, lfo::CentredProfile& profile,
                   lfo::CentredProfile* current = nullptr) {
  namespace h5 = fields::h5;
  const std::string where = path.string();
  try {
    const auto file = h5::open_file_readonly(where);
    const auto runs = h5::open_group(file.get(), "runs", where);
    if (h5::child_names(runs.get()).size() != finished)
      throw InputError(fmt::format("{}: {} finished runs stored, the manifest says {}", where,
                                   h5::child_names(runs.get()).size(), finished));
    for (std::size_t r = 0; r < finished; ++r) {
      const auto g = h5::open_group(runs.get(), std::to_string(r), where);
      const std::string at = where + ":/runs/" + std::to_string(r);
      lfo::Series z;
      z.value = h5::read_doubles(g.get(), "z_cm", at);
      z.dt = std::get<double>(h5::read_metadata_attribute(g.get(), "dt", at));
      z.t0 = std::get<double>(h5::read_metadata_attribute(g.get(), "t0", at));
      e.runs.push_back(std::move(z));
      e.seeds.push_back(h5::read_uint64_attribute(g.get(), "seed", at));
    }
    e.events = h5::read_uint64_attribute(file.get(), "events", where);
    e.floor_repairs = h5::read_uint64_attribute(file.get(), "floor_repairs", where);
    e.wall_seconds = std::get<double>(h5::read_metadata_attribute(file.get(), "wall_seconds", where));
    read_profile(file.get(), "profile", where, profile);
    if (current) read_profile(file.get(), "current", where, *current);
  } catch (const std::bad_variant_access&) {
    throw InputError(where + ": an attribute of the LFO ensemble state has the wrong type");
  }
}

template <int D>
lfo::CentredProfile make_profile(const config::Case& c) {
  const auto p = compare::particle_params<D>(c);
  const double F = static_cast<double>(c.system.n_particles) / base_area(p);
  return lfo::CentredProfile(kProfileBinWidth, 40.0 + 4.0 * F, base_area(p));
}

void finish_ensemble(LfoEnsemble& e, const lfo::CentredProfile& profile);

template <int D>
std::unique_ptr<particles::Simulation<D>> make_member(const config::Case& c, std::size_t r, double sample_interval) {
  config::Case cr = c;
  cr.run.seed = c.run.seed + r;
  auto p = compare::particle_params<D>(cr);
  // z_cm at fixed drive phases: the first sample at run.sample_phase (default phase 0, t = 0),
  // then every 0.05 T.
  p.sample_interval = sample_interval;
  p.sample_phase = c.run.sample_phase >= 0 ? p.sample_phase : 0.0;
  p.first_sample = 0.0;
  return std::make_unique<particles::Simulation<D>>(p, compare::initial_state<D>(cr, p));
}

/// The runs one after another in one runs::Run: its stage "run <r>" names the run in progress, so
/// a resumed ensemble continues that run and keeps the finished ones.
/// An ensemble without runs: the drive's frequency and period, the sample interval, the transient.
template <int D>
LfoEnsemble empty_ensemble(const config::Case& c) {
  LfoEnsemble e;
  const auto p0 = compare::particle_params<D>(c);
  e.t_transient = compare::particle_times(c).equilibration;
  e.omega_drive = p0.drive.frequency;
  e.period = 2 * std::numbers::pi / p0.drive.frequency;
  e.sample_interval = kLfoSampleFraction * e.period;
  return e;
}

/// `member_file`: an LFO member (one run) writes its series, costs and profile there before the
/// ensemble is finished.
template <int D>
LfoEnsemble run_ensemble(const config::Case& c, const LfoRunOptions& opt, const fs::path* member_file = nullptr) {
  LfoEnsemble e = empty_ensemble<D>(c);
  const auto times = compare::particle_times(c);
  lfo::CentredProfile profile = make_profile<D>(c), current = make_profile<D>(c);

  runs::Options ro = compare::run_options(c, opt.checkpoint_dir, opt.resume, opt.stop_at);
  ro.key += fmt::format("# runs {}\n# profile per run\n", opt.runs);
  ro.progress = opt.progress;
  runs::Run<D> run(ro, [&] { return make_member<D>(c, 0, e.sample_interval); });

  std::size_t first = 0;
  if (run.resumed()) {
    const std::string& stage = run.stage();
    if (stage.rfind("run ", 0) != 0 || !(std::istringstream(stage.substr(4)) >> first) || first >= opt.runs)
      throw InputError("checkpoint " + opt.checkpoint_dir.string() + " has an unknown stage '" + stage + "'");
    const auto file = run.saved_part("ensemble");
    if (!file) throw InputError("checkpoint " + opt.checkpoint_dir.string() + " has no ensemble state");
    load_ensemble(*file, first, e, profile, &current);
  }
  run.add_part({"ensemble", [&](const fs::path& path) { save_ensemble(path, e, profile, &current); }});

  for (std::size_t r = first; r < opt.runs; ++r) {
    if (r > first) {
      run.replace_engine(make_member<D>(c, r, e.sample_interval));
      current = make_profile<D>(c);
    }
    run.set_stage(fmt::format("run {}", r));
    auto& sim = run.engine();
    ProfileObserver<D> obs;
    obs.t_from = times.equilibration;
    obs.profile = &current;
    sim.add_observer(&obs);
    run.advance(times.end, fmt::format("run {}/{}", r + 1, opt.runs));
    lfo::Series z;
    z.dt = e.sample_interval;
    if (!sim.time_series().empty()) z.t0 = sim.time_series().front().time;
    for (const auto& row : sim.time_series()) z.value.push_back(row.centre_of_mass[D - 1]);
    e.runs.push_back(std::move(z));
    e.seeds.push_back(c.run.seed + r);
    e.events += sim.stats().events;
    e.floor_repairs += sim.stats().floor_repairs;
    add_profile(profile, current);
  }
  e.wall_seconds = run.wall_seconds();
  if (member_file) save_ensemble(*member_file, e, profile);
  finish_ensemble(e, profile);
  return e;
}

/// The ensemble's series cut to one length and its profile and model options taken from the
/// summed profile: the same for runs made in one process and for merged members.
void finish_ensemble(LfoEnsemble& e, const lfo::CentredProfile& profile) {
  // Same parameters and end time give the same sample count; guard against a last sample that
  // falls on either side of the end by round-off, since the spectrum needs equal lengths.
  std::size_t n = e.runs.front().value.size();
  for (const auto& s : e.runs) n = std::min(n, s.value.size());
  for (auto& s : e.runs) s.value.resize(n);
  e.profile = profile.profile();
  e.model = profile.model_options();
  e.profile_outside_fraction = profile.outside_fraction();
}

}  // namespace

LfoEnsemble run_lfo_ensemble(const config::Case& c, const LfoRunOptions& opt) {
  require_vibrated(c);
  if (opt.runs < 1) throw InputError("--runs must be at least 1");
  return c.system.dimension == 2 ? run_ensemble<2>(c, opt) : run_ensemble<3>(c, opt);
}

// ---- The runs as member processes (under mpirun) ---------------------------------------------------

namespace {

struct LfoMember {
  std::string label;  // seed-<s>
  config::Case resolved;
  fs::path case_file, output_dir;
};

fs::path lfo_member_file(const fs::path& member_dir) { return member_dir / "lfo-run.h5"; }

bool lfo_member_done(const LfoMember& m) {
  std::ifstream in(m.output_dir / "done");
  if (!in || !fs::exists(lfo_member_file(m.output_dir))) return false;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str() == config::to_toml(m.resolved);
}

std::vector<LfoMember> lfo_members(const config::Case& c, std::size_t runs, const fs::path& dir) {
  std::vector<LfoMember> out;
  for (std::size_t r = 0; r < runs; ++r) {
    LfoMember m;
    config::Case cr = c;
    cr.run.seed = c.run.seed + r;  // run r of the ensemble: the same engine as make_member(c, r)
    m.resolved = config::parse_case(config::to_toml(cr), c.info.name + ".toml");
    m.label = fmt::format("seed-{}", cr.run.seed);
    m.case_file = dir / "cases" / (m.label + ".toml");
    m.output_dir = dir / "runs" / m.label;
    out.push_back(std::move(m));
  }
  return out;
}

/// The members' results added in run order, exactly as run_ensemble adds its runs.
template <int D>
LfoEnsemble merge_lfo_members(const config::Case& c, const std::vector<LfoMember>& members) {
  LfoEnsemble e = empty_ensemble<D>(c);
  lfo::CentredProfile profile = make_profile<D>(c);
  for (const auto& m : members) {
    LfoEnsemble one;
    lfo::CentredProfile run_profile = make_profile<D>(c);
    load_ensemble(lfo_member_file(m.output_dir), 1, one, run_profile);
    e.runs.push_back(std::move(one.runs.front()));
    e.seeds.push_back(one.seeds.front());
    e.events += one.events;
    e.floor_repairs += one.floor_repairs;
    e.wall_seconds += one.wall_seconds;
    add_profile(profile, run_profile);
  }
  finish_ensemble(e, profile);
  return e;
}

LfoEnsemble run_lfo_members(const config::Case& c, const fs::path& dir, const LfoRunOptions& opt) {
  require_vibrated(c);
  if (opt.runs < 1) throw InputError("--runs must be at least 1");
  const auto members = lfo_members(c, opt.runs, dir);
  fs::create_directories(dir / "cases");
  std::vector<runs::MemberJob> jobs;
  for (const auto& m : members) {
    write_text_atomically(m.case_file, config::to_toml(m.resolved));
    if (lfo_member_done(m)) {
      log::info("lfo: {} already complete, skipped ({})", m.label, m.output_dir.string());
      continue;
    }
    runs::MemberJob job;
    job.label = m.label;
    job.argv = opt.member_command;
    job.argv.insert(job.argv.end(), {"--member", m.case_file.string(), "--member-output", m.output_dir.string()});
    if (!std::isnan(opt.stop_at)) job.argv.insert(job.argv.end(), {"--stop-at", fmt::format("{:.17g}", opt.stop_at)});
    job.log = m.output_dir / "log.txt";
    job.complete = [&m] { return lfo_member_done(m); };
    jobs.push_back(std::move(job));
  }
  runs::MemberRunOptions ro;
  ro.program = "lfo";
  ro.progress = opt.progress;
  runs::run_member_jobs(jobs, ro);
  return c.system.dimension == 2 ? merge_lfo_members<2>(c, members) : merge_lfo_members<3>(c, members);
}

}  // namespace

void run_lfo_member(const fs::path& case_file, const fs::path& output_dir, double stop_at) {
  const config::Case c = config::load_case_file(case_file);
  require_vibrated(c);
  ensure_writable_directory(output_dir);
  const OutputLock lock(output_dir);
  install_interrupt_handler();
  LfoRunOptions o;
  o.runs = 1;
  o.checkpoint_dir = output_dir / "checkpoint";
  o.resume = true;  // an interrupted member continues from its checkpoint (same case only)
  o.stop_at = stop_at;
  const fs::path file = lfo_member_file(output_dir);
  if (c.system.dimension == 2) {
    run_ensemble<2>(c, o, &file);
  } else {
    run_ensemble<3>(c, o, &file);
  }
  runs::remove_checkpoint(o.checkpoint_dir);
  write_text_atomically(output_dir / "done", config::to_toml(c));  // last: the outputs are complete
}

continuum::DynamicParams continuum_floor_params(const config::Case& c, const std::string& closure,
                                                const LfoContinuumOptions& o) {
  require_vibrated(c);
  continuum::DynamicParams p = compare::dynamic_params(c, closure, o.cells, o.resolved, o.rtol);
  p.t_max = std::max(c.run.equilibration + c.run.duration, 1.0);
  return p;
}

void check_lfo_continuum(const config::Case& c, const LfoContinuumOptions& o) {
  if (!o.enabled) return;
  const std::string closure = o.closure.empty() ? c.continuum.closures.front() : o.closure;
  const continuum::DynamicParams p = continuum_floor_params(c, closure, o);
  continuum::ClosureParams cp;
  cp.dimension = p.dimension;
  cp.diameter = p.diameter;
  cp.mass = p.mass;
  cp.restitution = p.restitution;
  cp.prandtl = p.prandtl;
  (void)continuum::make_closure(closure, cp);
}

LfoContinuum run_lfo_continuum(const config::Case& c, const LfoContinuumOptions& o, std::size_t segment_length,
                               const LfoContinuumCheckpoint& cp) {
  require_vibrated(c);
  LfoContinuum r;
  r.closure = o.closure.empty() ? c.continuum.closures.front() : o.closure;
  r.params = continuum_floor_params(c, r.closure, o);
  // z_cm every 0.05 T from t = 0, at the particles' drive phases (phase 0 at t = 0).
  const double T = r.params.floor.period(), dt = kLfoSampleFraction * T;
  const double t_end = c.run.equilibration + c.run.duration;
  const auto n = static_cast<std::size_t>(std::floor(t_end / dt * (1.0 + 1e-12)));
  std::vector<double> times;
  for (std::size_t k = 1; k <= n; ++k) times.push_back(static_cast<double>(k) * dt);
  log::info("{}: continuum ({}, {} cells, moving floor{}): {} periods", c.info.name, r.closure, o.cells,
            o.resolved ? ", resolved" : "", t_end / T);
  const auto t0 = std::chrono::steady_clock::now();

  // The series and the energies of every sample: a series-only history, which is also what the
  // checkpoint keeps beside the CVODE unknowns.
  const std::string label = c.info.name + " continuum";
  const std::string key = config::to_toml(c) + fmt::format("\n# lfo --continuum\nclosure = \"{}\"\ncells = {}\n"
                                                          "rtol = {:.17g}\nresolved = {}\n",
                                                          r.closure, o.cells, o.rtol, o.resolved);
  std::optional<DynamicCheckpoint> checkpoint;
  if (!cp.dir.empty()) checkpoint.emplace(cp.dir, label, key);
  continuum::DynamicState saved;
  continuum::DynamicHistory history = continuum::DynamicHistory::series_only();
  double restarts = 0;
  std::unique_ptr<continuum::DynamicRun> run;
  if (checkpoint && checkpoint->resume(cp.resume, saved, history)) {
    if (history.has_profiles() || history.frames() == 0)
      throw InputError("checkpoint " + cp.dir.string() + " holds no z_cm series of lfo --continuum");
    run = std::make_unique<continuum::DynamicRun>(r.params, saved);
    restarts = checkpoint->value("restarts") + 1;
  } else {
    run = std::make_unique<continuum::DynamicRun>(r.params);
    history.add(run->frame());
  }

  // A checkpoint falls due on time, on Ctrl-C or at stop_at, and is written at the next restart
  // of the integration when the run has them (see LfoContinuumCheckpoint).
  const bool stop_ahead = std::isfinite(cp.stop_at) && run->time() < cp.stop_at;  // as the particle runs'
  auto last_save = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  bool stopping = false, stopped_at = false;
  const auto keep_going = [&](double t, std::int64_t) {
    if (!checkpoint) return !interrupted();
    if (stop_ahead && t >= cp.stop_at) stopped_at = stopping = true;
    if (interrupted()) stopping = true;
    const bool due = stopping || (c.run.checkpoint_interval > 0 && since(last_save) >= c.run.checkpoint_interval);
    if (!due || (run->restarts_at_kinks() && !run->at_restart())) return true;
    checkpoint->save(run->state(), history, restarts, since(last_save));
    last_save = std::chrono::steady_clock::now();
    return !stopping;
  };
  const bool done = run->advance(
      times.empty() ? 0.0 : times.back(), times, [&](const continuum::DynamicFrame& f) { history.add(f); },
      keep_going);
  if (!done) {
    if (!checkpoint)
      throw Error(fmt::format("{}: the continuum run was interrupted at t = {:.6g} (it keeps no checkpoint)",
                              c.info.name, run->time()));
    throw Error(fmt::format("{}: interrupted at t = {:.6g}{}; checkpoint in {}; run the same command with --resume to "
                            "continue",
                            label, run->time(), stopped_at ? " (--stop-at)" : "", cp.dir.string()));
  }
  r.steps = run->steps();
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const continuum::HistoryRow& row : history.rows()) r.series.value.push_back(row.centre_of_mass);
  r.series.t0 = 0.0;
  r.series.dt = dt;
  const continuum::HistoryRow& first = history.rows().front();
  const continuum::HistoryRow& last = history.rows().back();
  r.heat_in = last.wall_heat_in - first.wall_heat_in;
  r.budget_residual = (last.total_energy - first.total_energy) - r.heat_in + (last.dissipated - first.dissipated);

  lfo::AnalysisOptions ao;
  ao.t_transient = c.run.equilibration;
  ao.peak.omega_drive = r.params.floor.frequency;
  const std::size_t analysed = lfo::discard_transient(r.series, ao.t_transient).value.size();
  ao.spectrum.segment_length = segment_length >= analysed ? 0 : segment_length;
  r.analysis = lfo::analyse({r.series}, ao);
  return r;
}

lfo::AnalysisOptions lfo_analysis_options(const LfoEnsemble& e, std::size_t segment_length) {
  lfo::AnalysisOptions o;
  o.t_transient = e.t_transient;
  o.peak.omega_drive = e.omega_drive;
  o.model = e.model;
  std::size_t analysed = 0;
  if (!e.runs.empty()) analysed = lfo::discard_transient(e.runs.front(), e.t_transient).value.size();
  o.spectrum.segment_length = segment_length >= analysed ? 0 : segment_length;
  return o;
}

lfo::Analysis analyse_ensemble(const LfoEnsemble& e, std::size_t segment_length) {
  return lfo::analyse(e.runs, lfo_analysis_options(e, segment_length), &e.profile);
}

namespace {

std::string spectrum_table(const lfo::Spectrum& s) {
  std::ostringstream o;
  o << "# omega psd psd_error\n";
  for (std::size_t k = 1; k < s.omega.size(); ++k)  // DC is removed with the mean: no log value
    o << fmt::format("{:.10g} {:.10g} {:.10g}\n", s.omega[k], s.psd[k], s.psd_error[k]);
  return o.str();
}

std::string series_table(const std::vector<lfo::Series>& runs, const lfo::Series* continuum = nullptr) {
  std::ostringstream o;
  o << "# t z_cm(run 0) z_cm(run 1) ..." << (continuum ? " z_cm(continuum)" : "") << "\n";
  const std::size_t n = runs.empty() ? 0 : runs.front().value.size();
  for (std::size_t i = 0; i < n; ++i) {
    o << fmt::format("{:.10g}", runs.front().time(i));
    for (const auto& r : runs) o << fmt::format(" {:.10g}", r.value[i]);
    if (continuum) o << (i < continuum->value.size() ? fmt::format(" {:.10g}", continuum->value[i]) : std::string(" NaN"));
    o << '\n';
  }
  return o.str();
}

// The plot commands of the two images (run_gnuplot adds the terminal and output lines).
std::string spectrum_script(const std::string& title, const lfo::Analysis& a, double omega_drive,
                            const lfo::Analysis* continuum = nullptr) {
  std::ostringstream s;
  s << "set title '" << title << " - power spectrum of z_cm (" << a.runs << " runs x " << a.segments
    << " segments)'\nset xlabel 'omega (angular frequency, sqrt(g/d))'\n"
    << "set ylabel 'psd of z_cm [d^2 (d/g)^1/2 / rad]'\n";
  s << "set logscale y\nset format y '%.0e'\nset key top right\n";
  // Logarithmic omega too: the LFO peak sits a few bins above DC, far below the drive line.
  s << fmt::format("set logscale x\nset xrange [{:.10g}:{:.10g}]\n", a.spectrum.domega, 2.5 * omega_drive);
  s << fmt::format("set arrow 1 from {0:.10g}, graph 0 to {0:.10g}, graph 1 nohead lc 'red' dt 2\n", omega_drive);
  s << fmt::format("set label 1 'omega_f = {0:.4g}' at {0:.10g}, graph 0.95 left offset 0.5,0 tc 'red'\n",
                   omega_drive);
  s << fmt::format("set arrow 2 from {0:.10g}, graph 0 to {0:.10g}, graph 1 nohead lc 'blue' dt 2\n", a.omega0);
  s << fmt::format("set label 2 'omega_0 = {0:.4g}' at {0:.10g}, graph 0.88 left offset 0.5,0 tc 'blue'\n",
                   a.omega0);
  if (continuum) {
    s << fmt::format("set arrow 3 from {0:.10g}, graph 0 to {0:.10g}, graph 1 nohead lc 'dark-green' dt 3\n",
                     continuum->omega0);
    s << fmt::format("set label 3 'continuum omega_0 = {0:.4g}' at {0:.10g}, graph 0.81 left offset 0.5,0 tc "
                     "'dark-green'\n",
                     continuum->omega0);
  }
  s << "plot 'spectrum.dat' using 1:(($2 > 0) ? $2 : NaN) with lines lc 'black' title '" << (continuum ? "particles" : "psd")
    << "'";
  if (continuum)
    s << ", 'spectrum-continuum.dat' using 1:(($2 > 0) ? $2 : NaN) with lines lc 'dark-green' title 'continuum'";
  s << "\n";
  return s.str();
}

std::string series_script(const std::string& title, std::size_t runs, bool continuum = false) {
  std::ostringstream s;
  s << "set title '" << title << " - centre of mass after the transient'\nset xlabel 't / sqrt(d/g)'\n"
    << "set ylabel 'z_cm / d'\nset key top right\nplot ";
  for (std::size_t r = 0; r < runs; ++r)
    s << (r ? ", " : "") << fmt::format("'zcm.dat' using 1:{} with lines title 'run {}'", r + 2, r);
  if (continuum) s << fmt::format(", 'zcm.dat' using 1:{} with lines lc 'dark-green' title 'continuum'", runs + 2);
  s << "\n";
  return s.str();
}

}  // namespace

std::vector<fs::path> write_lfo_plots(const fs::path& dir, const std::string& title, const lfo::Analysis& a,
                                      double omega_drive, const lfo::Analysis* continuum) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  write_text_atomically(work / "spectrum.dat", spectrum_table(a.spectrum));
  if (continuum) write_text_atomically(work / "spectrum-continuum.dat", spectrum_table(continuum->spectrum));
  const lfo::Series* cz = continuum && !continuum->series.empty() ? &continuum->series.front() : nullptr;
  write_text_atomically(work / "zcm.dat", series_table(a.series, cz));
  std::vector<fs::path> images =
      compare::run_gnuplot(dir, "spectrum", "1200,800", spectrum_script(title, a, omega_drive, continuum));
  for (auto& image : compare::run_gnuplot(dir, "zcm", "1200,800", series_script(title, a.series.size(), cz != nullptr)))
    images.push_back(std::move(image));
  return images;
}

LfoResult run_lfo(const config::Case& c, const fs::path& dir, LfoRunOptions options, std::size_t segment_length,
                  const std::string& command_line) {
  options.checkpoint_dir = dir / "checkpoint";
  check_lfo_continuum(c, options.continuum);
  LfoResult r;
  r.ensemble = options.member_command.empty() ? run_lfo_ensemble(c, options) : run_lfo_members(c, dir, options);
  const LfoEnsemble& e = r.ensemble;
  r.analysis = analyse_ensemble(e, segment_length);
  const LfoContinuumCheckpoint continuum_checkpoint{dir / "checkpoint-continuum", options.resume, options.stop_at};
  if (options.continuum.enabled)
    r.continuum = run_lfo_continuum(c, options.continuum, segment_length, continuum_checkpoint);
  if (e.profile_outside_fraction > 1e-3)
    log::warn("{}: {:.2g} of the particles fell outside the centred profile", c.info.name,
              e.profile_outside_fraction);
  if (!r.analysis.peak.local_maximum)
    log::warn("{}: the spectrum maximum sits on the edge of the search range (run longer?)", c.info.name);

  auto prov = make_provenance("particles", "lfo");
  prov.case_name = c.info.name;
  prov.case_toml = config::to_toml(c);
  prov.seed = c.run.seed;
  prov.command_line = command_line;
  // lfo.h5 and the plots replace an earlier result together or not at all.
  OutputTransaction result(dir);
  lfo::write_hdf5(dir / "lfo.h5", r.analysis, &prov);
  if (r.continuum) {
    auto cprov = prov;
    cprov.program = "lfo --continuum";
    lfo::write_hdf5(dir / "lfo-continuum.h5", r.continuum->analysis, &cprov);
  }
  r.plots = "no plots (gnuplot with pngcairo and svg not found)";
  if (compare::plotting_available()) {
    write_lfo_plots(dir, c.info.name, r.analysis, e.omega_drive, r.continuum ? &r.continuum->analysis : nullptr);
    r.plots = "spectrum.{png,svg}, zcm.{png,svg}";
  } else {
    log::warn("{}: {}", c.info.name, r.plots);
  }
  result.commit();
  runs::remove_checkpoint(options.checkpoint_dir);
  if (r.continuum) runs::remove_checkpoint(continuum_checkpoint.dir);
  return r;
}

std::string lfo_summary(const config::Case& c, const LfoResult& r, const fs::path& dir) {
  const LfoEnsemble& e = r.ensemble;
  const lfo::Analysis& a = r.analysis;
  const double T = e.period;
  const double analysed_periods = static_cast<double>(a.series.front().value.size()) * e.sample_interval / T;
  std::string s = fmt::format("{}: {} run(s) x {:.4g} T analysed (T = {:.4g}, z_cm every {:.3g} T), {} x {} "
                              "samples per segment, {:.3g} events, {} floor repairs, wall time {:.3g} s\n",
                              c.info.name, a.runs, analysed_periods, T, kLfoSampleFraction, a.segments,
                              a.spectrum.segment_length, static_cast<double>(e.events), e.floor_repairs,
                              e.wall_seconds);
  // The error of A0 is the spread over runs: one run has none (A0_error is 0 then, not a measurement).
  const std::string a0_error = a.runs > 1 ? fmt::format("{:.2g}", a.A0_error) : std::string("n/a (one run)");
  s += fmt::format("{}: w0 = {:.5g} (drive {:.5g}, w0/wf = {:.4g}), I0 = {:.4g}, A0 = {:.4g} +- {}\n", c.info.name,
                   a.omega0, e.omega_drive, a.omega0 / e.omega_drive, a.I0, a.A0, a0_error);
  for (std::size_t k = 0; k < a.stationarity.size(); ++k) {
    const auto& st = a.stationarity[k];
    s += fmt::format("{}: z_cm of run {}: tau_int = {:.3g} samples; the halves of its {} blocks differ by {:+.2f} "
                     "standard errors{}\n",
                     c.info.name, k, st.tau_int, st.blocks, st.drift_z,
                     st.stationary ? "" : " -- NOT STATIONARY: the bed was still settling, A0 includes the drift");
  }
  if (a.model)
    s += fmt::format("{}: models: (2.23) sqrt(g rho_g / m_s) = {:.5g}, (2.25) sqrt(gamma g / h_g) = {:.5g} "
                     "(rho_g = {:.4g}, m_s = {:.4g}, h_g = {:.4g})\n",
                     c.info.name, a.model->omega_continuum, a.model->omega_thermo, a.model->rho_g, a.model->m_s,
                     a.model->h_g);
  if (r.continuum) {
    const LfoContinuum& k = *r.continuum;
    const lfo::Analysis& ca = k.analysis;
    s += fmt::format("{}: continuum ({}, {} cells, {} floor{}, rtol {:.2g}): w0 = {:.5g} (w0/wf = {:.4g}{}), I0 = {:.4g}, "
                     "A0 = {:.4g}; {} steps, {:.3g} s, energy budget residual {:.3g} of heat input {:.6g}\n",
                     c.info.name, k.closure, k.params.cells, c.drive.shape, k.params.floor_resolved ? " resolved" : "",
                     k.params.rtol, ca.omega0, ca.omega0 / k.params.floor.frequency,
                     ca.peak.local_maximum ? "" : ", edge of the search range", ca.I0, ca.A0, k.steps, k.wall_seconds,
                     k.budget_residual, k.heat_in);
    s += fmt::format("{}: particles vs continuum: w0 {:.5g} vs {:.5g}, I0 {:.4g} vs {:.4g}, A0 {:.4g} vs {:.4g}\n",
                     c.info.name, a.omega0, ca.omega0, a.I0, ca.I0, a.A0, ca.A0);
  }
  s += fmt::format("{}: wrote lfo.h5{}, {} -> {}\n", c.info.name, r.continuum ? ", lfo-continuum.h5" : "", r.plots,
                   dir.string());
  return s;
}

}  // namespace gw::studies
