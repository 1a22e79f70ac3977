#pragma once
// The members of a multi-run program (a scaling study, an ensemble of seeds, a series of cases)
// run as separate processes of the program itself (`<program> --member ...`): the HDF5 library is
// not thread-safe, and a process per member isolates a crash and gives each member its own log.
//
// Locally, at most `jobs` member processes run at once. Started by mpirun with more than one
// rank (a `Cluster`), the members are spread over the ranks instead: rank 0 is the dispatcher
// and hands out members one at a time, largest estimated cost first, to whichever rank asks next
// (including itself: it runs one member beside dispatching); every rank starts the member as a
// local process, exactly the command a serial run would start, so the results are the same bit
// for bit whatever the number of ranks. The output directory must be visible to every rank
// (one host, or a shared file system): the dispatcher checks each member's outputs itself.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace gw::runs {

/// One member: its process's command line and what tells that it completed.
struct MemberJob {
  std::string label;                   // names the member in progress and error messages
  std::vector<std::string> argv;       // the worker process's full command line (argv[0]: executable)
  std::filesystem::path log;           // the process's stdout and stderr
  double cost = 1.0;                   // estimated relative cost: the largest members start first
  std::function<bool()> complete;      // whether its outputs are all there (checked after it exits 0)
};

struct MemberRunOptions {
  std::string program = "members";  // prefixes messages ("scaling: 2/3 members done")
  int jobs = 1;                      // local processes at once (each rank runs one under MPI)
  bool progress = true;              // status line on a terminal (never in CI)
};

/// Runs every job, largest cost first (equal costs in the given order), locally or, inside a
/// Cluster of several ranks, over the ranks. Throws gw::Error naming every failed member and
/// its log; on Ctrl-C / SIGTERM the member processes are stopped with SIGTERM (they checkpoint
/// and write no partial result) and it throws, saying that a rerun resumes.
void run_member_jobs(const std::vector<MemberJob>& jobs, const MemberRunOptions& options);

/// The order run_member_jobs starts jobs in: indices by decreasing cost, stable.
std::vector<std::size_t> start_order(const std::vector<MemberJob>& jobs);

/// In a member process: stop (SIGTERM: checkpoint, no output) when the process that started it
/// dies, instead of running on unwatched. Without this, a member whose MPI rank is killed (mpirun
/// then aborts the job) or whose local parent is killed would keep running after the command has
/// failed, and a rerun would start a second process on the same member directory. The parent is
/// the pid run_member_jobs puts into the member's environment (GW_MEMBER_PARENT); without it (not
/// a member process) this does nothing. Linux only (prctl PR_SET_PDEATHSIG). Idempotent.
void stop_with_parent();

/// The command of a worker process of the running program: its executable (/proc/self/exe,
/// else `argv0`), with `--log-level <log_level>` unless that is the default "info".
std::vector<std::string> self_command(const char* argv0, const std::string& log_level);

/// MPI for the lifetime of a multi-run program. Constructed in main after the options are read
/// (a --member process never constructs one). It initialises MPI only when this process was
/// started by mpirun / srun with more than one rank (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
/// PMIX_SIZE above 1) and the build has MPI (GW_MPI); otherwise it does nothing and the program
/// runs its members locally. Rank 0 runs the program; every other rank only serves members
/// (serve()) until rank 0 sends it home, which it does when its run_member_jobs ends or, at the
/// latest, when the Cluster is destroyed (an error before any member ran).
class Cluster {
 public:
  Cluster();
  ~Cluster();
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  bool active() const { return size_ > 1; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Whether this rank only serves members (rank > 0 of an active cluster).
  bool worker() const { return active() && rank_ > 0; }
  /// A worker rank's life: runs the members rank 0 sends, one at a time, until told to stop.
  /// Returns the exit code for main (0; a member's failure is rank 0's to report).
  int serve();

  /// The cluster of this process, if one is active (used by run_member_jobs).
  static Cluster* current();
  /// Whether this build can run under MPI.
  static bool available();
  /// Whether the environment says this process is one of several ranks of an MPI launch.
  static bool launched();

  /// Rank 0: sends every worker that has not had one its stop message. Idempotent.
  void release_workers();
  /// Whether the workers have been sent home (by release_workers or by run_member_jobs, which
  /// sends each its stop once no member is left and then calls workers_released()).
  bool released() const { return released_; }
  void workers_released() { released_ = true; }

 private:
  int rank_ = 0;
  int size_ = 1;
  bool released_ = false;
};

}  // namespace gw::runs
