// The shipped cases in data/cases and finding cases by name or path.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "test_helpers.hpp"

namespace gw::config::test {
namespace {

namespace fs = std::filesystem;

TEST(ShippedCases, ListIncludesTheDocumentedCases) {
  const auto names = list_cases();
  for (const char* n : {"leidenfrost", "elastic-atmosphere", "column-3d"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
}

TEST(ShippedCases, EveryCaseLoadsAndRoundTrips) {
  const auto names = list_cases();
  ASSERT_FALSE(names.empty());
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    Case c;
    ASSERT_NO_THROW(c = load_case(name));
    EXPECT_EQ(c.info.name, name);
    EXPECT_EQ(parse_case(to_toml(c), "resolved.toml"), c);
  }
}

// docs/case-files.md lists every shipped case with its true case.check flag (the list once missed
// five cases and called column-3d unchecked).
TEST(ShippedCases, DocumentedWithTheirCheckFlags) {
  std::ifstream in(data_dir().parent_path() / "docs" / "case-files.md");
  ASSERT_TRUE(in) << "docs/case-files.md next to " << data_dir();
  std::map<std::string, std::string> rows;  // case -> last cell of its row in "## Shipped cases"
  bool in_section = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Shipped cases";
    if (!in_section || line.rfind("| `", 0) != 0) continue;
    const auto name_end = line.find('`', 3);
    rows[line.substr(3, name_end - 3)] = line.substr(line.rfind('|', line.size() - 2) + 2);
  }
  for (const auto& name : list_cases()) {
    SCOPED_TRACE(name);
    ASSERT_EQ(rows.count(name), 1u) << "not listed";
    const bool documented = rows[name].rfind("yes", 0) == 0;
    EXPECT_EQ(documented, load_case(name).info.check) << rows[name];
  }
  EXPECT_EQ(rows.size(), list_cases().size()) << "a listed case is not shipped";
}

TEST(ShippedCases, LeidenfrostIsThesisChapter6) {
  const Case c = load_case("leidenfrost");
  EXPECT_EQ(c.system.dimension, 2);
  EXPECT_EQ(c.system.lateral_size, std::vector<double>{5.0});
  EXPECT_EQ(c.system.n_particles, 60);
  EXPECT_EQ(c.collision.restitution, 0.95);
  EXPECT_EQ(c.drive.type, DriveType::thermal);
  EXPECT_EQ(c.drive.temperature, 30.0);
  EXPECT_EQ(c.run.equilibration, 2000.0);
  EXPECT_EQ(c.run.duration, 1e5);  // the thesis averages over 1e5 sqrt(d/g)
  EXPECT_EQ(c.run.sample_interval, 0.5);
  EXPECT_EQ(c.continuum.closures, std::vector<std::string>{"rivas2015"});
  EXPECT_TRUE(c.info.check);
  const Case elastic = load_case("elastic-atmosphere");
  EXPECT_EQ(elastic.collision.restitution, 1.0);
  EXPECT_TRUE(elastic.info.check);
  const Case c3 = load_case("column-3d");
  EXPECT_EQ(c3.system.n_particles, 100);
  // What a pass means (docs/agreement.md): the elastic gas must agree with hydrostatics; the
  // inelastic beds' tolerances record today's model error.
  EXPECT_EQ(elastic.check.basis, CheckBasis::agreement);
  EXPECT_EQ(c.check.basis, CheckBasis::measured_gap);
  EXPECT_EQ(c3.check.basis, CheckBasis::measured_gap);
  EXPECT_EQ(c3.continuum.closures, std::vector<std::string>{"kinetic"});
}

TEST(ShippedCases, LoadByPathWithOverrides) {
  const auto path = data_dir() / "cases" / "leidenfrost.toml";
  const Case c = load_case(path.string(), {"run.seed=42"});
  EXPECT_EQ(c.run.seed, 42u);
  EXPECT_EQ(c.info.name, "leidenfrost");
}

TEST(ShippedCases, UnknownCaseListsTheAvailableOnes) {
  try {
    load_case("leidenfrots");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "unknown case 'leidenfrots'");
    EXPECT_CONTAINS(e.what(), "available cases:");
    EXPECT_CONTAINS(e.what(), "leidenfrost");
    EXPECT_CONTAINS(e.what(), "column-3d");
  }
  EXPECT_THROW(load_case(""), InputError);
  try {
    load_case("no/such/case.toml");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "no/such/case.toml: no such case file");
    EXPECT_CONTAINS(e.what(), "leidenfrost");
  }
}

TEST(ShippedCases, DataDirFromEnvironment) {
  const fs::path dir = fs::temp_directory_path() / ("gw-config-test-" + std::to_string(::getpid()));
  fs::create_directories(dir / "cases");
  std::ofstream(dir / "cases" / "only.toml") << minimal;
  std::ofstream(dir / "cases" / "notes.txt") << "not a case";
  ::setenv("GW_DATA_DIR", dir.c_str(), 1);
  EXPECT_EQ(list_cases(), std::vector<std::string>{"only"});
  EXPECT_EQ(load_case("only").system.n_particles, 60);
  EXPECT_THROW(load_case("leidenfrost"), InputError);
  ::unsetenv("GW_DATA_DIR");
  fs::remove_all(dir);
  EXPECT_EQ(load_case("leidenfrost").info.name, "leidenfrost");
}

TEST(ShippedCases, UnreadableFile) {
  EXPECT_THROW(load_case_file("/nonexistent/x.toml"), InputError);
  EXPECT_THROW(load_case_file(data_dir()), InputError);  // a directory
}

}  // namespace
}  // namespace gw::config::test
