#include "gw/common/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

#include "gw/common/error.hpp"

namespace gw {
namespace fs = std::filesystem;

fs::path temporary_path_for(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  auto name = "." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
              std::to_string(counter++);
  return target.parent_path() / name;
}

namespace {
thread_local OutputTransaction* open_transaction = nullptr;
}

void move_into_place(const fs::path& tmp, const fs::path& target) {
  if (OutputTransaction* t = open_transaction; t && target.parent_path() == t->dir_) {
    t->staged_.emplace_back(tmp, target);
    return;
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("cannot move output into place at '" + target.string() + "': " + ec.message());
  }
}

OutputTransaction::OutputTransaction(fs::path dir) : dir_(std::move(dir)), outer_(open_transaction) {
  open_transaction = this;
}

OutputTransaction::~OutputTransaction() {
  open_transaction = outer_;
  std::error_code ec;
  for (const auto& [tmp, target] : staged_) fs::remove(tmp, ec);
}

void OutputTransaction::commit() {
  open_transaction = outer_;
  auto staged = std::move(staged_);
  staged_.clear();
  for (std::size_t k = 0; k < staged.size(); ++k) {
    std::error_code ec;
    fs::rename(staged[k].first, staged[k].second, ec);
    if (ec) {
      for (std::size_t m = k; m < staged.size(); ++m) fs::remove(staged[m].first, ec);
      throw Error("cannot move output into place at '" + staged[k].second.string() + "': " + ec.message());
    }
  }
}

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = temporary_path_for(target);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  move_into_place(tmp, target);
}

void write_text_atomically(const fs::path& target, std::string_view bytes) {
  write_atomically(target, [&](const fs::path& tmp) {
    auto fail = [&](const char* what) {
      throw Error("cannot write '" + target.string() + "': " + what + ": " + std::strerror(errno));
    };
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail("cannot create a temporary file beside it");
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        if (n == 0) errno = ENOSPC;  // a write that makes no progress: the device is full
        const int err = errno;
        ::close(fd);
        errno = err;
        fail("write failed");
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    // Delayed allocation reports a full disk only here, on some file systems.
    if (::fsync(fd) != 0) {
      const int err = errno;
      ::close(fd);
      errno = err;
      fail("flush failed");
    }
    if (::close(fd) != 0) fail("close failed");
  });
}

void ensure_writable_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw Error("output directory '" + dir.string() + "' cannot be created" +
                (ec ? ": " + ec.message() : std::string(" (a file of that name exists)")));
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw Error("output directory '" + dir.string() + "' is not writable");
  }
}

}  // namespace gw
