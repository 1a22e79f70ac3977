#include "gw/compare/vibrated.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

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

namespace gw::compare::study {
namespace fs = std::filesystem;
namespace lfo = analysis::lfo;

std::string to_string(MemberFields f) { return f == MemberFields::z ? "z" : "xz"; }

MemberFields member_fields_from_string(const std::string& s, const std::string& what) {
  if (s == "z") return MemberFields::z;
  if (s == "xz") return MemberFields::xz;
  throw InputError(fmt::format("{} = \"{}\": expected \"z\" (column profiles) or \"xz\" (wide-box maps)", what, s));
}

// ---- LFO amplitude and frequency -----------------------------------------------------------------

namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

/// Standard error of the mean of independent values (sample standard deviation / sqrt(n)).
double standard_error(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  const double n = static_cast<double>(v.size());
  return std::sqrt(s / (n - 1.0) / n);
}

double peak_of(const lfo::Series& s, std::size_t segment, double omega_drive) {
  lfo::SpectrumOptions so;
  so.segment_length = segment >= s.value.size() ? 0 : segment;
  const auto spec = lfo::power_spectrum({s}, so);
  lfo::PeakOptions po;
  po.omega_drive = omega_drive;
  return lfo::find_lfo_peak(spec, po).omega;
}

}  // namespace

LfoEstimate estimate_lfo(const lfo::Series& z, double t_transient, double omega_drive, std::size_t blocks) {
  const lfo::Series a = lfo::discard_transient(z, t_transient);
  if (blocks < 2) throw InputError("estimate_lfo: at least 2 blocks are needed for an error");
  const std::size_t len = a.value.size() / blocks;
  if (len < 16)
    throw InputError(fmt::format("estimate_lfo: {} samples after the transient give blocks of {} samples "
                                 "(need >= 16): run longer",
                                 a.value.size(), len));
  LfoEstimate e;
  e.blocks = blocks;
  e.samples = a.value.size();
  e.a0 = lfo::standard_deviation(a.value);
  {
    lfo::SpectrumOptions so;
    so.segment_length = len;  // Welch, one block per segment
    const auto spec = lfo::power_spectrum({a}, so);
    lfo::PeakOptions po;
    po.omega_drive = omega_drive;
    const auto peak = lfo::find_lfo_peak(spec, po);
    e.w0 = peak.omega;
    e.w0_resolved = peak.local_maximum;
    e.I0 = lfo::relative_intensity(spec, peak, po).I0;
  }
  std::vector<double> a0s, w0s;
  for (std::size_t b = 0; b < blocks; ++b) {
    lfo::Series s;
    s.dt = a.dt;
    s.t0 = a.time(b * len);
    s.value.assign(a.value.begin() + static_cast<std::ptrdiff_t>(b * len),
                   a.value.begin() + static_cast<std::ptrdiff_t>((b + 1) * len));
    a0s.push_back(lfo::standard_deviation(s.value));
    w0s.push_back(peak_of(s, 0, omega_drive));
  }
  e.a0_error = standard_error(a0s);
  e.w0_error = standard_error(w0s);
  return e;
}

// ---- Weighted power-law fit -----------------------------------------------------------------------

