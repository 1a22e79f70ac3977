#include "gw/compare/phase.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "gw/common/error.hpp"
#include "gw/common/progress.hpp"
#include "gw/common/log.hpp"
#include "gw/compare/report.hpp"
#include "gw/compare/setup.hpp"
#include "gw/continuum/dynamic_run.hpp"
#include "gw/fields/units.hpp"

namespace gw::compare {

namespace names = fields::names;

PhaseSampling phase_sampling(const config::Case& c) {
  if (c.coarsegrain.phase_bins <= 0 || c.run.sample_phase < 0)
    throw Error("phase_sampling: case '" + c.info.name + "' has no phase bins");
  PhaseSampling s;
  s.bins = c.coarsegrain.phase_bins;
  const double period = 2 * std::numbers::pi / c.drive.frequency;
  // The engine's exact T / K (setup.cpp particle_params), K validated by the config.
  const auto K = static_cast<int>(std::lround(period / c.run.sample_interval));
  for (int j = 0; j < K; ++j) {
    const double ph = c.run.sample_phase + static_cast<double>(j) / K;
    s.phases.push_back(ph - std::floor(ph));
  }
  std::sort(s.phases.begin(), s.phases.end());
  return s;
}

PhaseAverager::PhaseAverager(int bins, fields::Grid grid, int dimension, double mass)
    : bins_(bins), grid_(std::move(grid)), dimension_(dimension), mass_(mass) {
  if (bins_ <= 0) throw Error("PhaseAverager: bins must be > 0");
  const std::size_t n = grid_.size();
  sums_.assign(static_cast<std::size_t>(bins_), Sums{std::vector<double>(n), std::vector<double>(n),
                                                     std::vector<double>(n), std::vector<double>(n),
                                                     std::vector<double>(n)});
  frames_.assign(static_cast<std::size_t>(bins_), 0);
}

void PhaseAverager::add(double phase, const fields::FieldSet& f) {
  if (f.grid != grid_) throw Error("PhaseAverager: a profile on another grid");
  if (!(phase >= 0 && phase < 1)) throw Error(fmt::format("PhaseAverager: phase {} outside [0, 1)", phase));
  const auto b = static_cast<std::size_t>(std::min(bins_ - 1, static_cast<int>(phase * bins_)));
  const auto& n = f.at(names::number_density).value;
  const auto& phi = f.at(names::packing_fraction).value;
  const auto& T = f.at(names::temperature).value;
  const auto& u = f.at(names::velocity_z).value;
  Sums& s = sums_[b];
  const double D = dimension_;
  for (std::size_t i = 0; i < n.size(); ++i) {
    s.n[i] += n[i];
    s.phi[i] += phi[i];
    s.nu[i] += n[i] * u[i];
    s.energy[i] += n[i] * T[i] + mass_ * n[i] * u[i] * u[i] / D;
    s.T[i] += T[i];
  }
  ++frames_[b];
}

std::vector<fields::FieldSet> PhaseAverager::results() const {
  std::vector<fields::FieldSet> out;
  const double D = dimension_;
  for (std::size_t b = 0; b < sums_.size(); ++b) {
    if (frames_[b] == 0) throw Error(fmt::format("PhaseAverager: phase bin {} has no frame", b));
    const Sums& s = sums_[b];
    const double k = 1.0 / static_cast<double>(frames_[b]);
    const std::size_t nc = s.n.size();
    std::vector<double> n(nc), phi(nc), T(nc), nT(nc), u(nc);
    for (std::size_t i = 0; i < nc; ++i) {
      n[i] = s.n[i] * k;
      phi[i] = s.phi[i] * k;
      if (s.n[i] > 0) {
        u[i] = s.nu[i] / s.n[i];
        T[i] = (s.energy[i] - mass_ * s.nu[i] * s.nu[i] / (D * s.n[i])) / s.n[i];
      } else {
        T[i] = s.T[i] * k;
      }
      nT[i] = n[i] * T[i];
    }
    fields::FieldSet fs;
    fs.grid = grid_;
    auto add = [&fs](const char* name, std::string units, const char* what, bool derived, std::vector<double> v) {
      fs.add({name, std::move(units), what, derived, std::move(v), {}, {}});
    };
    namespace unit = fields::unit;
    add(names::number_density, unit::number_density(dimension_), "number density averaged over the phase bin", false,
        std::move(n));
    add(names::packing_fraction, unit::dimensionless, "packing fraction averaged over the phase bin", false,
        std::move(phi));
    add(names::temperature, unit::temperature, "temperature from the bin's averaged energy, momentum and density",
        true, std::move(T));
    add(names::nT, unit::energy_density(dimension_), "n T from the bin's averaged fields", true, std::move(nT));
    add(names::velocity_z, unit::velocity, "mean velocity <n u> / <n> of the bin", true, std::move(u));
    const double w = 2.0 * std::numbers::pi / static_cast<double>(bins_);
    fs.metadata["phase.bin"] = static_cast<std::int64_t>(b);
    fs.metadata["phase.lo"] = w * static_cast<double>(b);
    fs.metadata["phase.hi"] = w * static_cast<double>(b + 1);
    fs.metadata["phase.frames"] = frames_[b];
    out.push_back(std::move(fs));
  }
  return out;
}

double phase_change(const std::vector<fields::FieldSet>& before, const std::vector<fields::FieldSet>& after) {
  if (before.size() != after.size()) throw Error("phase_change: different numbers of bins");
  double worst = 0.0;
  for (std::size_t b = 0; b < after.size(); ++b) {
    const auto& n_new = after[b].at(names::number_density).value;
    for (const char* name : {names::number_density, names::temperature}) {
      const auto& x = before[b].at(name).value;
      const auto& y = after[b].at(name).value;
      double num = 0, den = 0;
      for (std::size_t i = 0; i < y.size(); ++i) {
        if (!(n_new[i] > 0)) continue;
        num += (y[i] - x[i]) * (y[i] - x[i]);
        den += y[i] * y[i];
      }
      if (den > 0) worst = std::max(worst, std::sqrt(num / den));
    }
  }
  return worst;
}

PhaseContinuumOptions phase_continuum_options(const config::Case& c) {
  PhaseContinuumOptions o;
  o.cells = std::min(c.continuum.cells, 100);
  return o;
}

PhaseContinuum run_phase_continuum(const config::Case& c, const std::string& closure, const fields::Grid& grid,
                                   const PhaseContinuumOptions& o) {
  if (o.warmup_periods < 0 || o.block_periods < 1 || o.max_periods < o.warmup_periods + 2 * o.block_periods)
    throw Error("run_phase_continuum: max_periods must leave room for two blocks after the warm-up");
  const PhaseSampling sampling = phase_sampling(c);
  continuum::DynamicParams p = dynamic_params(c, closure, o.cells, o.resolved_floor, o.rtol);
  const double T = p.floor.period();
  p.t_max = (o.max_periods + 1) * T;
  PhaseContinuum r;
  r.closure = closure;
  r.tolerance = o.tolerance;
  log::info("{}: phase-resolved continuum ({}, {} cells, moving floor{}): from the period-averaged steady "
            "state, {} periods of warm-up, then blocks of {} periods until two agree to {:g} (at most {} periods)",
            c.info.name, closure, o.cells, o.resolved_floor ? " resolved" : "", o.warmup_periods, o.block_periods,
            o.tolerance, o.max_periods);
  const auto t0 = std::chrono::steady_clock::now();
  continuum::DynamicRun run(p);
  const continuum::DynamicSample first = run.frame().sample;
  continuum::DynamicSample last = first;
  auto advance = [&](double t_end, const std::vector<double>& times, const continuum::FrameObserver& on) {
    const bool done = run.advance(t_end, times, on, [](double, std::int64_t) { return !interrupted(); });
    if (!done)
      throw Error(fmt::format("{}: the phase-resolved continuum was interrupted at t = {:.6g} (it keeps no checkpoint)",
                              c.info.name, run.time()));
  };
  advance(o.warmup_periods * T, {}, {});
  int period = o.warmup_periods;
  std::vector<fields::FieldSet> previous;
  while (period + o.block_periods <= o.max_periods) {
    // The block's output times, each at one of the particles' sample phases.
    std::vector<double> times;
    std::vector<double> phases;
    for (int k = 0; k < o.block_periods; ++k)
      for (double ph : sampling.phases) {
        times.push_back((period + k + ph) * T);
        phases.push_back(ph);
      }
    PhaseAverager avg(sampling.bins, grid, p.dimension, p.mass);
    std::size_t next = 0;
    advance((period + o.block_periods) * T, times, [&](const continuum::DynamicFrame& f) {
      avg.add(phases.at(next++), continuum_phase_fields(c, f.profile, grid));
      last = f.sample;
    });
    period += o.block_periods;
    auto current = avg.results();
    if (!previous.empty()) {
      r.block_change.push_back(phase_change(previous, current));
      log::debug("{}: continuum periods {}-{}: phase profiles changed by {:.3g}", c.info.name,
                 period - o.block_periods, period, r.block_change.back());
    }
    previous = std::move(current);
    if (!r.block_change.empty() && r.block_change.back() < o.tolerance) {
      r.converged = true;
      break;
    }
  }
  r.bins = std::move(previous);
  r.periods = period;
  r.averaged_periods = o.block_periods;
  r.steps = run.steps();
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double heat_in = last.wall_heat_in - first.wall_heat_in;
  const double residual = (last.total_energy - first.total_energy) - heat_in + (last.dissipated - first.dissipated);
  r.budget_residual = heat_in != 0 ? residual / std::abs(heat_in) : residual;
  if (!r.converged)
    log::warn("{}: the phase-resolved continuum ({}) is not periodic after {} periods: the last blocks changed by "
              "{:.3g} > {:g}",
              c.info.name, closure, r.periods, r.block_change.empty() ? NAN : r.block_change.back(), o.tolerance);
  return r;
}

const std::vector<std::string>& phase_fields() {
  static const std::vector<std::string> f = {names::packing_fraction, names::temperature, names::nT};
  return f;
}

PhaseClosureComparison compare_phases(const std::vector<fields::FieldSet>& particles, PhaseContinuum continuum,
                                      const PhaseContinuumOptions& options, const RegionRule& rule) {
  if (particles.size() != continuum.bins.size())
    throw Error(fmt::format("compare: {} particle phase bins against {} of the continuum", particles.size(),
                            continuum.bins.size()));
  PhaseClosureComparison pc;
  pc.closure = continuum.closure;
  pc.options = options;
  const double nb = static_cast<double>(particles.size());
  for (std::size_t b = 0; b < particles.size(); ++b) {
    const auto& pf = particles[b];
    const auto& cf = continuum.bins[b];
    ClosureComparison cc = compare_closure(pf, cf, continuum.closure, rule, {});
    PhaseBinComparison bin;
    bin.bin = static_cast<int>(b);
    bin.lo = static_cast<double>(b) / nb;
    bin.hi = static_cast<double>(b + 1) / nb;
    if (auto it = pf.metadata.find("statistics.samples"); it != pf.metadata.end())
      if (const auto* v = std::get_if<std::int64_t>(&it->second)) bin.samples = *v;
    for (const auto& f : phase_fields())
      if (auto it = cc.deviations.find(f); it != cc.deviations.end()) bin.deviations[f] = it->second;
    bin.z = pf.grid.z_centres();
    bin.particle_packing = pf.at(names::packing_fraction).value;
    bin.particle_packing_error = pf.at(names::packing_fraction).error;
    bin.continuum_packing = cf.at(names::packing_fraction).value;
    bin.particle_temperature = pf.at(names::temperature).value;
    bin.particle_temperature_error = pf.at(names::temperature).error;
    bin.continuum_temperature = cf.at(names::temperature).value;
    pc.bins.push_back(std::move(bin));
  }
  continuum.bins.clear();
  pc.continuum = std::move(continuum);
  return pc;
}

}  // namespace gw::compare
