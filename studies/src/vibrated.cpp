#include "gw/studies/vibrated.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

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
#include "gw/runs/run.hpp"
#include "convection_window.hpp"

namespace gw::studies {
namespace fs = std::filesystem;
namespace lfo = analysis::lfo;
using lfo::estimate_lfo;
using lfo::LfoEstimate;
namespace units = compare::units;

std::string to_string(MemberFields f) { return f == MemberFields::z ? "z" : "xz"; }

MemberFields member_fields_from_string(const std::string& s, const std::string& what) {
  if (s == "z") return MemberFields::z;
  if (s == "xz") return MemberFields::xz;
  throw InputError(fmt::format("{} = \"{}\": expected \"z\" (column profiles) or \"xz\" (wide-box maps)", what, s));
}

// ---- Member runs ------------------------------------------------------------------------------

namespace {

/// The coarse-grainer takes every 7th z_cm sample (every 0.35 T): 7 and the 20 samples per period
/// are coprime, so its samples cycle through all 20 drive phases evenly, at 1/7 of the cost of
/// coarse-graining every sample. Collisions are all forwarded (the coarse-grainer sums them over
/// its own sampling intervals). Stateless (the sample index is round(t / dt)), so checkpoints
/// need nothing more.
constexpr long long kCoarseGrainStride = 7;

coarsegrain::Options member_cg_options(const config::Case& c, MemberFields f) {
  coarsegrain::Options o = compare::coarsegrain_options(c, c.coarsegrain.z_max);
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

/// A vibrated member: equilibration, then averaging with one coarse-grainer (every 7th sample),
/// driven by a runs::Run whose checkpoint part "cg" is the coarse-grainer. A member always resumes
/// its own checkpoint (a study rerun continues where it stopped).
template <int D>
class VibratedRun {
 public:
  VibratedRun(const config::Case& c, const fs::path& out, const VibratedRunOptions& o)
      : c_(c), out_(out), o_(o), times_(compare::particle_times(c)), u_(units::scale_of(c)),
        run_(run_options(c, out, o), [&] {
          auto p = compare::particle_params<D>(c);
          // z_cm at fixed drive phases: the first sample at run.sample_phase (default phase 0, t = 0),
          // then every sample interval.
          p.sample_phase = c.run.sample_phase >= 0 ? p.sample_phase : 0.0;
          p.first_sample = 0.0;
          return std::make_unique<particles::Simulation<D>>(p, compare::initial_state<D>(c, p));
        }) {
    if (run_.stage().empty()) run_.set_stage("equilibration");
    if (run_.stage() == "averaging") {
      const auto file = run_.saved_part("cg");
      if (!file) throw InputError("checkpoint " + (out / "checkpoint").string() + " has no coarse-grainer");
      std::unique_ptr<ConvectionWindows<D>> windows;
      if (const auto wo = window_options()) {
        const auto wfile = run_.saved_part("cw");
        if (!wfile)
          throw InputError("checkpoint " + (out / "checkpoint").string() + " has no convection windows");
        windows = std::make_unique<ConvectionWindows<D>>(ConvectionWindows<D>::load_state(*wfile, *wo));
      }
      attach(std::make_unique<coarsegrain::CoarseGrainer<D>>(
                 coarsegrain::CoarseGrainer<D>::load_state(*file, member_cg_options(c_, o_.fields))),
             std::move(windows));
    }
  }

  void run() {
    if (run_.stage() == "equilibration") {
      run_.advance(times_.equilibration, "equilibration");
      const auto wo = window_options();
      attach(std::make_unique<coarsegrain::CoarseGrainer<D>>(member_cg_options(c_, o_.fields)),
             wo ? std::make_unique<ConvectionWindows<D>>(*wo) : nullptr);
      run_.set_stage("averaging");
    }
    run_.advance(times_.end, "averaging");
    finish();
  }

 private:
  const config::Case& c_;
  fs::path out_;
  const VibratedRunOptions& o_;
  compare::ParticleTimes times_;
  units::Scale u_;
  runs::Run<D> run_;
  std::unique_ptr<coarsegrain::CoarseGrainer<D>> cg_;
  EveryKthSample<D> every_;
  std::unique_ptr<ConvectionWindows<D>> windows_;  // check.convection_window > 0, x-z members only

  static runs::Options run_options(const config::Case& c, const fs::path& out, const VibratedRunOptions& o) {
    runs::Options r = compare::run_options(c, out / "checkpoint", true, o.stop_at);
    r.key += "# fields " + to_string(o.fields);
    r.resume_hint = "run the same scaling command again to continue";
    return r;
  }

  /// The windows see every sample (C of a window of a few periods needs them all) on the
  /// coarse-grainer's cells.
  std::optional<typename ConvectionWindows<D>::Options> window_options() const {
    if (o_.fields != MemberFields::xz || !(c_.check.convection_window > 0)) return std::nullopt;
    const auto cg = member_cg_options(c_, o_.fields);
    typename ConvectionWindows<D>::Options w;
    w.samples_per_window =
        std::max<std::int64_t>(1, std::llround(c_.check.convection_window / c_.run.sample_interval));
    w.bin = cg.bin;
    w.z_min = cg.z_min;
    w.z_max = cg.z_max;
    w.min_packing = c_.check.min_packing;
    return w;
  }

  void attach(std::unique_ptr<coarsegrain::CoarseGrainer<D>> cg, std::unique_ptr<ConvectionWindows<D>> windows) {
    cg_ = std::move(cg);
    every_.target = cg_.get();
    every_.dt = run_.engine().params().sample_interval;
    run_.engine().add_observer(&every_);
    run_.add_part({"cg", [g = cg_.get()](const fs::path& p) { g->save_state(p); }});
    windows_ = std::move(windows);
    if (windows_) {
      run_.engine().add_observer(windows_.get());
      run_.add_part({"cw", [w = windows_.get()](const fs::path& p) { w->save_state(p); }});
    }
  }

  void finish() {
    Provenance prov = make_provenance("particles", "scaling");
    prov.case_name = c_.info.name;
    prov.case_toml = config::to_toml(c_);
    prov.seed = c_.run.seed;
    auto f = units::to_case_units(cg_->result(prov), u_);
    f.metadata["events"] = static_cast<std::int64_t>(run_.engine().stats().events);
    f.metadata["n_particles"] = c_.system.n_particles;
    f.metadata["member_fields"] = to_string(o_.fields);
    fields::write(f, (out_ / "fields.h5").string());

    // z_cm every 0.05 T (particle units) -> a0, w0 with block errors; lfo.h5 for the spectrum.
    lfo::Series z;
    z.dt = run_.engine().params().sample_interval;
    const auto& ts = run_.engine().time_series();
    if (!ts.empty()) z.t0 = ts.front().time;
    for (const auto& row : ts) z.value.push_back(row.centre_of_mass[D - 1]);
    const double wd = run_.engine().params().drive.frequency;
    const LfoEstimate e = estimate_lfo(z, times_.equilibration, wd, o_.lfo_blocks);
    if (e.w0_not_measured.empty()) {  // the spectrum has a search range to show
      lfo::AnalysisOptions ao;
      ao.t_transient = times_.equilibration;
      ao.peak.omega_drive = wd;
      ao.spectrum.segment_length = e.samples / o_.lfo_blocks;
      lfo::write_hdf5(out_ / "lfo.h5", lfo::analyse({z}, ao), &prov);
    } else {
      log::warn("{}: w0 not measured: {}", c_.info.name, e.w0_not_measured);
    }

    const double L = u_.to_case(1.0, units::length), W = u_.to_case(1.0, units::Dimensions{0, 0, -1});
    const double cpu = run_.cpu_seconds();
    nlohmann::json j;
    j["units"] = "case (reference) units: a0 in d_ref, w0 in sqrt(g/d_ref); particle units in *_particle";
    j["a0"] = e.a0 * L;
    j["a0_error"] = e.a0_error * L;
    j["w0"] = e.w0 * W;
    j["w0_error"] = e.w0_error * W;
    j["I0"] = e.I0;
    j["w0_resolved"] = e.w0_resolved;
    if (!e.w0_not_measured.empty()) j["w0_not_measured"] = e.w0_not_measured;  // w0, w0_error, I0 are null
    j["a0_whole"] = e.a0_whole * L;
    j["drift_z"] = e.drift_z;
    j["stationary"] = e.stationary;
    j["a0_particle"] = e.a0;
    j["w0_particle"] = e.w0;
    j["lfo_blocks"] = e.blocks;
    j["lfo_samples"] = e.samples;
    j["drive_frequency"] = c_.drive.frequency;
    j["strength"] = c_.drive.strength;
    j["n_particles"] = c_.system.n_particles;
    j["events"] = run_.engine().stats().events;
    j["pair_collisions"] = run_.engine().stats().pair_collisions;
    j["floor_repairs"] = run_.engine().stats().floor_repairs;
    j["cpu_seconds"] = cpu;
    j["wall_seconds"] = run_.wall_seconds();
    j["events_per_cpu_second"] = cpu > 0 ? static_cast<double>(run_.engine().stats().events) / cpu : 0.0;
    j["fields"] = to_string(o_.fields);
    if (windows_) {
      const WindowedC w = windows_->result();
      const double V = u_.to_case(1.0, units::velocity);
      const std::int64_t K = windows_->options().samples_per_window;
      j["convection_window"] = {{"window", c_.check.convection_window},
                                {"samples_per_window", K},
                                {"windows", w.windows},
                                {"skipped", w.skipped},
                                {"C", std::isfinite(w.C) ? nlohmann::json(w.C * V) : nlohmann::json()},
                                {"C_error", std::isfinite(w.error) ? nlohmann::json(w.error * V) : nlohmann::json()},
                                {"series", "convection_windows.json"}};
      // The windows' C in order: whether rolls come and go (transient convection near the onset).
      const nlohmann::json series = {{"window", static_cast<double>(K) * c_.run.sample_interval},
                                     {"t0", c_.run.equilibration},
                                     {"units", "C in sqrt(g d_ref); window k spans t0 + [k, k + 1) window"},
                                     {"C", series_json(windows_->series(), V)}};
      write_text_atomically(out_ / "convection_windows.json", series.dump() + "\n");
    }
    write_text_atomically(out_ / "member.json", j.dump(2) + "\n");
    run_.finish();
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
  if (const double w = c.check.convection_window; w > 0) {
    if (options.fields != MemberFields::xz)
      throw InputError(fmt::format("case '{}': key 'check.convection_window' = {}: windows of C need x-z maps "
                                   "(a wide box), not z profiles",
                                   c.info.name, w));
    if (w < c.run.sample_interval || 2.0 * w > c.run.duration)
      throw InputError(fmt::format("case '{}': key 'check.convection_window' = {}: must lie between "
                                   "run.sample_interval = {} and half of run.duration = {}",
                                   c.info.name, w, c.run.sample_interval, c.run.duration));
  }
  fs::create_directories(output_dir);
  const OutputLock lock(output_dir);
  install_interrupt_handler();
  if (c.system.dimension == 2) {
    VibratedRun<2>(c, output_dir, options).run();
  } else {
    VibratedRun<3>(c, output_dir, options).run();
  }
}

}  // namespace gw::studies
