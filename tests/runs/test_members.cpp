// The member runner (gw/runs/members.hpp) without MPI: the start order, local processes at most
// `jobs` at once, a failed member named with its reason and log, the parent named to a member.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "gw/common/error.hpp"
#include "gw/runs/members.hpp"
#include "gw/test/scratch.hpp"

namespace fs = std::filesystem;
using gw::runs::MemberJob;

namespace {

MemberJob shell_job(const std::string& label, const std::string& script, const fs::path& dir, double cost = 1.0) {
  MemberJob j;
  j.label = label;
  j.argv = {"/bin/sh", "-c", script};
  j.log = dir / label / "log.txt";
  j.cost = cost;
  const fs::path marker = dir / label / "done";
  j.complete = [marker] { return fs::exists(marker); };
  return j;
}

std::string message_of(const std::vector<MemberJob>& jobs, int n) {
  gw::runs::MemberRunOptions o;
  o.program = "test";
  o.jobs = n;
  o.progress = false;
  try {
    gw::runs::run_member_jobs(jobs, o);
  } catch (const gw::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Members, StartOrderIsLargestCostFirstAndStable) {
  std::vector<MemberJob> jobs(5);
  const double costs[] = {1.0, 4.0, 1.0, 9.0, 4.0};
  for (std::size_t i = 0; i < jobs.size(); ++i) jobs[i].cost = costs[i];
  EXPECT_EQ(gw::runs::start_order(jobs), (std::vector<std::size_t>{3, 1, 4, 0, 2}));
}

TEST(Members, RunsEveryMemberAndChecksItsOutputs) {
  const fs::path dir = gw::test::scratch_path("gw_members");
  fs::remove_all(dir);
  std::vector<MemberJob> jobs;
  for (const std::string label : {"a", "b", "c"})
    jobs.push_back(shell_job(label, "echo " + label + " && touch " + (dir / label / "done").string(), dir));
  EXPECT_EQ(message_of(jobs, 2), "");
  for (const std::string label : {"a", "b", "c"}) {
    std::ifstream log(dir / label / "log.txt");
    std::string line;
    std::getline(log, line);
    EXPECT_EQ(line, label) << "the member's stdout goes to its log";
  }
  fs::remove_all(dir);
}

TEST(Members, FailedMembersAreNamedWithReasonAndLog) {
  const fs::path dir = gw::test::scratch_path("gw_members");
  fs::remove_all(dir);
  std::vector<MemberJob> jobs;
  jobs.push_back(shell_job("ok", "touch " + (dir / "ok" / "done").string(), dir));
  jobs.push_back(shell_job("crash", "exit 7", dir));
  jobs.push_back(shell_job("silent", "true", dir));  // exits 0 without its outputs
  const std::string m = message_of(jobs, 1);
  EXPECT_NE(m.find("2 of 3 members failed"), std::string::npos) << m;
  EXPECT_NE(m.find("crash (exit code 7; see " + (dir / "crash" / "log.txt").string() + ")"), std::string::npos) << m;
  EXPECT_NE(m.find("silent (exited without its outputs; see"), std::string::npos) << m;
  EXPECT_EQ(m.find("ok ("), std::string::npos) << m;
  EXPECT_NE(m.find("rerun the same command"), std::string::npos) << m;
  fs::remove_all(dir);
}

TEST(Members, AMemberKilledBySignalIsNamedWithTheSignal) {
  const fs::path dir = gw::test::scratch_path("gw_members");
  fs::remove_all(dir);
  const std::string m = message_of({shell_job("killed", "kill -KILL $$", dir)}, 1);
  EXPECT_NE(m.find("killed (killed by signal 9; see " + (dir / "killed" / "log.txt").string() + ")"), std::string::npos)
      << m;
  fs::remove_all(dir);
}

// A member learns its parent's pid (stop_with_parent: it stops when that process dies), replacing
// one it inherited.
TEST(Members, AMemberIsToldItsParent) {
  const fs::path dir = gw::test::scratch_path("gw_members");
  fs::remove_all(dir);
  ::setenv("GW_MEMBER_PARENT", "1", 1);
  const MemberJob j = shell_job("child", "echo $GW_MEMBER_PARENT $PPID && touch " + (dir / "child" / "done").string(), dir);
  EXPECT_EQ(message_of({j}, 1), "");
  ::unsetenv("GW_MEMBER_PARENT");
  std::ifstream log(j.log);
  std::string parent, ppid;
  log >> parent >> ppid;
  EXPECT_EQ(parent, std::to_string(::getpid()));
  EXPECT_EQ(parent, ppid);
  fs::remove_all(dir);
}

TEST(Members, AMissingExecutableIsAFailedMemberNotACrash) {
  const fs::path dir = gw::test::scratch_path("gw_members");
  fs::remove_all(dir);
  MemberJob j = shell_job("nowhere", "", dir);
  j.argv = {"/nonexistent/program"};
  const std::string m = message_of({j}, 1);
  EXPECT_NE(m.find("nowhere (not started"), std::string::npos) << m;
  std::ifstream log(j.log);
  std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("cannot start worker '/nonexistent/program'"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(Members, WithoutMpirunThereIsNoCluster) {
  if (gw::runs::Cluster::launched()) GTEST_SKIP() << "running under mpirun";
  const gw::runs::Cluster cluster;
  EXPECT_FALSE(cluster.active());
  EXPECT_FALSE(cluster.worker());
  EXPECT_EQ(gw::runs::Cluster::current(), nullptr);
}
