#include "gw/studies/workers.hpp"

#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/runs/members.hpp"
#include "gw/studies/vibrated.hpp"

namespace gw::studies {
namespace fs = std::filesystem;

namespace {

/// The resolved case, plus what a vibrated member coarse-grains (it is not part of the case).
std::string marker_text(const config::Case& c, const std::string& fields) {
  std::string t = config::to_toml(c);
  if (c.drive.type == config::DriveType::vibration) t += "# member fields: " + fields + "\n";
  return t;
}

/// Whether a done marker's case ran the same particles as `c`: equal but for the continuum and
/// check sections, which the particle outputs do not depend on (the study's report takes both
/// from the reference case). So a study rerun with other closures or another wall condition
/// reuses its runs and only analyses again.
bool same_particles(const std::string& marker, const config::Case& c, const std::string& fields) {
  if (c.drive.type == config::DriveType::vibration && !marker.ends_with("# member fields: " + fields + "\n"))
    return false;
  try {
    config::Case ran = config::parse_case(marker, "done");
    ran.continuum = c.continuum;
    ran.check = c.check;
    ran.info = c.info;  // the file name the marker is parsed as is not the member's
    return ran == c;
  } catch (const InputError&) {
    return false;  // a marker of another version of the schema: run again
  }
}

}  // namespace

fs::path done_marker(const Member& m) { return m.output_dir / "done"; }
bool member_done(const Member& m) {
  // The marker holds the resolved case it was run with: outputs of other parameters (an earlier
  // study in the same directory) do not count as done.
  std::ifstream in(done_marker(m));
  if (!in) return false;
  if (m.vibrated ? !(fs::exists(m.output_dir / "fields.h5") && fs::exists(m.output_dir / "member.json"))
                 : !fs::exists(m.output_dir / "particles.h5"))
    return false;
  std::ostringstream text;
  text << in.rdbuf();
  return same_particles(text.str(), m.resolved, m.vibrated ? m.fields : "z");
}

void run_member(const fs::path& case_file, const fs::path& output_dir, const std::string& fields) {
  const config::Case c = config::load_case_file(case_file);
  if (c.drive.type == config::DriveType::vibration) {
    VibratedRunOptions vo;
    vo.fields = member_fields_from_string(fields, "--member-fields");
    run_vibrated_member(c, output_dir, vo);  // resumes from its checkpoint
    write_text_atomically(output_dir / "done", marker_text(c, fields));
    return;
  }
  compare::PipelineOptions o;
  o.output_dir = output_dir;
  o.program = "scaling";
  o.command_line = "scaling --member " + case_file.string() + " --member-output " + output_dir.string();
  o.check = false;
  o.progress = false;
  o.resume = true;  // a member interrupted mid-run continues from its checkpoint (same case only)
  o.resume_hint = "run the same scaling command again to continue";  // scaling itself takes no --resume
  compare::run_case(c, o);
  write_text_atomically(output_dir / "done", config::to_toml(c));
}

// ---- Worker processes ---------------------------------------------------------------------------

std::vector<std::string> worker_command(const char* argv0, const std::string& log_level) {
  return runs::self_command(argv0, log_level);
}

std::size_t run_members(const Plan& plan, const RunOptions& options) {
  if (options.command.empty()) throw Error("run_members: no worker command");
  std::vector<runs::MemberJob> jobs;
  for (const auto& m : plan.members) {
    if (member_done(m)) {
      log::info("scaling: {} already complete, skipped ({})", m.label, m.output_dir.string());
      continue;
    }
    runs::MemberJob job;
    job.label = m.label;
    job.argv = options.command;
    job.argv.insert(job.argv.end(), {"--member", m.case_file.string(), "--member-output", m.output_dir.string()});
    if (m.vibrated) job.argv.insert(job.argv.end(), {"--member-fields", m.fields});
    job.log = m.output_dir / "log.txt";
    job.cost = scaling::relative_cost(m.system, plan.reference_system);
    job.complete = [&m] { return member_done(m); };
    jobs.push_back(std::move(job));
  }
  runs::MemberRunOptions ro;
  ro.program = "scaling";
  ro.jobs = options.jobs;
  ro.progress = options.progress;
  runs::run_member_jobs(jobs, ro);
  return jobs.size();
}

}  // namespace gw::studies
