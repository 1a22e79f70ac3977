#pragma once
// The members of a study (gw/studies/plan.hpp) as separate processes: this program again with
// --member (the HDF5 library is not thread-safe), at most a number at once; a member whose done
// marker matches its case is skipped, so an interrupted study resumes.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "gw/studies/plan.hpp"

namespace gw::studies {

/// A member is complete when its marker file exists (written after all its outputs) and holds the
/// member's resolved case but for its continuum and check sections (a rerun with other particle
/// parameters does not reuse old outputs; one with other closures or walls reuses them).
bool member_done(const Member& m);
std::filesystem::path done_marker(const Member& m);

/// Runs one member in this process (what a worker process does): run_case (thermal) or
/// run_vibrated_member with `fields` ("z" | "xz", vibrated only) into its output directory, then
/// the marker. Used by `scaling --member`.
void run_member(const std::filesystem::path& case_file, const std::filesystem::path& output_dir,
                const std::string& fields = "z");

struct RunOptions {
  std::vector<std::string> command;  // worker command; "--member <case> --member-output <dir>" is appended
  int jobs = 1;                      // at most this many worker processes at once
  bool progress = true;              // progress line on a terminal (silent in CI)
};

/// The worker command of the running program: its executable (/proc/self/exe, else `argv0`),
/// with `--log-level <log_level>` unless that is the default "info".
std::vector<std::string> worker_command(const char* argv0, const std::string& log_level);

/// Runs every member not yet done as a separate process (posix_spawn + waitpid), at most
/// options.jobs at once; each worker's stdout/stderr go to <output_dir>/log.txt. Returns the
/// number of members run (skipped ones excluded). Throws gw::Error naming the failed members and
/// their logs; on Ctrl-C the workers are stopped (they write nothing half-done) and it throws.
std::size_t run_members(const Plan& plan, const RunOptions& options);

}  // namespace gw::studies
