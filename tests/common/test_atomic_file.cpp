#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"

namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
fs::path scratch(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("gw-test-common-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
}  // namespace

TEST(AtomicFile, WritesText) {
  auto dir = scratch("writes");
  gw::write_text_atomically(dir / "a.txt", "hello");
  EXPECT_EQ(slurp(dir / "a.txt"), "hello");
}

TEST(AtomicFile, FailedWriteLeavesOldFileAndNoTemporary) {
  auto dir = scratch("fails");
  gw::write_text_atomically(dir / "a.txt", "good");
  EXPECT_THROW(gw::write_atomically(dir / "a.txt",
                                    [](const fs::path& tmp) {
                                      std::ofstream(tmp) << "half";
                                      throw gw::Error("interrupted");
                                    }),
               gw::Error);
  EXPECT_EQ(slurp(dir / "a.txt"), "good");
  int n = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(dir)) ++n;
  EXPECT_EQ(n, 1) << "temporary file left behind";
}

TEST(AtomicFile, UnwritableDirectoryIsAClearError) {
  auto dir = scratch("unwritable");
  std::ofstream(dir / "file") << "x";
  try {
    gw::ensure_writable_directory(dir / "file");
    FAIL() << "expected an error";
  } catch (const gw::Error& e) {
    EXPECT_NE(std::string(e.what()).find("file"), std::string::npos);
  }
}
