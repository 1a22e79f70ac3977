#include "gw/compare/vibrated.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "chunked_run.hpp"
#include "gw/analysis/lfo.hpp"
#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/progress.hpp"
#include "gw/compare/setup.hpp"
#include "gw/compare/units.hpp"
#include "gw/particles/simulation.hpp"

namespace gw::compare::study {
namespace fs = std::filesystem;
namespace lfo = analysis::lfo;
using lfo::estimate_lfo;
using lfo::LfoEstimate;

std::string to_string(MemberFields f) { return f == MemberFields::z ? "z" : "xz"; }

MemberFields member_fields_from_string(const std::string& s, const std::string& what) {
  if (s == "z") return MemberFields::z;
  if (s == "xz") return MemberFields::xz;
  throw InputError(fmt::format("{} = \"{}\": expected \"z\" (column profiles) or \"xz\" (wide-box maps)", what, s));
}

// ---- Member runs ------------------------------------------------------------------------------

namespace {

constexpr int kCheckpointFormat = 1;

/// The coarse-grainer takes every 7th z_cm sample (every 0.35 T): 7 and the 20 samples per period
/// are coprime, so its samples cycle through all 20 drive phases evenly, at 1/7 of the cost of
/// coarse-graining every sample. Collisions are all forwarded (the coarse-grainer sums them over
/// its own sampling intervals). Stateless (the sample index is round(t / dt)), so checkpoints
/// need nothing more.
constexpr long long kCoarseGrainStride = 7;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

coarsegrain::Options member_cg_options(const config::Case& c, MemberFields f) {
  coarsegrain::Options o = coarsegrain_options(c, c.coarsegrain.z_max, nullptr);
  if (f == MemberFields::xz) o.coordinates = coarsegrain::Coordinates::XZ;  // x range: the box
  // coarsegrain.blocks counts samples at run.sample_interval; the coarse-grainer sees every k-th.
  if (o.block_length > 0) o.block_length = std::max<std::int64_t>(1, o.block_length / kCoarseGrainStride);
  return o;
}


template <int D>
struct EveryKthSample final : particles::Observer<D> {
  coarsegrain::CoarseGrainer<D>* target = nullptr;
  double dt = 1.0;
  void on_sample(const particles::Snapshot<D>& s) override {
    if (std::llround(s.time / dt) % kCoarseGrainStride == 0) target->on_sample(s);
  }
  void on_collision(const particles::CollisionRecord<D>& c) override { target->on_collision(c); }
  bool wants_collisions() const override { return true; }
};

/// A vibrated member: engine + coarse-grainer + checkpoints (<output>/checkpoint: engine-<g>.h5,
/// cg-<g>.h5, manifest.json written last as the commit point; the older generation is removed).
template <int D>
class VibratedRun {
 public:
  VibratedRun(const config::Case& c, const fs::path& out, const VibratedRunOptions& o)
      : c_(c), out_(out), o_(o), dir_(out / "checkpoint"), key_(config::to_toml(c) + "# fields " + to_string(o.fields)),
        times_(particle_times(c)), u_(units::scale_of(c)) {
    if (std::isfinite(o.stop_at)) stop_at_ = u_.to_particle(o.stop_at, units::time);
    if (fs::exists(dir_ / "manifest.json") && resume()) return;
    auto p = particle_params<D>(c);
    // z_cm at fixed drive phases: the first sample at run.sample_phase (default phase 0, t = 0),
    // then every sample interval.
    p.sample_phase = c.run.sample_phase >= 0 ? p.sample_phase : 0.0;
    p.first_sample = 0.0;
    sim_ = std::make_unique<particles::Simulation<D>>(p, initial_state<D>(c, p));
  }

  void run() {
    if (!cg_) {
      advance(times_.equilibration);
      cg_ = std::make_unique<coarsegrain::CoarseGrainer<D>>(member_cg_options(c_, o_.fields));
      attach();
    }
    advance(times_.end);
    finish();
  }

