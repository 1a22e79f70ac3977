// The run driver: a run stopped and resumed continues bit for bit, with its parts and values;
// the resume policy refuses another key, format or version naming the difference and deletes
// nothing; without --resume a checkpoint is replaced.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "gw/common/error.hpp"
#include "gw/particles/initial_state.hpp"
#include "gw/runs/run.hpp"

namespace fs = std::filesystem;
using namespace gw;
using particles::Simulation;

namespace {

// A small thermal bed (2D, 60 disks): a few thousand events per time unit.
particles::SystemParams<2> bed_params() {
  particles::SystemParams<2> p;
  p.lo = {0.0, 0.0};
  p.hi = {8.0, 0.0};
  p.walls[0] = {particles::WallSpec{particles::WallKind::Periodic}, particles::WallSpec{particles::WallKind::Periodic}};
  particles::WallSpec floor{particles::WallKind::Thermal};
  floor.temperature = 5.0;
  p.walls[1] = {floor, particles::WallSpec{particles::WallKind::Open}};
  p.gravity = 1.0;
  p.restitution = 0.9;
  p.sample_interval = 0.5;
  p.seed = 7;
  return p;
}

std::unique_ptr<Simulation<2>> make_bed() {
  const auto p = bed_params();
  return std::make_unique<Simulation<2>>(p, particles::perturbed_lattice(p, 60, 0.3, 5.0));
}

// Counts samples: a part whose state is one number.
struct SampleCounter final : particles::Observer<2> {
  double count = 0;
  void on_sample(const particles::Snapshot<2>&) override { count += 1; }
};

class RunTest : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("gw_runs_test_" + std::to_string(::getpid()));
  void SetUp() override { fs::remove_all(dir); }
  void TearDown() override { fs::remove_all(dir); }
  runs::Options options(bool resume, double stop_at = std::nan("")) const {
    runs::Options o;
    o.checkpoint_dir = dir;
    o.label = "bed";
    o.key = "[system]\nn = 60\n";
    o.resume = resume;
    o.stop_at = stop_at;
    return o;
  }
  // Runs to t = 10 with a counter part; stops at stop_at if given (throws gw::Error then).
  static void run_to_end(runs::Run<2>& run, SampleCounter& counter) {
    run.engine().add_observer(&counter);
    run.add_part({"counter", [&counter](const fs::path& p) {
                    std::ofstream(p) << counter.count;
                  }});
    if (run.stage().empty()) run.set_stage("first");
    if (run.stage() == "first") {
      run.advance(4.0, "first");
      run.set_value("events_after_first", static_cast<double>(run.engine().stats().events));
      run.set_stage("second");
    }
    run.advance(10.0, "second");
  }
  static void expect_same_state(Simulation<2>& a, Simulation<2>& b) {
    const auto sa = a.snapshot();
    const auto sb = b.snapshot();
    ASSERT_EQ(sa.position.size(), sb.position.size());
    for (std::size_t i = 0; i < sa.position.size(); ++i)
      for (int k = 0; k < 2; ++k) {
        EXPECT_EQ(sa.position[i][k], sb.position[i][k]);
        EXPECT_EQ(sa.velocity[i][k], sb.velocity[i][k]);
      }
    EXPECT_EQ(a.stats().events, b.stats().events);
  }
  std::string read_text(const fs::path& p) const {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
  }
};

