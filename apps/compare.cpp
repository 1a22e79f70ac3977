// compare: particles vs continuum for a case; the workbench's main job.
//
//   compare                          # the leidenfrost case with its defaults
//   compare --case elastic-atmosphere --check
//   compare --all --check            # every case marked check = true, one summary table
//   compare --T0 15,30,50,60         # the thesis' base-temperature series
//   compare --closure rivas2015,kinetic --long
//   compare --runs 8 --jobs 2        # 8 independent seeds as member processes, merged into one report
//   mpirun -np 4 compare --runs 8    # the same, members spread over the MPI ranks (docs/cluster.md)
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/provenance.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/config/cli.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/runs/members.hpp"
#include "gw/studies/ensemble.hpp"

namespace {

constexpr int exit_check_failed = 3;
constexpr int exit_no_tolerances = 4;  // --check on a case without tolerances: nothing was checked
constexpr int exit_errors_inconsistent = 5;  // --check-errors: the runs scatter beyond their error bars

struct Run {
  std::string suffix;  // appended to the case name to give the output subdirectory
  std::vector<std::string> sets;
};

/// Whether two command-line numbers are equal ("30" and "30.0"); texts that are not numbers
/// compare as text (drive.temperature reports them).
bool same_number(const std::string& a, const std::string& b) {
  char* end_a = nullptr;
  char* end_b = nullptr;
  const double x = std::strtod(a.c_str(), &end_a), y = std::strtod(b.c_str(), &end_b);
  if (a.empty() || b.empty() || *end_a != '\0' || *end_b != '\0') return a == b;
  return x == y;
}

/// One comparison of the command: a case with its overrides, into its own directory.
struct Planned {
  std::string label;
  std::filesystem::path dir;
  std::string case_name;          // as given (a shipped name or a file), for a member process
  std::vector<std::string> sets;  // every override, for a member process
  gw::config::Case resolved;
};

/// What compare prints about one comparison, from its Report or from a member process's summary.
struct Outcome {
  std::string label, dir, table, verdict, failures;
  bool has_tolerances = false, passed = true;
};

Outcome outcome_of(const Planned& p, const gw::compare::Report& r) {
  return {p.label, p.dir.string(), gw::compare::terminal_table(r), gw::compare::check_verdict(r),
          gw::compare::failure_summary(r), r.has_tolerances(), r.passed()};
}

std::filesystem::path summary_file(const std::filesystem::path& dir) { return dir / "member-summary.json"; }

void write_summary(const Outcome& o) {
  const nlohmann::json j = {{"label", o.label},       {"dir", o.dir},
                            {"table", o.table},       {"verdict", o.verdict},
                            {"failures", o.failures}, {"has_tolerances", o.has_tolerances},
                            {"passed", o.passed}};
  gw::write_text_atomically(summary_file(o.dir), j.dump(2) + "\n");
}

Outcome read_summary(const std::filesystem::path& dir) {
  std::ifstream in(summary_file(dir));
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw gw::Error("compare: cannot read " + summary_file(dir).string());
  return {j.at("label"),    j.at("dir"),    j.at("table"), j.at("verdict"),
          j.at("failures"), j.at("has_tolerances"), j.at("passed")};
}

struct SeriesFlags {
  bool check = false, resume = false;
  double stop_at = std::numeric_limits<double>::quiet_NaN();
};

/// A series (--T0, --all) under MPI: each comparison is `compare --member-comparison` with the
/// same case and overrides, run by whichever rank is free (largest particle work first).
std::vector<Outcome> run_series_members(const std::vector<Planned>& planned, const std::vector<std::string>& command,
                                        const SeriesFlags& flags) {
  std::vector<gw::runs::MemberJob> jobs;
  for (const auto& p : planned) {
    gw::ensure_writable_directory(p.dir);
    std::filesystem::remove(summary_file(p.dir));  // a summary of an earlier run is not this run's
    gw::runs::MemberJob job;
    job.label = p.label;
    job.argv = command;
    job.argv.insert(job.argv.end(), {"--member-comparison", "--member-output", p.dir.string(), "--case", p.case_name});
    for (const auto& s : p.sets) job.argv.insert(job.argv.end(), {"--set", s});
    if (flags.check) job.argv.push_back("--check");
    if (flags.resume) job.argv.push_back("--resume");
    if (!std::isnan(flags.stop_at)) job.argv.insert(job.argv.end(), {"--stop-at", fmt::format("{:.17g}", flags.stop_at)});
    job.log = p.dir / "log.txt";
    job.cost = static_cast<double>(p.resolved.system.n_particles) * (p.resolved.run.equilibration + p.resolved.run.duration);
    job.complete = [dir = p.dir] { return std::filesystem::exists(summary_file(dir)); };
    jobs.push_back(std::move(job));
  }
  gw::runs::MemberRunOptions ro;
  ro.program = "compare";
  gw::runs::run_member_jobs(jobs, ro);
  std::vector<Outcome> outcomes;
  for (const auto& p : planned) outcomes.push_back(read_summary(p.dir));
  return outcomes;
}

}  // namespace

