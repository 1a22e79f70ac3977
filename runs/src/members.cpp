#include "gw/runs/members.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <numeric>
#include <thread>

#include <fmt/format.h>

#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/progress.hpp"

#ifdef GW_HAVE_MPI
// The C API only: Open MPI's and MPICH's deprecated C++ bindings need a library of their own.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

extern char** environ;

namespace gw::runs {
namespace fs = std::filesystem;

namespace {

constexpr auto poll_interval = std::chrono::milliseconds(20);
// A member that could not be started, or that a worker rank refused because it was interrupted.
constexpr int status_not_started = -1;

constexpr const char* parent_variable = "GW_MEMBER_PARENT";

/// This process's environment plus GW_MEMBER_PARENT=<our pid> (replacing an inherited one), which
/// tells the member whose death should stop it (stop_with_parent).
std::vector<std::string> member_environment() {
  std::vector<std::string> env;
  const std::string prefix = std::string(parent_variable) + "=";
  for (char** e = environ; e && *e; ++e)
    if (std::strncmp(*e, prefix.c_str(), prefix.size()) != 0) env.emplace_back(*e);
  env.push_back(prefix + std::to_string(getpid()));
  return env;
}

/// Starts argv with stdout and stderr into `log`; 0 if it could not be started (the reason is
/// written to the log, which is where the user looks for a failed member's story).
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  std::error_code ec;
  fs::create_directories(log.parent_path(), ec);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::vector<std::string> env = member_environment();
  std::vector<char*> envp;
  for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc = argv.empty() ? EINVAL : posix_spawn(&pid, args[0], &actions, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc == 0) return pid;
  if (std::FILE* f = std::fopen(log.c_str(), "a")) {
    std::fprintf(f, "cannot start worker '%s': %s\n", argv.empty() ? "" : argv[0].c_str(), std::strerror(rc));
    std::fclose(f);
  }
  return 0;
}

bool exited_cleanly(int status) { return status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string describe_status(int status) {
  if (status < 0) return "not started";
  if (WIFEXITED(status)) return fmt::format("exit code {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return "stopped";
}

/// Runs one member to its end in the foreground of a worker rank; on Ctrl-C / SIGTERM it is
/// stopped with SIGTERM (it checkpoints) and waited for.
[[maybe_unused]] int run_in_foreground(const std::vector<std::string>& argv, const fs::path& log) {
  if (interrupted()) return status_not_started;
  const pid_t pid = spawn(argv, log);
  if (pid == 0) return status_not_started;
  bool stopping = false;
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return status;
    if (r < 0) return status_not_started;
    if (interrupted() && !stopping) {
      kill(pid, SIGTERM);
      stopping = true;
    }
    std::this_thread::sleep_for(poll_interval);
  }
}

Cluster* g_cluster = nullptr;

// ---- Messages between the dispatcher (rank 0) and the workers ------------------------------------
// job:    "<index>\0<log>\0<argv[0]>\0<argv[1]>..."   (rank 0 -> worker)
// stop:   empty                                        (rank 0 -> worker: no more members)
// result: int[2] {index, wait status}                  (worker -> rank 0; index -1: ready)
[[maybe_unused]] constexpr int tag_job = 1;
[[maybe_unused]] constexpr int tag_stop = 2;
[[maybe_unused]] constexpr int tag_result = 3;

[[maybe_unused]] std::string encode_job(std::size_t index, const MemberJob& job) {
  std::string m = std::to_string(index);
  m += '\0';
  m += job.log.string();
  for (const auto& a : job.argv) {
    m += '\0';
    m += a;
  }
  return m;
}

struct DecodedJob {
  int index = -1;
  fs::path log;
  std::vector<std::string> argv;
};

[[maybe_unused]] DecodedJob decode_job(const std::string& m) {
  std::vector<std::string> parts;
  std::size_t pos = 0;
  while (true) {
    const std::size_t z = m.find('\0', pos);
    parts.push_back(m.substr(pos, z == std::string::npos ? std::string::npos : z - pos));
    if (z == std::string::npos) break;
    pos = z + 1;
  }
  if (parts.size() < 3) throw Error("members: malformed job message from rank 0");
  DecodedJob d;
  d.index = std::stoi(parts[0]);
  d.log = parts[1];
  d.argv.assign(parts.begin() + 2, parts.end());
  return d;
}

/// The dispatcher: local member processes, and under MPI the worker ranks, fed from one queue.
class Dispatcher {
 public:
  Dispatcher(const std::vector<MemberJob>& jobs, const MemberRunOptions& o, Cluster* cluster)
      : jobs_(jobs), o_(o), cluster_(cluster && cluster->active() ? cluster : nullptr),
        // Under MPI rank 0 runs one member beside dispatching, like every other rank.
        slots_(cluster_ ? 1 : std::max(1, o.jobs)), show_(o.progress && Progress::terminal_wanted()) {
    const auto order = start_order(jobs);
    pending_.assign(order.begin(), order.end());
  }

  void run() {
    install_interrupt_handler();
    start_ = std::chrono::steady_clock::now();
    while (!finished()) {
      bool busy = start_local();
      busy |= poll_workers();
      busy |= reap_local();
      if (interrupted() && !stopping_) {
        for (const auto& [pid, index] : local_) kill(pid, SIGTERM);  // only our own members
        stopping_ = true;
        name_running();
      }
      status_line();
      if (!busy) std::this_thread::sleep_for(poll_interval);
    }
    if (show_) std::fprintf(stderr, "\n");
    if (interrupted())
      throw Error(fmt::format("{}: interrupted; completed members are kept, rerun the same command to resume",
                              o_.program));
    if (!failed_.empty()) {
      std::string list;
      for (const auto& f : failed_) list += "\n  " + f;
      throw Error(fmt::format("{}: {} of {} members failed:{}\nthe others are kept; after a fix, rerun the same "
                              "command: finished members are skipped, interrupted ones resume their checkpoints",
                              o_.program, failed_.size(), jobs_.size(), list));
    }
  }

 private:
  const std::vector<MemberJob>& jobs_;
  const MemberRunOptions& o_;
  Cluster* cluster_;
  int slots_;
  bool show_;
  std::deque<std::size_t> pending_;
  std::map<pid_t, std::size_t> local_;
  std::map<int, std::size_t> remote_;  // rank -> member it runs
  std::vector<std::string> failed_;
  std::size_t done_ = 0;
  int workers_stopped_ = 0;  // worker ranks sent home
  bool stopping_ = false;
  std::chrono::steady_clock::time_point start_;

  bool dispatching() const { return !interrupted() && !pending_.empty(); }

  bool finished() const {
    if (dispatching() || !local_.empty() || !remote_.empty()) return false;
    return cluster_ == nullptr || cluster_->released();
  }

  bool start_local() {
    bool started = false;
    while (dispatching() && static_cast<int>(local_.size()) < slots_) {
      const std::size_t i = pending_.front();
      pending_.pop_front();
      const pid_t pid = spawn(jobs_[i].argv, jobs_[i].log);
      started = true;
      if (pid == 0) {
        record(i, status_not_started, "rank 0");
        continue;
      }
      local_[pid] = i;
      log::info("{}: started {}", o_.program, jobs_[i].label);
    }
    return started;
  }

  bool reap_local() {
    bool any = false;
    for (auto it = local_.begin(); it != local_.end();) {
      int status = 0;
      const pid_t r = waitpid(it->first, &status, WNOHANG);
      if (r == 0) {
        ++it;
        continue;
      }
      const std::size_t i = it->second;
      it = local_.erase(it);
      record(i, r < 0 ? status_not_started : status, cluster_ ? "rank 0" : "");
      any = true;
    }
    return any;
  }

  void record(std::size_t i, int status, const std::string& where) {
    ++done_;
    const MemberJob& job = jobs_[i];
    if (exited_cleanly(status) && job.complete && job.complete()) {
      log::info("{}: {} complete", o_.program, job.label);
      return;
    }
    const std::string how = exited_cleanly(status) ? "exited without its outputs" : describe_status(status);
    failed_.push_back(fmt::format("{} ({}{}; see {})", job.label, how, where.empty() ? "" : ", " + where,
                                  job.log.string()));
  }

  /// Answers every worker rank that reported: records its member, hands it the next one or
  /// sends it home.
  bool poll_workers() {
#ifdef GW_HAVE_MPI
    if (!cluster_ || cluster_->released()) return false;
    bool any = false;
    while (true) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, tag_result, MPI_COMM_WORLD, &flag, &st);
      if (!flag) break;
      int msg[2] = {-1, 0};
      MPI_Recv(msg, 2, MPI_INT, st.MPI_SOURCE, tag_result, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      const int rank = st.MPI_SOURCE;
      any = true;
      if (msg[0] >= 0) {
        remote_.erase(rank);
        record(static_cast<std::size_t>(msg[0]), msg[1], fmt::format("rank {}", rank));
      }
      if (dispatching()) {
        const std::size_t i = pending_.front();
        pending_.pop_front();
        const std::string m = encode_job(i, jobs_[i]);
        MPI_Send(m.data(), static_cast<int>(m.size()), MPI_CHAR, rank, tag_job, MPI_COMM_WORLD);
        remote_[rank] = i;
        log::info("{}: started {} on rank {}", o_.program, jobs_[i].label, rank);
      } else {
        MPI_Send(nullptr, 0, MPI_CHAR, rank, tag_stop, MPI_COMM_WORLD);
        if (++workers_stopped_ == cluster_->size() - 1) cluster_->workers_released();
      }
    }
    return any;
#else
    return false;
#endif
  }

  /// On Ctrl-C / SIGTERM: which members were running, where, and their logs, said at once. When
  /// a rank dies, mpirun aborts the job: it sends this rank SIGTERM and SIGKILL a second later,
  /// so this line is all that names the members the dead rank ran.
  void name_running() const {
    std::string list;
    for (const auto& [pid, i] : local_)
      list += fmt::format("\n  {} ({}see {})", jobs_[i].label, cluster_ ? "rank 0; " : "", jobs_[i].log.string());
    for (const auto& [rank, i] : remote_)
      list += fmt::format("\n  {} (rank {}; see {})", jobs_[i].label, rank, jobs_[i].log.string());
    if (list.empty()) return;
    log::warn("{}: interrupted; members still running (a rerun resumes each from its last checkpoint):{}",
              o_.program, list);
  }

  void status_line() {
    if (!show_) return;
    std::string names;
    for (const auto& [pid, i] : local_) names += (names.empty() ? "" : ", ") + jobs_[i].label;
    for (const auto& [rank, i] : remote_) names += (names.empty() ? "" : ", ") + jobs_[i].label;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "\r%s: %zu/%zu members done, running: %s, %.0f s   ", o_.program.c_str(), done_,
                 jobs_.size(), names.empty() ? "-" : names.c_str(), s);
    std::fflush(stderr);
  }
};

}  // namespace