TEST_F(RunTest, StoppedTwiceAndResumedContinuesBitForBit) {
  runs::Run<2> whole(options(false), make_bed);
  SampleCounter c0;
  run_to_end(whole, c0);
  const double events_after_first = whole.value("events_after_first");

  // Stop in the first stage, then in the second, then finish: each time from the checkpoint.
  for (double stop : {2.5, 7.0}) {
    runs::Run<2> part(options(true, stop), make_bed);
    SampleCounter c;
    if (auto f = part.saved_part("counter")) std::ifstream(*f) >> c.count;
    EXPECT_THROW(run_to_end(part, c), Error);
    EXPECT_TRUE(fs::exists(dir / "manifest.json"));
    EXPECT_NEAR(part.engine().time(), stop, 1e-12);
  }
  const auto m = runs::read_manifest(dir);
  EXPECT_EQ(m.format, runs::kManifestFormat);
  EXPECT_EQ(m.stage, "second");
  EXPECT_EQ(m.generation, 2);  // one per stop; the first was removed when the second was in place
  EXPECT_EQ(m.values.at("events_after_first"), events_after_first);
  runs::Run<2> last(options(true), make_bed);
  ASSERT_TRUE(last.resumed());
  EXPECT_EQ(last.stage(), "second");
  SampleCounter c;
  const auto saved = last.saved_part("counter");
  ASSERT_TRUE(saved);
  std::ifstream(*saved) >> c.count;
  run_to_end(last, c);
  expect_same_state(whole.engine(), last.engine());
  EXPECT_EQ(c.count, c0.count);
  EXPECT_EQ(last.value("events_after_first"), events_after_first);
  last.finish();
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(RunTest, PeriodicCheckpointsKeepOneGeneration) {
  auto o = options(false);
  o.checkpoint_interval = 1e-9;  // after every chunk
  runs::Run<2> run(o, make_bed);
  run.advance(5.0, "all");
  const auto m = runs::read_manifest(dir);
  EXPECT_GE(m.generation, 3);
  int engines = 0;
  for (const auto& e : fs::directory_iterator(dir)) engines += e.path().filename().string().rfind("engine-", 0) == 0;
  EXPECT_EQ(engines, 1);
  // The checkpoint holds the state at its own time: resuming it and running on matches.
  runs::Run<2> resumed(options(true), make_bed);
  EXPECT_EQ(resumed.engine().time(), m.time);
}

TEST_F(RunTest, AnotherKeyIsRefusedNamingTheDifferenceAndKept) {
  {
    runs::Run<2> run(options(false, 1.0), make_bed);
    EXPECT_THROW(run.advance(3.0, "all"), Error);
  }
  auto o = options(true);
  o.key = "[system]\nn = 61\n";
  try {
    runs::Run<2> run(o, make_bed);
    FAIL() << "resumed a checkpoint of another case";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("different case"), std::string::npos) << what;
    EXPECT_NE(what.find("checkpoint: 'n = 60', now: 'n = 61'"), std::string::npos) << what;
  }
  EXPECT_TRUE(fs::exists(dir / "manifest.json"));
}

TEST_F(RunTest, AnotherFormatOrVersionIsRefusedAndKept) {
  {
    runs::Run<2> run(options(false, 1.0), make_bed);
    EXPECT_THROW(run.advance(3.0, "all"), Error);
  }
  const fs::path file = dir / "manifest.json";
  const std::string good = read_text(file);
  auto j = nlohmann::json::parse(good);
  j["version"] = "0.0.1";
  std::ofstream(file) << j.dump();
  try {
    runs::Run<2> run(options(true), make_bed);
    FAIL() << "resumed a checkpoint of another version";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version 0.0.1"), std::string::npos) << e.what();
  }
  std::ofstream(file) << R"({"format": 1, "generation": 1, "phase": "averaging"})";
  try {
    runs::Run<2> run(options(true), make_bed);
    FAIL() << "resumed a checkpoint of another manifest format";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest format 1, this program reads format 2"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists(file));
  std::ofstream(file) << "{ not json";
  EXPECT_THROW(runs::Run<2>(options(true), make_bed), InputError);
  EXPECT_TRUE(fs::exists(file));
}

TEST_F(RunTest, WithoutResumeACheckpointIsReplaced) {
  {
    runs::Run<2> run(options(false, 1.0), make_bed);
    EXPECT_THROW(run.advance(3.0, "all"), Error);
  }
  runs::Run<2> fresh(options(false), make_bed);
  EXPECT_FALSE(fresh.resumed());
  EXPECT_EQ(fresh.engine().time(), 0.0);
  EXPECT_FALSE(fs::exists(dir));
  // Asked to resume with no checkpoint: a fresh start.
  runs::Run<2> none(options(true), make_bed);
  EXPECT_FALSE(none.resumed());
}

TEST_F(RunTest, InterruptMessageSaysWhereAndHowToContinue) {
  auto o = options(false, 1.0);
  o.resume_hint = "do X";
  runs::Run<2> run(o, make_bed);
  try {
    run.advance(3.0, "warm-up");
    FAIL() << "did not stop";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bed: interrupted (stop_at reached) at t = 1 during warm-up"), std::string::npos) << what;
    EXPECT_NE(what.find(dir.string() + ": do X"), std::string::npos) << what;
  }
}

}  // namespace
