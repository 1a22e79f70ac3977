// simulate: the particle side of a case alone (equilibration, then averaging with coarse-graining).
//
//   simulate --case leidenfrost                 # output/leidenfrost/{particles.h5, timeseries.csv, run.json}
//   simulate --case leidenfrost --long          # average over run.long_duration
//   simulate --case leidenfrost --resume        # continue after Ctrl-C from output/leidenfrost/checkpoint
//   simulate --set run.trajectory_interval=10   # also output/leidenfrost/trajectory.h5 (H5MD)
//
// run.json holds the provenance and the summary. particles.h5 carries the sound speed and Mach number
// from the first closure's equation of state; the grid height is the case's coarsegrain.z_max (no
// continuum model is solved).
#include <chrono>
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
#include "gw/compare/pipeline.hpp"
#include "gw/compare/setup.hpp"
#include "gw/config/cli.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/continuum/closure.hpp"

int main(int argc, char** argv) {
  gw::fields::quiet_hdf5_errors();  // our messages name the file; the library stack buries them
  CLI::App app{"Run the particle simulation of a case: equilibration, then averaging with coarse-graining "
               "(particles.h5), the engine's time series (timeseries.csv) and an H5MD trajectory when "
               "run.trajectory_interval > 0.",
               "simulate"};
  gw::config::CommonOptions common;
  common.case_name = "leidenfrost";
  gw::config::add_common_options(app, common);
  bool long_run = false, resume = false;
  double stop_at = std::numeric_limits<double>::quiet_NaN();
  app.add_flag("--long", long_run, "average over run.long_duration");
  app.add_flag("--resume", resume, "continue from <output>/<case>/checkpoint/ (saved on Ctrl-C and every "
                                   "run.checkpoint_interval s) if there is one");
  app.add_option("--stop-at", stop_at, "for tests: save a checkpoint and stop as if interrupted at this time");

  return gw::config::run_main(app, argc, argv, [&]() -> int {
    if (app.count("--stop-at") > 0) gw::compare::check_stop_at(stop_at);
    auto sets = common.overrides();
    if (long_run) {
      // --long is an override like any other, so the resolved case (and the checkpoint) records it.
      const auto base = common.load_case();
      sets.push_back(fmt::format("run.duration={:.17g}", base.run.long_duration));
    }
    const auto c = gw::config::load_case(common.case_name, sets);
    const double z_max = gw::compare::case_grid_height(c);  // before anything is created
    gw::compare::PipelineOptions opt;
    opt.output_dir = std::filesystem::path(common.output) / c.info.name;
    opt.program = "simulate";
    opt.command_line = gw::join_command_line(argc, argv);
    opt.resume = resume;
    opt.stop_at = stop_at;
    opt.time_series = true;
    opt.trajectory = true;
    gw::ensure_writable_directory(opt.output_dir);
    const gw::OutputLock lock(opt.output_dir);
    gw::install_interrupt_handler();

    std::vector<std::unique_ptr<gw::continuum::Closure>> eos;
    eos.push_back(gw::continuum::make_closure(c.continuum.closures.front(), gw::compare::closure_params(c)));
    gw::log::info("{}: simulating {} particles for {} + {} time units", c.info.name, c.system.n_particles,
                  c.run.equilibration, c.run.duration);
    // timeseries.csv, particles.h5 and run.json replace an earlier result together or not at all.
    gw::OutputTransaction result(opt.output_dir);
    const auto r = gw::compare::simulate_particles(c, eos, z_max, opt);
    gw::fields::write(r.per_closure.front(), (opt.output_dir / "particles.h5").string());
    std::vector<std::string> files{"particles.h5", "timeseries.csv"};
    for (const auto& e : std::filesystem::directory_iterator(opt.output_dir))
      if (e.path().filename().string().rfind("trajectory", 0) == 0) files.push_back(e.path().filename().string());
    gw::compare::write_run_json(c, opt, r, files);
    result.commit();
    gw::compare::remove_checkpoint(opt);

    const double rate = r.wall_seconds_this_process > 0
                            ? static_cast<double>(r.events_this_process) / r.wall_seconds_this_process
                            : 0.0;
    std::cout << fmt::format("{}: {} events ({:.3g} events/s{}), {} pair + {} wall collisions, {} numerical "
                             "repairs, wall time {:.3g} s -> {}\n",
                             c.info.name, r.total_events, rate, r.resumed ? " since the resume" : "",
                             r.pair_collisions, r.wall_collisions, r.run.numerical_repairs, r.run.wall_seconds,
                             opt.output_dir.string())
              << std::flush;
    return 0;
  });
}
