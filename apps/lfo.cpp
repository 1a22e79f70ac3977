// lfo: low-frequency oscillations of a vibrated bed (thesis ch. 2; docs/lfo.md "Running").
//
//   lfo --case column-lfo                    # output/column-lfo/{lfo.h5, spectrum.{png,svg}, zcm.{png,svg}}
//   lfo --case column-lfo --runs 4           # ensemble of seeds run.seed .. run.seed + 3
//   lfo --case column-lfo --set drive.shape=sine --segment-length 0
//   lfo --case column-lfo --runs 4 --resume  # continue after Ctrl-C from output/column-lfo/checkpoint
//   mpirun -np 4 lfo --case column-lfo --runs 8   # the runs as member processes over 4 ranks
//   lfo --case column-lfo --continuum        # and the hydrodynamics with the moving floor, side by side
//
// Prints omega_0, I_0, A_0 (with its standard error over runs) and the model frequencies (2.23), (2.25).
#include <filesystem>
#include <iostream>
#include <limits>

#include "gw/common/atomic_file.hpp"
#include "gw/common/log.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/progress.hpp"
#include "gw/common/provenance.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/config/cli.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/runs/members.hpp"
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
  gw::studies::LfoContinuumOptions cont;
  app.add_flag("--continuum", cont.enabled,
               "also run the time-dependent continuum with the floor moving as the drive, analyse its z_cm the same "
               "way and print and plot it beside the particles' (docs/lfo.md)");
  app.add_option("--continuum-closure", cont.closure, "--continuum: closure set (default: the case's first)");
  app.add_option("--continuum-cells", cont.cells, "--continuum: Lagrangian cells (default 100)")
      ->check(CLI::Range(4, 1000000));
  app.add_option("--continuum-rtol", cont.rtol, "--continuum: CVODE relative tolerance (default 1e-6)")
      ->check(CLI::Range(1e-12, 1e-3));
  app.add_flag("--continuum-resolved-floor", cont.resolved,
               "--continuum: resolve the floor's displacement (the gas rides on it) instead of the instant collision "
               "heat at z = 0");
  std::string member_case, member_output;
  app.add_option("--member", member_case, "internal: run one run's case file (worker process under mpirun)");
  app.add_option("--member-output", member_output, "internal: output directory of --member");

  return gw::config::run_main(app, argc, argv, [&]() -> int {
    if (app.count("--stop-at") > 0) gw::compare::check_stop_at(stop_at);
    const bool continuum_only = app.count("--continuum-closure") + app.count("--continuum-cells") +
                                    app.count("--continuum-rtol") + app.count("--continuum-resolved-floor") > 0;
    if (continuum_only && !cont.enabled)
      throw gw::InputError("--continuum-closure, --continuum-cells, --continuum-rtol and --continuum-resolved-floor "
                           "need --continuum");
    if (!member_case.empty()) {
      if (member_output.empty()) throw gw::InputError("--member needs --member-output");
      gw::studies::run_lfo_member(member_case, member_output, stop_at);
      return 0;
    }
    gw::runs::Cluster cluster;  // under mpirun: the runs as member processes over the ranks
    if (cluster.worker()) return cluster.serve();
    const auto c = common.load_case();
    gw::studies::require_vibrated(c);  // before anything is created or run
    gw::studies::check_lfo_continuum(c, cont);
    const auto dir = std::filesystem::path(common.output) / c.info.name;
    gw::ensure_writable_directory(dir);
    const gw::OutputLock lock(dir);
    gw::install_interrupt_handler();
    gw::log::info("{}: {} run(s) of {} particles, {} + {} time units", c.info.name, runs, c.system.n_particles,
                  c.run.equilibration, c.run.duration);

    gw::studies::LfoRunOptions ro;
    ro.runs = runs;
    ro.progress = true;
    ro.resume = resume;
    ro.stop_at = stop_at;
    ro.continuum = cont;
    // Locally the runs follow each other in this process (one checkpoint); under mpirun each is a
    // member process, with the same results.
    if (cluster.active()) ro.member_command = gw::runs::self_command(argv[0], common.log_level);
    const auto result = gw::studies::run_lfo(c, dir, ro, segment_length, gw::join_command_line(argc, argv));
    std::cout << gw::studies::lfo_summary(c, result, dir) << std::flush;
    return 0;
  });
}
