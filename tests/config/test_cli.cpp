// The common command line: options, --version, --help, and error handling with exit codes.
#include <stdexcept>

#include "gw/common/log.hpp"
#include "gw/common/version.hpp"
#include "gw/config/cli.hpp"
#include "test_helpers.hpp"

namespace gw::config::test {
namespace {

struct Outcome {
  int code;
  std::string out, err;
  bool ran;
};

/// Runs a tiny program built on the common options with the given arguments.
Outcome run(std::vector<std::string> args, CommonOptions& options, const std::function<int()>& body = [] { return 0; }) {
  CLI::App app{"test program", "prog"};
  add_common_options(app, options);
  args.insert(args.begin(), "/usr/bin/prog");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  bool ran = false;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int code = run_main(app, static_cast<int>(argv.size()), argv.data(), [&] {
    ran = true;
    return body();
  });
  std::string out = testing::internal::GetCapturedStdout();
  std::string err = testing::internal::GetCapturedStderr();
  return {code, out, err, ran};
}

Outcome run(std::vector<std::string> args, const std::function<int()>& body = [] { return 0; }) {
  CommonOptions options;
  return run(std::move(args), options, body);
}

TEST(Cli, VersionPrintsProgramVersionAndCommit) {
  const auto r = run({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_FALSE(r.ran);
  EXPECT_EQ(r.out, "prog " + std::string(version()) + " (" + std::string(git_commit()) + ")\n");
}

TEST(Cli, HelpExitsZeroAndListsTheCommonOptions) {
  const auto r = run({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_FALSE(r.ran);
  for (const char* opt : {"--case", "--set", "--output", "--seed", "--log-level", "--version"}) {
    EXPECT_CONTAINS(r.out, opt);
  }
}

TEST(Cli, BadOptionExitsTwoWithMessageOnStderr) {
  const auto r = run({"--bogus"});
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(r.ran);
  EXPECT_CONTAINS(r.err, "prog: error: ");
  EXPECT_CONTAINS(r.err, "--bogus");
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(run({"--seed", "minus-one"}).code, 2);
  EXPECT_EQ(run({"--seed", "-1"}).code, 2);
  EXPECT_EQ(run({"--seed", "1.5"}).code, 2);
  EXPECT_EQ(run({"--log-level", "loud"}).code, 2);
  EXPECT_EQ(run({"--set"}).code, 2);                     // missing value
  EXPECT_EQ(run({"--set", "a=1", "b=2"}).code, 2);       // one value per --set
  EXPECT_EQ(run({"--case"}).code, 2);  // missing value
}

TEST(Cli, SeedTakesTheFullUnsignedRangeAndRefusesTheRest) {
  CommonOptions o;
  o.case_name = "leidenfrost";
  EXPECT_EQ(run({"--seed", "18446744073709551615"}, o).code, 0);
  EXPECT_EQ(o.seed, std::optional<std::uint64_t>{18446744073709551615u});
  EXPECT_EQ(o.load_case().run.seed, 18446744073709551615u);  // exactly, through run.seed
  EXPECT_EQ(run({"--seed", "9223372036854775808"}, o).code, 0);
  EXPECT_EQ(o.load_case().run.seed, 9223372036854775808u);
  for (const char* bad : {"-1", "18446744073709551616", "1e3", "0x10", ""}) {
    const auto r = run({"--seed", bad});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_CONTAINS(r.err, "--seed: '" + std::string(bad) + "': expected an integer from 0 to 18446744073709551615");
    EXPECT_EQ(r.err.find("1797"), std::string::npos) << r.err;  // not the largest double in full
  }
}

TEST(Cli, RangeChecksNameTheValueAndTheBound) {
  // CLI11's NonNegativeNumber / PositiveNumber print the largest double in full (300 digits).
  auto error_of = [](const CLI::Validator& check, const std::string& value) {
    CLI::App app{"test program", "prog"};
    double x = 0;
    app.add_option("--x", x)->check(check);
    std::vector<const char*> argv{"prog", "--x", value.c_str()};
    testing::internal::CaptureStderr();
    const int code = run_main(app, 3, argv.data(), [] { return 0; });
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, err.empty() ? 0 : 2);
    return err;
  };
  EXPECT_EQ(error_of(positive_number(), "0"), "prog: error: --x: '0' must be > 0\nRun with --help for more information.\n");
  EXPECT_CONTAINS(error_of(positive_number(), "-1"), "--x: '-1' must be > 0\n");
  EXPECT_CONTAINS(error_of(non_negative_number(), "-1"), "--x: '-1' must be >= 0\n");
  EXPECT_CONTAINS(error_of(non_negative_number(), "abc"), "--x: 'abc' is not a finite number\n");
  EXPECT_CONTAINS(error_of(non_negative_number(), "inf"), "--x: 'inf' is not a finite number\n");
  EXPECT_EQ(error_of(non_negative_number(), "0"), "");
  EXPECT_EQ(error_of(positive_number(), "2.5"), "");
}

TEST(Cli, OptionsAreCollected) {
  CommonOptions o;
  o.case_name = "leidenfrost";
  const auto r = run({"--set", "collision.restitution=0.9", "--set", "run.duration=10", "--seed", "7",
                      "--output", "/tmp/out", "--log-level", "warn"},
                     o);
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.ran);
  EXPECT_EQ(o.case_name, "leidenfrost");  // default kept
  EXPECT_EQ(o.output, "/tmp/out");
  EXPECT_EQ(o.overrides(), (std::vector<std::string>{"collision.restitution=0.9", "run.duration=10", "run.seed=7"}));
  EXPECT_EQ(log::get().level(), spdlog::level::warn);
  log::set_level("info");
  // --seed is applied after --set, like a last --set run.seed=N.
  const Case c = o.load_case();
  EXPECT_EQ(c.run.seed, 7u);
  EXPECT_EQ(c.collision.restitution, 0.9);
  EXPECT_EQ(c.run.duration, 10.0);
}

TEST(Cli, ErrorsInTheBodyBecomeExitCodes) {
  auto input = run({}, []() -> int { throw InputError("case.toml: key 'x' = 1: bad"); });
  EXPECT_EQ(input.code, 2);
  EXPECT_EQ(input.err, "prog: error: case.toml: key 'x' = 1: bad\n");
  auto failure = run({}, []() -> int { throw Error("solver did not converge"); });
  EXPECT_EQ(failure.code, 1);
  EXPECT_EQ(failure.err, "prog: error: solver did not converge\n");
  auto other = run({}, []() -> int { throw std::runtime_error("disk full"); });
  EXPECT_EQ(other.code, 1);
  EXPECT_EQ(run({}, [] { return 3; }).code, 3);  // the body's own code passes through
}

TEST(Cli, BadCaseFromTheCommandLineIsAnInputError) {
  CommonOptions o;
  const auto r = run({"--case", "leidenfrost", "--set", "collision.restitution=2"}, o, [&] {
    o.load_case();
    return 0;
  });
  EXPECT_EQ(r.code, 2);
  EXPECT_CONTAINS(r.err, "prog: error: ");
  EXPECT_CONTAINS(r.err, "leidenfrost.toml: key 'collision.restitution' = 2 (from --set collision.restitution=2)");
}

}  // namespace
}  // namespace gw::config::test
