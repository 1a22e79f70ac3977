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

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = temporary_path_for(target);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("cannot move output into place at '" + target.string() + "': " + ec.message());
  }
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
