#include <gtest/gtest.h>

#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/provenance.hpp"
#include "gw/common/version.hpp"

TEST(Log, AcceptsKnownLevelsAndRejectsOthers) {
  EXPECT_NO_THROW(gw::log::set_level("debug"));
  EXPECT_NO_THROW(gw::log::set_level("off"));
  EXPECT_THROW(gw::log::set_level("loud"), gw::InputError);
  gw::log::set_level("info");
}

TEST(Provenance, CarriesVersionCommitAndTime) {
  auto p = gw::make_provenance("particles", "simulate");
  EXPECT_EQ(p.version, gw::version());
  EXPECT_FALSE(p.git_commit.empty());
  ASSERT_EQ(p.created.size(), 20u);
  EXPECT_EQ(p.created.back(), 'Z');
  const char* argv[] = {"compare", "--case", "a b"};
  EXPECT_EQ(gw::join_command_line(3, argv), "compare --case 'a b'");
}