 private:
  const config::Case& c_;
  fs::path out_;
  const VibratedRunOptions& o_;
  fs::path dir_;
  std::string key_;
  ParticleTimes times_;
  units::Scale u_;
  double stop_at_ = std::numeric_limits<double>::quiet_NaN();
  std::unique_ptr<particles::Simulation<D>> sim_;
  std::unique_ptr<coarsegrain::CoarseGrainer<D>> cg_;
  EveryKthSample<D> every_;
  int generation_ = 0;
  double earlier_cpu_ = 0.0, earlier_wall_ = 0.0;
  double cpu0_ = cpu_seconds();
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();

  void attach() {
    every_.target = cg_.get();
    every_.dt = sim_->params().sample_interval;
    sim_->add_observer(&every_);
  }

  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }

  bool resume() {
    std::ifstream in(dir_ / "manifest.json");
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || j.value("format", 0) != kCheckpointFormat || j.value("key", std::string()) != key_) {
      log::warn("{}: checkpoint in {} belongs to another case or format; starting afresh", c_.info.name,
                dir_.string());
      std::error_code ec;
      fs::remove_all(dir_, ec);
      return false;
    }
    generation_ = j.at("generation").get<int>();
    sim_ = std::make_unique<particles::Simulation<D>>(dir_ / j.at("engine").get<std::string>());
    const std::string cg = j.at("coarse_grainer").get<std::string>();
    if (!cg.empty()) {
      cg_ = std::make_unique<coarsegrain::CoarseGrainer<D>>(
          coarsegrain::CoarseGrainer<D>::load_state(dir_ / cg, member_cg_options(c_, o_.fields)));
      attach();
    }
    earlier_cpu_ = j.at("cpu_seconds").get<double>();
    earlier_wall_ = j.at("wall_seconds").get<double>();
    log::info("{}: resuming at t = {:.6g} from {}", c_.info.name, u_.to_case(sim_->time(), units::time),
              dir_.string());
    return true;
  }

  void save_checkpoint() {
    fs::create_directories(dir_);
    const int g = generation_ + 1;
    const std::string engine = fmt::format("engine-{}.h5", g);
    const std::string cg = cg_ ? fmt::format("cg-{}.h5", g) : std::string();
    sim_->save_checkpoint(dir_ / engine);
    if (cg_) cg_->save_state(dir_ / cg);
    nlohmann::json j;
    j["format"] = kCheckpointFormat;
    j["key"] = key_;
    j["generation"] = g;
    j["engine"] = engine;
    j["coarse_grainer"] = cg;
    j["cpu_seconds"] = earlier_cpu_ + cpu_seconds() - cpu0_;
    j["wall_seconds"] = earlier_wall_ + wall();
    write_text_atomically(dir_ / "manifest.json", j.dump(2) + "\n");
    std::error_code ec;
    fs::remove(dir_ / fmt::format("engine-{}.h5", generation_), ec);
    fs::remove(dir_ / fmt::format("cg-{}.h5", generation_), ec);
    generation_ = g;
  }

  [[noreturn]] void stop(const std::string& why) {
    save_checkpoint();
    throw Error(fmt::format("{}: {} at t = {:.6g}; state saved in {}, rerun to resume", c_.info.name, why,
                            u_.to_case(sim_->time(), units::time), dir_.string()));
  }

  void advance(double t_end) {
    detail::run_in_chunks(
        *sim_, t_end, stop_at_, c_.run.checkpoint_interval, [&](const char* why) { stop(why); },
        [&] { save_checkpoint(); });
  }

