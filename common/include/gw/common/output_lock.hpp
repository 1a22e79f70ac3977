#pragma once
// One run per output directory: two runs writing the same files would overwrite each other's
// results and checkpoints. The lock is flock(2) on <dir>/.lock, so the kernel releases it when
// the holder exits, however it exits: a lock file left by a dead run never blocks.
#include <filesystem>

namespace gw {

class OutputLock {
 public:
  /// Takes the lock for this process and records its pid, host, start time and command line in
  /// the lock file, or throws gw::Error naming the run that holds it. `dir` must exist.
  explicit OutputLock(const std::filesystem::path& dir);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace gw
