#include "gw/common/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include <fmt/format.h>

#include "gw/common/error.hpp"
#include "gw/common/provenance.hpp"

namespace gw {

namespace {

/// The holder's record on one line: "pid 12, host h, started ..., command ...".
std::string read_record(int fd) {
  std::string text;
  char buf[4096];
  off_t at = 0;
  for (ssize_t n; (n = ::pread(fd, buf, sizeof buf, at)) > 0; at += n) text.append(buf, static_cast<std::size_t>(n));
  while (!text.empty() && text.back() == '\n') text.pop_back();
  std::string line;
  for (char ch : text) line += ch == '\n' ? std::string(", ") : std::string(1, ch);
  return line;
}

/// This process's argv joined by spaces (worker processes included, whatever started them).
std::string own_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string args((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!args.empty() && args.back() == '\0') args.pop_back();
  for (char& ch : args)
    if (ch == '\0') ch = ' ';
  return args.empty() ? "?" : args;
}

}  // namespace

OutputLock::OutputLock(const std::filesystem::path& dir) {
  const auto file = dir / ".lock";
  // Close-on-exec: worker processes must not inherit (and so prolong) the lock.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(fmt::format("cannot open the lock file '{}': {}", file.string(), std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = err == EWOULDBLOCK ? read_record(fd_) : std::string();
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) throw Error(fmt::format("cannot lock '{}': {}", file.string(), std::strerror(err)));
    throw Error(fmt::format("output directory '{}' is in use by another run ({}); wait for it to finish or use "
                            "another --output",
                            dir.string(), holder.empty() ? "no details recorded yet" : holder));
  }
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  const std::string text =
      fmt::format("pid {}\nhost {}\nstarted {}\ncommand {}\n", ::getpid(), host, utc_now_iso8601(), own_command_line());
  // Informational only (the flock is the lock): a failed write does not stop the run.
  [[maybe_unused]] const bool recorded =
      ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size());
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace gw