  void finish() {
    Provenance prov = make_provenance("particles", "scaling");
    prov.case_name = c_.info.name;
    prov.case_toml = config::to_toml(c_);
    prov.seed = c_.run.seed;
    auto f = units::to_case_units(cg_->result(prov), u_);
    f.metadata["events"] = static_cast<std::int64_t>(sim_->stats().events);
    f.metadata["n_particles"] = c_.system.n_particles;
    f.metadata["member_fields"] = to_string(o_.fields);
    fields::write(f, (out_ / "fields.h5").string());

    // z_cm every 0.05 T (particle units) -> a0, w0 with block errors; lfo.h5 for the spectrum.
    lfo::Series z;
    z.dt = sim_->params().sample_interval;
    const auto& ts = sim_->time_series();
    if (!ts.empty()) z.t0 = ts.front().time;
    for (const auto& row : ts) z.value.push_back(row.centre_of_mass[D - 1]);
    const double wd = sim_->params().drive.frequency;
    const LfoEstimate e = estimate_lfo(z, times_.equilibration, wd, o_.lfo_blocks);
    lfo::AnalysisOptions ao;
    ao.t_transient = times_.equilibration;
    ao.peak.omega_drive = wd;
    ao.spectrum.segment_length = e.samples / o_.lfo_blocks;
    const auto analysis = lfo::analyse({z}, ao);
    lfo::write_hdf5(out_ / "lfo.h5", analysis, &prov);

    const double L = u_.to_case(1.0, units::length), W = u_.to_case(1.0, units::Dimensions{0, 0, -1});
    const double cpu = earlier_cpu_ + cpu_seconds() - cpu0_;
    nlohmann::json j;
    j["units"] = "case (reference) units: a0 in d_ref, w0 in sqrt(g/d_ref); particle units in *_particle";
    j["a0"] = e.a0 * L;
    j["a0_error"] = e.a0_error * L;
    j["w0"] = e.w0 * W;
    j["w0_error"] = e.w0_error * W;
    j["I0"] = e.I0;
    j["w0_resolved"] = e.w0_resolved;
    j["a0_particle"] = e.a0;
    j["w0_particle"] = e.w0;
    j["lfo_blocks"] = e.blocks;
    j["lfo_samples"] = e.samples;
    j["drive_frequency"] = c_.drive.frequency;
    j["strength"] = c_.drive.strength;
    j["n_particles"] = c_.system.n_particles;
    j["events"] = sim_->stats().events;
    j["pair_collisions"] = sim_->stats().pair_collisions;
    j["floor_repairs"] = sim_->stats().floor_repairs;
    j["cpu_seconds"] = cpu;
    j["wall_seconds"] = earlier_wall_ + wall();
    j["events_per_cpu_second"] = cpu > 0 ? static_cast<double>(sim_->stats().events) / cpu : 0.0;
    j["fields"] = to_string(o_.fields);
    write_text_atomically(out_ / "member.json", j.dump(2) + "\n");
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
};

}  // namespace

void run_vibrated_member(const config::Case& c, const fs::path& output_dir, const VibratedRunOptions& options) {
  if (c.drive.type != config::DriveType::vibration)
    throw InputError(fmt::format("case '{}': drive.type = \"{}\": not a vibrated member", c.info.name,
                                 config::to_string(c.drive.type)));
  if (!(c.coarsegrain.z_max > 0))
    throw InputError(fmt::format("case '{}': coarsegrain.z_max must be set (> 0) for a vibrated study member",
                                 c.info.name));
  // estimate_lfo needs >= 16 samples per block: refuse before the run, not after it.
  const double samples = c.run.duration / c.run.sample_interval;
  if (samples < 16.0 * static_cast<double>(options.lfo_blocks))
    throw InputError(fmt::format("case '{}': key 'run.duration' = {}: {} z_cm samples (every run.sample_interval = "
                                 "{}) are fewer than 16 per block for the {} LFO error blocks",
                                 c.info.name, c.run.duration, std::floor(samples), c.run.sample_interval,
                                 options.lfo_blocks));
  fs::create_directories(output_dir);
  const OutputLock lock(output_dir);
  install_interrupt_handler();
  if (c.system.dimension == 2) {
    VibratedRun<2>(c, output_dir, options).run();
  } else {
    VibratedRun<3>(c, output_dir, options).run();
  }
}

}  // namespace gw::compare::study
