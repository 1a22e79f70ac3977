// The convection intensity of short windows: C of each window's x-z map, on synthetic samples
// whose maps are known exactly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <vector>

#include "convection_window.hpp"
#include "gw/common/error.hpp"

namespace fs = std::filesystem;
using namespace gw;
using Windows = studies::ConvectionWindows<3>;

namespace {

// A 4 x 1 box, cells of 1 over z in [0, 2): two unit spheres in every cell of the bottom row, none
// above. At sample k the left half moves up at u and the right half down (a roll), with the sign
// flipped on odd k: one sample's map has C = u, two consecutive samples' average has C = 0.
struct RollSamples {
  static constexpr double u = 0.75;
  std::vector<particles::Vec<3>> position, velocity;
  std::vector<double> diameter, mass;
  RollSamples() {
    for (int ix = 0; ix < 4; ++ix)
      for (double y : {0.25, 0.75}) {
        position.push_back({ix + 0.5, y, 0.5});
        velocity.push_back({0.0, 0.0, 0.0});
        diameter.push_back(1.0);
        mass.push_back(1.0);
      }
  }
  particles::Snapshot<3> at(int k) {
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < position.size(); ++i) velocity[i][2] = (position[i][0] < 2 ? u : -u) * sign;
    particles::Snapshot<3> s;
    s.time = 0.1 * k;
    s.box.lo = {0.0, 0.0, 0.0};
    s.box.hi = {4.0, 1.0, std::numeric_limits<double>::infinity()};
    s.position = position;
    s.velocity = velocity;
    s.diameter = diameter;
    s.mass = mass;
    return s;
  }
};

Windows::Options options(std::int64_t k, double min_packing = 0.5) {
  Windows::Options o;
  o.samples_per_window = k;
  o.bin = 1.0;
  o.z_min = 0.0;
  o.z_max = 2.0;
  o.min_packing = min_packing;  // the bottom row holds 2 pi / 6 = 1.05 per sample
  return o;
}

}  // namespace

TEST(ConvectionWindows, OneSampleWindowsSeeTheRollTwoSampleWindowsAverageItAway) {
  RollSamples r;
  Windows one(options(1)), two(options(2));
  for (int k = 0; k < 8; ++k) {
    one.on_sample(r.at(k));
    two.on_sample(r.at(k));
  }
  const auto a = one.result(), b = two.result();
  EXPECT_EQ(a.windows, 8);
  EXPECT_EQ(b.windows, 4);
  EXPECT_EQ(a.skipped, 0);
  EXPECT_DOUBLE_EQ(a.C, RollSamples::u);
  EXPECT_NEAR(b.C, 0.0, 1e-15);
}

TEST(ConvectionWindows, AnOpenWindowIsNotCountedAndEmptyRowsGiveNoC) {
  RollSamples r;
  Windows w(options(3));
  for (int k = 0; k < 7; ++k) w.on_sample(r.at(k));
  EXPECT_EQ(w.result().windows, 2);  // the seventh sample opened a third window
  // The map of a window of 3: two samples of one sign, one of the other: C = u / 3.
  EXPECT_NEAR(w.result().C, RollSamples::u / 3.0, 1e-15);
  Windows dilute(options(1, 2.0));  // no row reaches packing 2
  for (int k = 0; k < 4; ++k) dilute.on_sample(r.at(k));
  EXPECT_EQ(dilute.result().windows, 0);
  EXPECT_EQ(dilute.result().skipped, 4);
  EXPECT_TRUE(std::isnan(dilute.result().C));
  ASSERT_EQ(dilute.series().size(), 4u);  // every window in order, NaN without a C
  EXPECT_TRUE(std::isnan(dilute.series()[3]));
  EXPECT_EQ(studies::series_json({1.0, std::nan("")}, 2.0).dump(), "[2.0,null]");
}

TEST(ConvectionWindows, SavedStateContinuesExactly) {
  RollSamples r;
  const fs::path file = fs::temp_directory_path() / ("gw-test-cw-" + std::to_string(::getpid()) + ".json");
  Windows whole(options(3));
  for (int k = 0; k < 12; ++k) whole.on_sample(r.at(k));
  Windows first(options(3));
  for (int k = 0; k < 5; ++k) first.on_sample(r.at(k));  // stops inside the second window
  first.save_state(file);
  Windows rest = Windows::load_state(file, options(3));
  for (int k = 5; k < 12; ++k) rest.on_sample(r.at(k));
  EXPECT_EQ(rest.result().windows, whole.result().windows);
  EXPECT_EQ(rest.result().C, whole.result().C);
  EXPECT_EQ(rest.series(), whole.series());
  EXPECT_THROW(Windows::load_state(file, options(2)), Error);  // other options
  EXPECT_THROW(studies::ConvectionWindows<2>::load_state(file, studies::ConvectionWindows<2>::Options{}), Error);
  fs::remove(file);
  EXPECT_THROW(Windows::load_state(file, options(3)), Error);
}

TEST(ConvectionWindows, RefusesAnEmptyWindowOrGrid) {
  EXPECT_THROW(Windows(options(0)), InputError);
  auto o = options(1);
  o.z_max = o.z_min;
  EXPECT_THROW(Windows{o}, InputError);
}
