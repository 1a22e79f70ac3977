// lfo: low-frequency oscillations of a vibrated bed (thesis ch. 2; docs/lfo.md "Running").
//
//   lfo --case column-lfo                    # output/column-lfo/{lfo.h5, spectrum.{png,svg}, zcm.{png,svg}}
//   lfo --case column-lfo --runs 4           # ensemble of seeds run.seed .. run.seed + 3
//   lfo --case column-lfo --set drive.shape=sine --segment-length 0
//   lfo --case column-lfo --runs 4 --resume  # continue after Ctrl-C from output/column-lfo/checkpoint
//
// Prints omega_0, I_0, A_0 (with its standard error over runs) and the model frequencies (2.23), (2.25).
#include <cmath>
#include <iostream>
#include <limits>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/common/log.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/progress.hpp"
#include "gw/common/provenance.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/compare/plot.hpp"
#include "gw/config/cli.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/runs/run.hpp"
#include "gw/studies/lfo_run.hpp"

int main(int argc, char** argv) {
  gw::fields::quiet_hdf5_errors();  // our messages name the file; the library stack buries them
  CLI::App app{"Low-frequency oscillations of a vibrated bed: R independent runs, z_cm every 0.05 T after "
               "run.equilibration, ensemble power spectrum, omega_0, I_0, A_0 and the two-phase model "
               "frequencies (2.23), (2.25); writes <output>/<case>/lfo.h5 and plots of the spectrum and z_cm.",
               "lfo"};
  gw::config::CommonOptions common;
  common.case_name = "column-lfo";
  gw::config::add_common_options(app, common);
  std::size_t runs = 1;
  // 8192 samples = 410 T: ~9 half-overlapping Hann segments per 2000 T run (docs/lfo.md).
  std::size_t segment_length = 8192;
  app.add_option("--runs", runs, "independent runs (seeds run.seed, run.seed + 1, ...)")
      ->check(gw::config::positive_number());
  app.add_option("--segment-length", segment_length,
                 "Welch segment length in samples (0 or longer than a run: each run is one segment)");
  bool resume = false;
  double stop_at = std::numeric_limits<double>::quiet_NaN();
  app.add_flag("--resume", resume, "continue from <output>/<case>/checkpoint/ (saved on Ctrl-C and every "
                                   "run.checkpoint_interval s) if there is one");
  app.add_option("--stop-at", stop_at, "for tests: save a checkpoint and stop as if interrupted at this time");

  return gw::config::run_main(app, argc, argv, [&]() -> int {
    if (app.count("--stop-at") > 0) gw::compare::check_stop_at(stop_at);
    const auto c = common.load_case();
    gw::studies::require_vibrated(c);  // before anything is created or run
    const auto dir = std::filesystem::path(common.output) / c.info.name;
    gw::ensure_writable_directory(dir);
    const gw::OutputLock lock(dir);
    gw::install_interrupt_handler();
    gw::log::info("{}: {} run(s) of {} particles, {} + {} time units", c.info.name, runs, c.system.n_particles,
                  c.run.equilibration, c.run.duration);

    gw::studies::LfoRunOptions ro;
    ro.runs = runs;
    ro.progress = true;
    ro.checkpoint_dir = dir / "checkpoint";
    ro.resume = resume;
    ro.stop_at = stop_at;
    const auto e = gw::studies::run_lfo_ensemble(c, ro);
    const auto a = gw::studies::analyse_ensemble(e, segment_length);
    if (e.profile_outside_fraction > 1e-3)
      gw::log::warn("{}: {:.2g} of the particles fell outside the centred profile", c.info.name,
                    e.profile_outside_fraction);
    if (!a.peak.local_maximum)
      gw::log::warn("{}: the spectrum maximum sits on the edge of the search range (run longer?)", c.info.name);

    auto prov = gw::make_provenance("particles", "lfo");
    prov.case_name = c.info.name;
    prov.case_toml = gw::config::to_toml(c);
    prov.seed = c.run.seed;
    prov.command_line = gw::join_command_line(argc, argv);
    // lfo.h5 and the plots replace an earlier result together or not at all.
    gw::OutputTransaction result(dir);
    gw::analysis::lfo::write_hdf5(dir / "lfo.h5", a, &prov);
    std::string plots = "no plots (gnuplot with pngcairo and svg not found)";
    if (gw::compare::plotting_available()) {
      gw::studies::write_lfo_plots(dir, c.info.name, a, e.omega_drive);
      plots = "spectrum.{png,svg}, zcm.{png,svg}";
    } else {
      gw::log::warn("{}: {}", c.info.name, plots);
    }
    result.commit();
    gw::runs::remove_checkpoint(ro.checkpoint_dir);

    const double T = e.period;
    std::cout << fmt::format("{}: {} run(s) x {:.4g} T analysed (T = {:.4g}, z_cm every {:.3g} T), {} x {} "
                             "samples per segment, {:.3g} events, {} floor repairs, wall time {:.3g} s\n",
                             c.info.name, a.runs, static_cast<double>(a.series.front().value.size()) * e.sample_interval / T, T,
                             gw::studies::kLfoSampleFraction, a.segments, a.spectrum.segment_length,
                             static_cast<double>(e.events), e.floor_repairs, e.wall_seconds);
    // The error of A0 is the spread over runs: one run has none (A0_error is 0 then, not a measurement).
    const std::string a0_error = a.runs > 1 ? fmt::format("{:.2g}", a.A0_error) : std::string("n/a (one run)");
    std::cout << fmt::format("{}: w0 = {:.5g} (drive {:.5g}, w0/wf = {:.4g}), I0 = {:.4g}, A0 = {:.4g} +- {}\n",
                             c.info.name, a.omega0, e.omega_drive, a.omega0 / e.omega_drive, a.I0, a.A0,
                             a0_error);
    if (a.model)
      std::cout << fmt::format("{}: models: (2.23) sqrt(g rho_g / m_s) = {:.5g}, (2.25) sqrt(gamma g / h_g) = {:.5g} "
                               "(rho_g = {:.4g}, m_s = {:.4g}, h_g = {:.4g})\n",
                               c.info.name, a.model->omega_continuum, a.model->omega_thermo, a.model->rho_g,
                               a.model->m_s, a.model->h_g);
    std::cout << fmt::format("{}: wrote lfo.h5, {} -> {}\n", c.info.name, plots, dir.string()) << std::flush;
    return 0;
  });
}
