#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "gw/common/error.hpp"
#include "gw/common/output_lock.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("gw-test-lock-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string error_of_second_lock(const fs::path& dir) {
  try {
    gw::OutputLock second(dir);
  } catch (const gw::Error& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(OutputLock, SecondRunIsRefusedNamingTheFirstUntilItEnds) {
  const auto dir = scratch("second");
  {
    std::optional<gw::OutputLock> first;
    first.emplace(dir);
    // flock conflicts between two opens of the file even within one process.
    const std::string msg = error_of_second_lock(dir);
    EXPECT_NE(msg.find("output directory '" + dir.string() + "' is in use by another run (pid " +
                       std::to_string(::getpid()) + ", host "),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find(", command "), std::string::npos) << msg;
    EXPECT_NE(msg.find("test_common"), std::string::npos) << msg;  // this test's command line
    first.reset();
    EXPECT_EQ(error_of_second_lock(dir), "");
  }
  fs::remove_all(dir);
}

TEST(OutputLock, LockFileOfADeadRunDoesNotBlock) {
  // The kernel drops a flock when its holder exits; the file and its record stay behind.
  const auto dir = scratch("stale");
  std::ofstream(dir / ".lock") << "pid 999999999\nhost gone\nstarted 2000-01-01T00:00:00Z\ncommand compare\n";
  EXPECT_NO_THROW(gw::OutputLock lock(dir));
  fs::remove_all(dir);
}