WeightedPowerLaw fit_power_law_weighted(const std::vector<double>& x, const std::vector<double>& y,
                                        const std::vector<double>& ye) {
  const std::size_t n = x.size();
  if (n < 2 || y.size() != n || ye.size() != n)
    throw Error("fit_power_law_weighted: need at least two (x, y, y_error) triples");
  double sw = 0, swx = 0, swy = 0;
  std::vector<double> lx(n), ly(n), w(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(x[i] > 0) || !(y[i] > 0) || !(ye[i] > 0))
      throw Error("fit_power_law_weighted: x, y and y_error must be positive");
    lx[i] = std::log(x[i]);
    ly[i] = std::log(y[i]);
    const double sl = ye[i] / y[i];  // error of log y
    w[i] = 1.0 / (sl * sl);
    sw += w[i];
    swx += w[i] * lx[i];
    swy += w[i] * ly[i];
  }
  const double mx = swx / sw, my = swy / sw;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += w[i] * (lx[i] - mx) * (lx[i] - mx);
    sxy += w[i] * (lx[i] - mx) * (ly[i] - my);
  }
  if (!(sxx > 0)) throw Error("fit_power_law_weighted: all x are equal");
  WeightedPowerLaw f;
  f.points = n;
  f.exponent = sxy / sxx;
  f.prefactor = std::exp(my - f.exponent * mx);
  f.exponent_error = std::sqrt(1.0 / sxx);
  if (n > 2) {
    double chi2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = ly[i] - (my + f.exponent * (lx[i] - mx));
      chi2 += w[i] * r * r;
    }
    f.chi2_per_dof = chi2 / static_cast<double>(n - 2);
  }
  f.scaled_error = f.exponent_error * (std::isfinite(f.chi2_per_dof) ? std::sqrt(std::max(1.0, f.chi2_per_dof)) : 1.0);
  return f;
}

// ---- Convection intensity -----------------------------------------------------------------------

ConvectionIntensity convection_intensity(const fields::FieldSet& xz, double min_packing) {
  if (xz.grid.dimension() != 2) throw Error("convection_intensity: needs an x-z map (2D grid)");
  const auto& vz = xz.at(fields::names::velocity_z);
  const auto& phi = xz.at(fields::names::packing_fraction);
  const std::size_t nx = xz.grid.nx(), nz = xz.grid.nz();
  const auto zc = xz.grid.z_centres();
  const auto xc = xz.grid.x_centres();
  ConvectionIntensity best;
  bool any = false;
  for (std::size_t iz = 0; iz < nz; ++iz) {
    bool ok = true;
    std::size_t hi = 0, lo = 0;
    for (std::size_t ix = 0; ix < nx && ok; ++ix) {
      const std::size_t k = iz * nx + ix;
      ok = std::isfinite(phi.value[k]) && phi.value[k] >= min_packing && std::isfinite(vz.value[k]);
      if (!ok) break;
      if (vz.value[k] > vz.value[iz * nx + hi]) hi = ix;
      if (vz.value[k] < vz.value[iz * nx + lo]) lo = ix;
    }
    if (!ok) continue;
    ++best.rows_used;
    const double c = 0.5 * (vz.value[iz * nx + hi] - vz.value[iz * nx + lo]);
    if (!any || c > best.C) {
      any = true;
      best.C = c;
      best.z = zc[iz];
      best.x_up = xc[hi];
      best.x_down = xc[lo];
      const double eh = vz.error.empty() ? 0.0 : vz.error[iz * nx + hi];
      const double el = vz.error.empty() ? 0.0 : vz.error[iz * nx + lo];
      best.error = 0.5 * std::sqrt(eh * eh + el * el);
    }
  }
  if (!any)
    throw Error(fmt::format("convection_intensity: no row has packing fraction >= {} in every cell", min_packing));
  return best;
}

