#include "gw/compare/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/progress.hpp"
#include "gw/compare/plot.hpp"
#include "gw/compare/setup.hpp"
#include "gw/compare/units.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/particles/simulation.hpp"

namespace gw::compare {
namespace fs = std::filesystem;

Tolerances tolerances(const config::Case& c) {
  Tolerances t;
  for (const auto& [field, tol] : c.check.fields) t[field] = {tol.dense, tol.dilute};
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

struct ParticleResult {
  std::vector<fields::FieldSet> per_closure;  // same samples, sound speed from each closure's EOS
  RunSummary run;
};

Provenance provenance_for(const config::Case& c, const PipelineOptions& o, std::string source) {
  Provenance p = make_provenance(std::move(source), o.program);
  p.case_name = c.info.name;
  p.case_toml = config::to_toml(c);
  p.seed = c.run.seed;
  p.command_line = o.command_line;
  return p;
}

/// Runs the engine to `t_end` with a progress line; throws if interrupted (nothing written).
template <int D>
void advance(particles::Simulation<D>& sim, double t_end, const std::string& label, bool show) {
  std::unique_ptr<Progress> progress;
  if (show) {
    progress = std::make_unique<Progress>(label, t_end);
    sim.set_progress(progress.get());
  }
  sim.run_until(t_end);
  sim.set_progress(nullptr);
  if (sim.interrupted()) {
    throw Error(fmt::format("interrupted at t = {:.6g} during {}; no output was written", sim.time(), label));
  }
}

template <int D>
ParticleResult simulate(const config::Case& c, const std::vector<std::unique_ptr<continuum::Closure>>& eos,
                        double z_max, const PipelineOptions& o) {
  const auto params = particle_params<D>(c);
  particles::Simulation<D> sim(params, initial_state<D>(c, params));
  const auto t0 = std::chrono::steady_clock::now();
  const bool show = o.progress && Progress::terminal_wanted();
  const ParticleTimes times = particle_times(c);  // the engine runs in particle units
  advance(sim, times.equilibration, c.info.name + " equilibration", show);

  std::vector<std::unique_ptr<coarsegrain::CoarseGrainer<D>>> cg;
  for (const auto& e : eos) {
    cg.push_back(std::make_unique<coarsegrain::CoarseGrainer<D>>(coarsegrain_options(c, z_max, e.get())));
    sim.add_observer(cg.back().get());
  }
  const std::uint64_t events0 = sim.stats().events;
  advance(sim, times.end, c.info.name + " averaging", show);

  ParticleResult r;
  const auto& st = sim.stats();
  r.run.equilibration = c.run.equilibration;
  r.run.duration = c.run.duration;
  r.run.events = st.events - events0;
  r.run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.run.samples = static_cast<std::size_t>(cg.front()->samples());
  r.run.numerical_repairs = st.overlapped_pairs + st.receding_pairs + st.receding_walls + st.wall_speed_floor;
  const Provenance prov = provenance_for(c, o, "particles");
  for (auto& g : cg) {
    auto f = units::to_case_units(g->result(prov), units::scale_of(c));
    f.metadata["events"] = static_cast<std::int64_t>(r.run.events);
    f.metadata["pair_collisions"] = static_cast<std::int64_t>(st.pair_collisions);
    f.metadata["wall_collisions"] = static_cast<std::int64_t>(st.wall_collisions);
    f.metadata["numerical_repairs"] = static_cast<std::int64_t>(r.run.numerical_repairs);
    f.metadata["n_particles"] = c.system.n_particles;
    r.per_closure.push_back(std::move(f));
  }
  return r;
}

/// Height of the coarse-graining grid: the case's z_max, else where the continuum bed holds all
/// but 1e-5 of its mass (rounded up to whole bins, plus two bins of margin).
double grid_height(const config::Case& c, const continuum::SteadySolution& sol) {
  if (c.coarsegrain.z_max > 0) return c.coarsegrain.z_max;
  const double N = sol.sigma_faces.back();
  const double z = sol.z_of_sigma(1e-5 * N);
  const double bin = c.coarsegrain.bin_width;
  return (std::ceil(z / bin) + 2.0) * bin;
}

}  // namespace

Report run_case(const config::Case& c, const PipelineOptions& o) {
  ensure_writable_directory(o.output_dir);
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
  ParticleResult pr = c.system.dimension == 2 ? simulate<2>(c, eos, z_max, o) : simulate<3>(c, eos, z_max, o);

  Report report;
  report.case_name = c.info.name;
  report.provenance = provenance_for(c, o, "comparison");
  report.run = pr.run;
  report.regions = region_rule(c);
  report.checked = o.check;
  const Tolerances tol = o.check ? tolerances(c) : Tolerances{};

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
    write_plots(o.output_dir, c.info.name, pr.per_closure.front(), named);
  } else {
    log::warn("gnuplot with pngcairo/svg not found: plots skipped (scripts/install-deps.sh installs it)");
  }
  return report;
}

}  // namespace gw::compare