std::vector<std::size_t> start_order(const std::vector<MemberJob>& jobs) {
  std::vector<std::size_t> order(jobs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return jobs[a].cost > jobs[b].cost; });
  return order;
}

void stop_with_parent() {
  static bool done = false;
  if (done) return;
  done = true;
  const char* v = std::getenv(parent_variable);
  if (!v || !*v) return;
  char* end = nullptr;
  const long parent = std::strtol(v, &end, 10);
  if (*end != '\0' || parent <= 1) return;
#ifdef __linux__
  prctl(PR_SET_PDEATHSIG, SIGTERM);
#endif
  // The parent may have died before the request: then this process was already handed to another.
  if (getppid() != static_cast<pid_t>(parent)) {
    log::warn("the process that started this member (pid {}) is gone: stopping", parent);
    raise(SIGTERM);
  }
}

std::vector<std::string> self_command(const char* argv0, const std::string& log_level) {
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  std::vector<std::string> command = {ec ? std::string(argv0) : self.string()};
  if (log_level != "info") command.insert(command.end(), {"--log-level", log_level});
  return command;
}

void run_member_jobs(const std::vector<MemberJob>& jobs, const MemberRunOptions& options) {
  Cluster* cluster = Cluster::current();
  // The workers wait for rank 0 even with nothing to do: the loop sends them home.
  if (jobs.empty() && !(cluster && cluster->active() && !cluster->released())) return;
  Dispatcher(jobs, options, cluster).run();
}