Onset critical_strength(const std::vector<double>& S, const std::vector<double>& C, const std::vector<double>& Ce,
                        double threshold) {
  const std::size_t n = S.size();
  if (n < 2 || C.size() != n || Ce.size() != n) throw Error("critical_strength: need at least two (S, C, error) triples");
  for (std::size_t i = 1; i < n; ++i)
    if (!(S[i] > S[i - 1])) throw Error("critical_strength: S must be strictly increasing");
  Onset o;
  o.threshold = std::isfinite(threshold)
                    ? threshold
                    : 0.5 * (*std::min_element(C.begin(), C.end()) + *std::max_element(C.begin(), C.end()));
  for (std::size_t i = 1; i < n; ++i) {
    const double ca = C[i - 1], cb = C[i];
    if (!(ca < o.threshold && cb >= o.threshold)) continue;
    const double dS = S[i] - S[i - 1], dC = cb - ca;
    o.S_star = S[i - 1] + (o.threshold - ca) * dS / dC;
    // dS*/dC_a = dS (C_th - C_b) / dC^2, dS*/dC_b = -dS (C_th - C_a) / dC^2.
    const double ga = dS * (o.threshold - cb) / (dC * dC), gb = -dS * (o.threshold - ca) / (dC * dC);
    o.error = std::sqrt(ga * ga * Ce[i - 1] * Ce[i - 1] + gb * gb * Ce[i] * Ce[i]);
    o.found = true;
    break;
  }
  return o;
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
  coarsegrain::Options o = coarsegrain_options(c, c.coarsegrain.z_max);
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
      : c_(c), out_(out), o_(o), times_(particle_times(c)), u_(units::scale_of(c)),
        run_(run_options(c, out, o), [&] {
          auto p = particle_params<D>(c);
          // z_cm at fixed drive phases: the first sample at run.sample_phase (default phase 0, t = 0),
          // then every sample interval.
          p.sample_phase = c.run.sample_phase >= 0 ? p.sample_phase : 0.0;
          p.first_sample = 0.0;
          return std::make_unique<particles::Simulation<D>>(p, initial_state<D>(c, p));
        }) {
    if (run_.stage().empty()) run_.set_stage("equilibration");
    if (run_.stage() == "averaging") {
      const auto file = run_.saved_part("cg");
      if (!file) throw InputError("checkpoint " + (out / "checkpoint").string() + " has no coarse-grainer");
      attach(std::make_unique<coarsegrain::CoarseGrainer<D>>(
          coarsegrain::CoarseGrainer<D>::load_state(*file, member_cg_options(c_, o_.fields))));
    }
  }

  void run() {
    if (run_.stage() == "equilibration") {
      run_.advance(times_.equilibration, "equilibration");
      attach(std::make_unique<coarsegrain::CoarseGrainer<D>>(member_cg_options(c_, o_.fields)));
      run_.set_stage("averaging");
    }
    run_.advance(times_.end, "averaging");
    finish();
  }

 private:
  const config::Case& c_;
  fs::path out_;
  const VibratedRunOptions& o_;
  ParticleTimes times_;
  units::Scale u_;
  runs::Run<D> run_;
  std::unique_ptr<coarsegrain::CoarseGrainer<D>> cg_;
  EveryKthSample<D> every_;

  static runs::Options run_options(const config::Case& c, const fs::path& out, const VibratedRunOptions& o) {
    runs::Options r;
    r.checkpoint_dir = out / "checkpoint";
    r.label = c.info.name;
    r.key = config::to_toml(c) + "# fields " + to_string(o.fields);
    r.resume = true;
    r.checkpoint_interval = c.run.checkpoint_interval;
    const units::Scale u = units::scale_of(c);
    if (std::isfinite(o.stop_at)) r.stop_at = u.to_particle(o.stop_at, units::time);
    r.resume_hint = "run the same command again to continue";
    r.case_time = [u](double t) { return u.to_case(t, units::time); };
    return r;
  }

  void attach(std::unique_ptr<coarsegrain::CoarseGrainer<D>> cg) {
    cg_ = std::move(cg);
    every_.target = cg_.get();
    every_.dt = run_.engine().params().sample_interval;
    run_.engine().add_observer(&every_);
    run_.add_part({"cg", [g = cg_.get()](const fs::path& p) { g->save_state(p); }});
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
    lfo::AnalysisOptions ao;
    ao.t_transient = times_.equilibration;
    ao.peak.omega_drive = wd;
    ao.spectrum.segment_length = e.samples / o_.lfo_blocks;
    const auto analysis = lfo::analyse({z}, ao);
    lfo::write_hdf5(out_ / "lfo.h5", analysis, &prov);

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