int main(int argc, char** argv) {
  gw::fields::quiet_hdf5_errors();  // our messages name the file; the library stack buries them
  CLI::App app{"Run the particle simulation and the continuum model of a case and report where and by how "
               "much they disagree.",
               "compare"};
  gw::config::CommonOptions common;
  common.case_name = "leidenfrost";
  gw::config::add_common_options(app, common);
  bool long_run = false, check = false, all = false, resume = false;
  double stop_at = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> closures, t0_list;
  app.add_flag("--long", long_run, "average over run.long_duration instead of run.duration (leidenfrost: 1e6 "
                                   "instead of the thesis' 1e5 sqrt(d/g))");
  app.add_flag("--check", check,
               "evaluate the case's tolerances; exit 3 if any deviation exceeds them, 4 if the case has none");
  app.add_flag("--all", all, "run every shipped case marked check = true (ignores --case)");
  app.add_option("--closure", closures, "closure sets to compare with (overrides continuum.closures)")
      ->delimiter(',');
  app.add_flag("--resume", resume, "continue from <output>/<case>/checkpoint/ (saved on Ctrl-C and every "
                                   "run.checkpoint_interval s) if there is one");
  app.add_option("--stop-at", stop_at, "for tests: save a checkpoint and stop as if interrupted at this time");
  app.add_option("--T0", t0_list, "run once per base temperature, e.g. 15,30,50,60")->delimiter(',');
  std::size_t ensemble_runs = 1;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string member_case, member_output;
  app.add_option("--runs", ensemble_runs,
                 "an ensemble of independent runs (seeds run.seed, run.seed + 1, ...) merged into one report, "
                 "errors from the run-to-run spread")
      ->check(gw::config::positive_number());
  app.add_option("--jobs", jobs, "--runs: member runs at once (default: number of cores; one per rank under mpirun)")
      ->check(gw::config::positive_number());
  app.add_option("--member", member_case, "internal: run one ensemble member case file (worker process)");
  app.add_option("--member-output", member_output, "internal: output directory of --member");
  bool check_errors = false;
  app.add_flag("--check-errors", check_errors,
               "with --runs R (R >= 6): check each run's error bars against the scatter between the runs; exit 5 if "
               "packing fraction, temperature or nT over the bed falls outside its pass band");
  std::string emit_slurm_dir, collect_dir;
  app.add_option("--emit-slurm", emit_slurm_dir,
                 "with --runs: write the member cases and a Slurm array job (DIR/submit.sbatch) instead of running");
  app.add_option("--collect", collect_dir, "build the report of an ensemble emitted by --emit-slurm DIR from its "
                                           "members' outputs");
  bool member_comparison = false;
  app.add_flag("--member-comparison", member_comparison,
               "internal: one comparison of a series into --member-output (worker process under mpirun)");

  return gw::config::run_main(app, argc, argv, [&]() -> int {
    if (app.count("--stop-at") > 0) gw::compare::check_stop_at(stop_at);
    if (!member_case.empty()) {
      if (member_output.empty()) throw gw::InputError("--member needs --member-output");
      gw::studies::run_ensemble_member(member_case, member_output, stop_at);
      return 0;
    }
    auto pipeline_options = [&](const Planned& p) {
      gw::compare::PipelineOptions opt;
      opt.output_dir = p.dir;
      opt.command_line = gw::join_command_line(argc, argv);
      opt.check = check;
      opt.resume = resume;
      opt.stop_at = stop_at;
      return opt;
    };
    if (member_comparison) {
      if (member_output.empty()) throw gw::InputError("--member-comparison needs --member-output");
      const Planned p{std::filesystem::path(member_output).filename().string(), member_output, common.case_name,
                      {}, common.load_case()};
      auto opt = pipeline_options(p);
      opt.progress = false;
      write_summary(outcome_of(p, gw::compare::run_case(p.resolved, opt)));
      return 0;
    }
    gw::runs::Cluster cluster;  // MPI when started by mpirun with several ranks
    if (cluster.worker()) return cluster.serve();
    if (!collect_dir.empty()) {
      const auto report = gw::studies::collect_ensemble(collect_dir, gw::join_command_line(argc, argv));
      std::cout << "== " << report.case_name << "\n" << gw::compare::terminal_table(report) << std::flush;
      return report.checked && report.has_tolerances() && !report.passed() ? exit_check_failed : 0;
    }
    const bool ensemble = app.count("--runs") > 0;
    if (!emit_slurm_dir.empty() && !ensemble)
      throw gw::InputError("--emit-slurm " + emit_slurm_dir + ": needs --runs R (the members to emit)");
    if (ensemble && !t0_list.empty())
      throw gw::InputError(fmt::format("--runs {} with --T0 {}: an ensemble is of one case; run one "
                                       "compare --runs per temperature",
                                       ensemble_runs, fmt::join(t0_list, ",")));
    // The pass band comes from the runs themselves (a t quantile with R - 1 degrees of freedom):
    // with fewer than 6 runs it is too wide to find anything (3 runs: [0, 350]).
    if (check_errors && (!ensemble || ensemble_runs < 6))
      throw gw::InputError(fmt::format("--check-errors needs --runs R with R >= 6 (the scatter of the runs is what "
                                       "their errors are checked against; 12 or more narrow the pass band to about "
                                       "[0.65, 1.5]){}",
                                       ensemble ? fmt::format("; --runs is {}", ensemble_runs) : ""));
    if (ensemble && all)
      throw gw::InputError(fmt::format("--runs {} with --all: an ensemble is of one case; give --case", ensemble_runs));
    // Each value is one run into <output>/<case>-T0-<value>: a repeated value (30,30 or 30,30.0)
    // would run the same case twice, the second run overwriting the first.
    for (std::size_t i = 0; i < t0_list.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (same_number(t0_list[i], t0_list[j]))
          throw gw::InputError(fmt::format(
              "--T0 {}: {}; give each temperature once", fmt::join(t0_list, ","),
              t0_list[i] == t0_list[j] ? t0_list[i] + " is given twice"
                                       : t0_list[j] + " and " + t0_list[i] + " are the same temperature"));
    std::vector<std::string> case_names;
    if (all) {
      for (const auto& name : gw::config::list_cases())
        if (gw::config::load_case(name).info.check) case_names.push_back(name);
      if (case_names.empty()) throw gw::InputError("--all: no shipped case is marked check = true");
    } else {
      case_names.push_back(common.case_name);
    }

    std::vector<std::string> extra;
    if (!closures.empty()) extra.push_back(gw::config::closures_override(closures));

    bool errors_inconsistent = false;
    std::vector<Planned> planned;
    for (const auto& name : case_names) {
      std::vector<Run> runs;
      if (t0_list.empty()) {
        runs.push_back({"", {}});
      } else {
        for (const auto& t : t0_list) runs.push_back({"-T0-" + t, {"drive.temperature=" + t}});
      }
      for (const auto& run : runs) {
        auto sets = common.overrides();
        sets.insert(sets.end(), extra.begin(), extra.end());
        sets.insert(sets.end(), run.sets.begin(), run.sets.end());
        if (long_run) {
          // --long is an override like any other, so the resolved case records it.
          const auto base = gw::config::load_case(name, sets);
          sets.push_back(fmt::format("run.duration={:.17g}", base.run.long_duration));
        }
        auto c = gw::config::load_case(name, sets);
        // The resolved case's name, never the --case text: that may be a path to a case file.
        const std::string label = c.info.name + run.suffix;
        planned.push_back({label, std::filesystem::path(common.output) / label, name, sets, std::move(c)});
      }
    }

    std::vector<Outcome> outcomes;
    if (cluster.active() && planned.size() > 1 && !ensemble) {
      // One member process per comparison, spread over the ranks; the same run_case as below.
      SeriesFlags flags{check, resume, stop_at};
      outcomes = run_series_members(planned, gw::runs::self_command(argv[0], common.log_level), flags);
      for (const auto& o : outcomes) std::cout << "== " << o.label << " (" << o.dir << ")\n" << o.table << std::flush;
    } else {
      for (const auto& p : planned) {
        const auto opt = pipeline_options(p);
        gw::compare::Report report;
        if (ensemble) {
          // Members always resume their own checkpoints; --resume changes nothing here.
          gw::studies::EnsembleOptions eo;
          eo.command = gw::runs::self_command(argv[0], common.log_level);
          eo.jobs = jobs;
          eo.pipeline = opt;
          if (!emit_slurm_dir.empty()) {
            const auto script = gw::studies::emit_slurm(p.resolved, ensemble_runs, eo, emit_slurm_dir);
            std::cout << "sbatch " << script.string() << "   # then: compare --collect " << emit_slurm_dir << "\n";
            return 0;
          }
          report = gw::studies::run_compare_ensemble(p.resolved, ensemble_runs, eo);
          if (check_errors && !report.errors_consistent()) errors_inconsistent = true;
        } else {
          report = gw::compare::run_case(p.resolved, opt);
        }
        outcomes.push_back(outcome_of(p, report));
        std::cout << "== " << p.label << " (" << p.dir.string() << ")\n" << outcomes.back().table << std::flush;
      }
    }

    if (errors_inconsistent)
      std::cerr << "compare: the runs scatter beyond their error bars (see \"error bars:\" above and report.md)\n";
    if (!check) return errors_inconsistent ? exit_errors_inconsistent : 0;
    bool ok = true, all_have_tolerances = true;
    if (outcomes.size() > 1) {
      std::cout << "\nsummary:\n";
      for (const auto& o : outcomes) {
        std::cout << fmt::format("  {:<32} {}\n", o.label, o.verdict);
      }
    }
    for (const auto& o : outcomes) {
      if (!o.has_tolerances) {
        all_have_tolerances = false;
        std::cerr << "compare: " << o.label << " declares no tolerances: --check checked nothing\n";
      } else if (!o.passed) {
        ok = false;
        std::cerr << "compare: check failed for " << o.label << ":\n" << o.failures;
      }
    }
    if (!ok) return exit_check_failed;
    if (errors_inconsistent) return exit_errors_inconsistent;
    return all_have_tolerances ? 0 : exit_no_tolerances;
  });
}
