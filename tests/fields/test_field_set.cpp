// In-memory FieldSet behaviour: grid helpers, add/find/at and validate().
#include <gtest/gtest.h>

#include <limits>

#include "gw/common/error.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::fields {
namespace {

Field make_field(const std::string& name, std::size_t n) {
  Field f;
  f.name = name;
  f.units = "1";
  f.value.assign(n, 0.5);
  return f;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const gw::Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(Grid, Uniform1dHasExactEndsAndMidpointCentres) {
  const Grid g = Grid::uniform_1d(0.0, 3.0, 3);
  EXPECT_EQ(g.dimension(), 1);
  EXPECT_EQ(g.nz(), 3u);
  EXPECT_EQ(g.nx(), 1u);
  EXPECT_EQ(g.size(), 3u);
  EXPECT_EQ(g.z_edges, (std::vector<double>{0.0, 1.0, 2.0, 3.0}));
  EXPECT_EQ(g.z_centres(), (std::vector<double>{0.5, 1.5, 2.5}));
  EXPECT_TRUE(g.x_centres().empty());
  // The last edge is exactly the requested end even when the step is not representable.
  EXPECT_EQ(Grid::uniform_1d(0.0, 1.0, 10).z_edges.back(), 1.0);
  EXPECT_EQ(Grid::uniform_1d(0.0, 1.0, 10).z_edges[3], 0.3);
}

TEST(Grid, Uniform2dSizes) {
  const Grid g = Grid::uniform_2d(-1.0, 1.0, 4, 0.0, 6.0, 3);
  EXPECT_EQ(g.dimension(), 2);
  EXPECT_EQ(g.nx(), 4u);
  EXPECT_EQ(g.nz(), 3u);
  EXPECT_EQ(g.size(), 12u);
  EXPECT_EQ(g.x_edges, (std::vector<double>{-1.0, -0.5, 0.0, 0.5, 1.0}));
  EXPECT_EQ(g.z_centres(), (std::vector<double>{1.0, 3.0, 5.0}));
}

TEST(Grid, UniformRejectsEmptyRanges) {
  EXPECT_THROW(Grid::uniform_1d(0.0, 1.0, 0), gw::Error);
  EXPECT_THROW(Grid::uniform_1d(1.0, 1.0, 4), gw::Error);
  EXPECT_THROW(Grid::uniform_2d(0.0, 1.0, 2, 0.0, std::numeric_limits<double>::infinity(), 2),
               gw::Error);
}

TEST(FieldSet, AddFindAt) {
  FieldSet fs;
  fs.grid = Grid::uniform_1d(0, 1, 4);
  Field& t = fs.add(make_field("temperature", 4));
  EXPECT_EQ(t.name, "temperature");
  fs.add(make_field("pressure", 4));
  ASSERT_NE(fs.find("pressure"), nullptr);
  EXPECT_EQ(fs.find("missing"), nullptr);
  fs.find("pressure")->units = "m g d^-1";
  EXPECT_EQ(fs.at("pressure").units, "m g d^-1");
  const std::string msg = error_of([&] { (void)fs.at("density"); });
  EXPECT_NE(msg.find("'density'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("temperature, pressure"), std::string::npos) << msg;
}

TEST(FieldSet, AddRejectsDuplicatesBadSizesAndBadNames) {
  FieldSet fs;
  fs.grid = Grid::uniform_2d(0, 1, 2, 0, 1, 3);
  fs.add(make_field("phi", 6));
  EXPECT_NE(error_of([&] { fs.add(make_field("phi", 6)); }).find("already exists"),
            std::string::npos);
  EXPECT_NE(error_of([&] { fs.add(make_field("n", 5)); }).find("value has 5 entries, grid has 6"),
            std::string::npos);
  Field bad_error = make_field("T", 6);
  bad_error.error.assign(3, 0.1);
  EXPECT_NE(error_of([&] { fs.add(bad_error); }).find("error has 3 entries"), std::string::npos);
  Field bad_count = make_field("T", 6);
  bad_count.count.assign(7, 1);
  EXPECT_NE(error_of([&] { fs.add(bad_count); }).find("count has 7 entries"), std::string::npos);
  EXPECT_THROW(fs.add(make_field("a/b", 6)), gw::Error);
  EXPECT_THROW(fs.add(make_field("", 6)), gw::Error);
  EXPECT_THROW(fs.add(make_field(".hidden", 6)), gw::Error);
  EXPECT_EQ(fs.fields.size(), 1u);
}

TEST(FieldSet, FieldNames) {
  EXPECT_TRUE(is_valid_field_name("stress_xz"));
  EXPECT_TRUE(is_valid_field_name("T-1.5+x"));
  EXPECT_FALSE(is_valid_field_name("with space"));
  EXPECT_FALSE(is_valid_field_name("a<b"));
  EXPECT_FALSE(is_valid_field_name(".."));
}

TEST(FieldSet, ValidateReportsTheFirstInconsistency) {
  FieldSet fs;
  fs.grid = Grid::uniform_1d(0, 1, 3);
  fs.add(make_field("phi", 3));
  EXPECT_NO_THROW(fs.validate());

  FieldSet edges = fs;
  edges.grid.z_edges = {0.0, 0.5, 0.5, 1.0};
  EXPECT_NE(error_of([&] { edges.validate(); }).find("z_edges not strictly increasing at index 2"),
            std::string::npos);
  edges.grid.z_edges = {0.0};
  EXPECT_NE(error_of([&] { edges.validate(); }).find("need at least 2"), std::string::npos);
  edges.grid.z_edges = {0.0, std::numeric_limits<double>::quiet_NaN(), 1.0, 2.0};
  EXPECT_NE(error_of([&] { edges.validate(); }).find("z_edges[1] is not finite"),
            std::string::npos);

  FieldSet xedges = fs;
  xedges.grid.x_edges = {1.0, 0.0};
  EXPECT_NE(error_of([&] { xedges.validate(); }).find("x_edges"), std::string::npos);

  FieldSet sizes = fs;
  sizes.fields[0].value.pop_back();
  EXPECT_NE(error_of([&] { sizes.validate(); }).find("field 'phi'"), std::string::npos);

  FieldSet dup = fs;
  dup.fields.push_back(dup.fields[0]);
  EXPECT_NE(error_of([&] { dup.validate(); }).find("appears twice"), std::string::npos);

  FieldSet negative = fs;
  negative.fields[0].error = {0.1, -0.1, 0.1};
  EXPECT_NE(error_of([&] { negative.validate(); }).find("error[1] is negative"), std::string::npos);
  negative.fields[0].error = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.1};
  EXPECT_NO_THROW(negative.validate());  // NaN = unknown error, allowed
  negative.fields[0].count = {1, 2, -3};
  EXPECT_NE(error_of([&] { negative.validate(); }).find("count[2] is negative"), std::string::npos);

  FieldSet meta = fs;
  meta.metadata[""] = std::int64_t{1};
  EXPECT_NE(error_of([&] { meta.validate(); }).find("empty key"), std::string::npos);
}

}  // namespace
}  // namespace gw::fields