// ---- Cluster -------------------------------------------------------------------------------------

namespace {

int env_size(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : 0;
}

}  // namespace

bool Cluster::launched() { return std::max(env_size("OMPI_COMM_WORLD_SIZE"), env_size("PMI_SIZE")) > 1; }

bool Cluster::available() {
#ifdef GW_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Cluster* Cluster::current() { return g_cluster; }

Cluster::Cluster() {
  if (!launched()) return;
#ifdef GW_HAVE_MPI
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (size_ > 1) g_cluster = this;
#else
  // Every rank would run the whole program into the same directories.
  throw Error(fmt::format("started as one of {} MPI ranks, but this build has no MPI (configure with "
                          "-DGW_MPI=ON and an MPI library installed), or run without mpirun",
                          std::max(env_size("OMPI_COMM_WORLD_SIZE"), env_size("PMI_SIZE"))));
#endif
}

Cluster::~Cluster() {
#ifdef GW_HAVE_MPI
  if (!launched()) return;
  if (rank_ == 0) release_workers();
  if (g_cluster == this) g_cluster = nullptr;
  MPI_Finalize();
#endif
}

void Cluster::release_workers() {
#ifdef GW_HAVE_MPI
  if (!active() || rank_ != 0 || released_) return;
  // No member was dispatched (the program ended, or failed, before run_member_jobs): each worker
  // has sent its "ready" and waits for an answer.
  for (int r = 1; r < size_; ++r) {
    int msg[2] = {-1, 0};
    MPI_Recv(msg, 2, MPI_INT, r, tag_result, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    MPI_Send(nullptr, 0, MPI_CHAR, r, tag_stop, MPI_COMM_WORLD);
  }
  released_ = true;
#endif
}

int Cluster::serve() {
#ifdef GW_HAVE_MPI
  install_interrupt_handler();
  int msg[2] = {-1, 0};
  MPI_Send(msg, 2, MPI_INT, 0, tag_result, MPI_COMM_WORLD);  // ready
  while (true) {
    // Polling, not a blocking probe: Open MPI spins in a blocking call, and a waiting rank must
    // leave its core to the members.
    int flag = 0;
    MPI_Status st;
    while (!flag) {
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (!flag) std::this_thread::sleep_for(poll_interval);
    }
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    std::string buffer(static_cast<std::size_t>(count), '\0');
    MPI_Recv(buffer.data(), count, MPI_CHAR, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (st.MPI_TAG == tag_stop) return 0;
    const DecodedJob job = decode_job(buffer);
    msg[0] = job.index;
    msg[1] = run_in_foreground(job.argv, job.log);
    MPI_Send(msg, 2, MPI_INT, 0, tag_result, MPI_COMM_WORLD);
  }
#else
  return 0;
#endif
}

}  // namespace gw::runs
