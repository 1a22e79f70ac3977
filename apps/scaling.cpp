// scaling: a study of macroscopically equivalent systems with different particle sizes (thesis ch. 5).
//
//   scaling --case column-quasielastic --d 1,1/2,1/4          # generate, run (all cores), report
//   scaling --case leidenfrost --d 1,1/2 --dry-run             # only print the table, write the cases
//   scaling --case X --d 1,1/2,1/4 --jobs 2 --study my-study   # output/my-study/...
//   scaling --case column-vibrated --d 1,1/2,1/4               # LFO a0, w0 vs d (Fig. 5.4)
//   scaling --case wide-box --d 1,1/2 --S 5,10,15,20           # C vs S, S* vs d (Fig. 5.5)
//
// Every member runs as a separate process (the HDF5 library is not thread-safe): this program
// with --member; a member whose outputs exist is skipped, so an interrupted study resumes.
// Under `mpirun -np K scaling ...` the members are spread over the ranks (docs/cluster.md).
#include <algorithm>
#include <iostream>
#include <thread>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/provenance.hpp"
#include "gw/config/cli.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/runs/members.hpp"
#include "gw/studies/analysis.hpp"
#include "gw/studies/plan.hpp"
#include "gw/studies/scaling.hpp"
#include "gw/studies/workers.hpp"

int main(int argc, char** argv) {
  gw::fields::quiet_hdf5_errors();  // our messages name the file; the library stack buries them
  CLI::App app{"Generate the macroscopically equivalent systems S_d of a case (thesis ch. 5), run them in "
               "parallel and report their convergence to each other and to the continuum model.",
               "scaling"};
  gw::config::CommonOptions common;
  common.case_name = "column-quasielastic";
  gw::config::add_common_options(app, common);
  std::string d_list = "1,1/2,1/4", study_name, member_case, member_output, s_list, container = "auto";
  std::string member_fields = "z";
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int seeds = 1;
  bool dry_run = false;
  app.add_option("--d", d_list, "particle diameters in units of the reference diameter, e.g. 1,1/2,1/4");
  app.add_option("--jobs", jobs, "member runs at once (default: number of cores)")->check(gw::config::positive_number());
  app.add_option("--seeds", seeds,
                 "independent runs of every system, seeds run.seed .. run.seed + K - 1; the report's errors are then "
                 "the seed-to-seed standard errors (default 1)")
      ->check(gw::config::positive_number());
  app.add_option("--study", study_name, "study name (output subdirectory); default <case>-scaling");
  app.add_flag("--dry-run", dry_run, "print the table and write the member cases, run nothing");
  app.add_option("--member", member_case, "internal: run one member case file (worker process)");
  app.add_option("--member-output", member_output, "internal: output directory of --member");
  app.add_option("--member-fields", member_fields, "internal: z | xz, what a vibrated --member coarse-grains");
  app.add_option("--S", s_list,
                 "vibrated cases: shaking strengths, e.g. 5,10,15 (a family over d for each; implies --container wide)");
  std::vector<std::string> closures;
  app.add_option("--closure", closures,
                 "thermal studies: closure sets whose gap the report extrapolates to d -> 0 (overrides "
                 "continuum.closures; 'all': every registered set)")
      ->delimiter(',');
  app.add_option("--container", container,
                 "column (base scales with d, D_e = 1) | wide (l_x fixed, D_e = 2) | auto (wide with --S or for a 3D box "
                 "with l_x >= 4 l_y, else column)");

  return gw::config::run_main(app, argc, argv, [&]() -> int {
    if (!member_case.empty()) {
      if (member_output.empty()) throw gw::InputError("--member needs --member-output");
      gw::studies::run_member(member_case, member_output, member_fields);
      return 0;
    }
    gw::runs::Cluster cluster;  // MPI when started by mpirun with several ranks: members over the ranks
    if (cluster.worker()) return cluster.serve();
    if (!closures.empty()) common.sets.push_back(gw::config::closures_override(closures));
    const auto reference = common.load_case();
    const auto ds = gw::studies::scaling::parse_d_list(d_list);
    const std::string name = gw::studies::study_name(reference, study_name);
    gw::studies::PlanOptions po;
    po.seeds = static_cast<std::size_t>(seeds);
    if (!s_list.empty()) po.strengths = gw::studies::parse_strength_list(s_list, "--S");
    // The table's first line says which container was chosen.
    po.container = gw::studies::choose_container(reference, po.strengths, container);
    auto plan = gw::studies::make_plan(reference, ds, common.output, name, po);
    plan.command_line = gw::join_command_line(argc, argv);
    gw::ensure_writable_directory(plan.dir);
    const gw::OutputLock lock(plan.dir);  // one study per directory (members lock their own)
    std::cout << gw::studies::table(plan) << std::flush;
    gw::studies::write_cases(plan);
    std::cout << "cases written to " << (plan.dir / "cases").string() << "\n" << std::flush;
    if (dry_run) return 0;

    gw::studies::RunOptions ro;
    ro.command = gw::studies::worker_command(argv[0], common.log_level);
    ro.jobs = jobs;
    gw::studies::run_members(plan, ro);
    std::cout << gw::studies::analyse_to_markdown(plan);
    std::cout << "report: " << (plan.dir / "report.md").string() << "\n";
    return 0;
  });
}
