// The stationarity test of the averaging window: exact values on constructed halves, and the
// coarse-grainer's halves of a run that is stationary and of one that is not (a cooling gas).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/common/error.hpp"
#include "gw/compare/stationarity.hpp"
#include "gw/particles/initial_state.hpp"
#include "gw/particles/simulation.hpp"

namespace gw::compare {
namespace {

fields::Field field(const std::string& name, std::vector<double> value, std::vector<double> error) {
  fields::Field f;
  f.name = name;
  f.value = std::move(value);
  f.error = std::move(error);
  f.count.assign(f.value.size(), 10);
  return f;
}

/// 10 cells: 4 dense (packing 0.5) above the wall layer, 5 dilute (0.1), the top one empty.
fields::FieldSet full_set() {
  fields::FieldSet fs;
  fs.grid = fields::Grid::uniform_1d(0, 10, 10);
  fs.add(field("packing_fraction", {0.5, 0.5, 0.5, 0.5, 0.5, 0.1, 0.1, 0.1, 0.1, 0.0}, std::vector<double>(10, 0.01)));
  fs.metadata["statistics.tau_int"] = 12.5;
  fs.metadata["statistics.blocks"] = std::int64_t{40};
  fs.metadata["statistics.block_length"] = std::int64_t{250};
  fs.metadata["statistics.blocks_adequate"] = std::int64_t{1};
  return fs;
}

/// Halves of `full` with temperatures `first` and `second`, each with error `e` in every cell.
std::pair<fields::FieldSet, fields::FieldSet> halves_of(const fields::FieldSet& full, const std::vector<double>& first,
                                                        const std::vector<double>& second, const std::vector<double>& e) {
  fields::FieldSet a = full, b = full;
  a.add(field("temperature", first, e));
  b.add(field("temperature", second, e));
  return {a, b};
}

TEST(Stationarity, ExactOnConstructedHalves) {
  const auto full = full_set();
  // First half above the second by exactly one error of each half in every cell:
  // z = e / sqrt(2 e^2) = 1/sqrt(2).
  std::vector<double> v(10, 2.0), e(10, 0.1), up(10);
  for (std::size_t i = 0; i < 10; ++i) up[i] = v[i] + e[i];
  auto [a, b] = halves_of(full, up, v, e);
  const RegionRule rule{1.0, 0.3, 0.01};  // cell 0 (centre 0.5) is in the wall layer
  const Stationarity s = stationarity(full, {a, b}, {}, {"temperature"}, rule);
  EXPECT_EQ(s.tau_int, 12.5);
  EXPECT_EQ(s.blocks, 40);
  EXPECT_EQ(s.block_length, 250);
  ASSERT_EQ(s.tests.size(), 2u);
  const auto& dense = s.tests[0];
  EXPECT_EQ(dense.region, Region::dense);
  EXPECT_EQ(dense.cells, 4u);
  EXPECT_NEAR(dense.rms_z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(dense.drift_z, std::sqrt(0.5) * 2.0, 1e-12);
  EXPECT_NEAR(dense.rms_limit, 1.0 + 3.0 * std::sqrt(1.0 / 8.0), 1e-12);
  EXPECT_EQ(dense.effective_cells, 4.0) << "no blocks: independent cells";
  EXPECT_FALSE(dense.flagged);
  EXPECT_EQ(s.tests[1].cells, 4u);  // dilute: cells 5-8 (the empty top is not compared)
  // Twice as far apart in the dilute cells only: drift sqrt(2) * 2 = 2.83, rms sqrt(2) = 1.41 < 1.53.
  for (std::size_t i = 5; i < 9; ++i) up[i] = v[i] + 2 * e[i];
  a = full;
  a.add(field("temperature", up, e));
  const Stationarity t = stationarity(full, {a, b}, {}, {"temperature"}, rule);
  EXPECT_NEAR(t.tests[1].rms_z, std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(t.tests[1].flagged);
  // Three errors apart: rms 2.12 above the limit, flagged, and described with its numbers.
  for (std::size_t i = 5; i < 9; ++i) up[i] = v[i] + 3 * e[i];
  a = full;
  a.add(field("temperature", up, e));
  const Stationarity u = stationarity(full, {a, b}, {}, {"temperature"}, rule);
  EXPECT_TRUE(u.tests[1].flagged);
  EXPECT_TRUE(u.any_flagged());
  EXPECT_EQ(describe(u.tests[1]),
            "temperature dilute: the window's halves differ by rms 2.12 s.e. over 4 cells (limit 2.06), drift +4.2 "
            "(4.0 effective cells)");
  EXPECT_THROW(stationarity(full, {a, b}, {}, {"nT"}, rule), gw::Error);
}

/// Block sets of the temperature: cell i of block b holds 2 + pattern(i, b).
std::vector<fields::FieldSet> blocks_of(const fields::FieldSet& full, std::size_t B,
                                        double (*pattern)(std::size_t, std::size_t)) {
  std::vector<fields::FieldSet> out;
  for (std::size_t b = 0; b < B; ++b) {
    fields::FieldSet fs = full;
    std::vector<double> v(10);
    for (std::size_t i = 0; i < 10; ++i) v[i] = 2.0 + pattern(i, b);
    fs.add(field("temperature", v, {}));
    out.push_back(std::move(fs));
  }
  return out;
}

// The drift test counts correlated cells once: cells that move together in every block make one
// effective cell, cells with uncorrelated (orthogonal) block patterns each count.
TEST(Stationarity, CorrelatedCellsCountOnceInTheDriftTest) {
  const auto full = full_set();
  std::vector<double> v(10, 2.0), e(10, 0.1), up(10);
  for (std::size_t i = 0; i < 10; ++i) up[i] = v[i] + e[i];
  const auto [a, b] = halves_of(full, up, v, e);
  const RegionRule rule{1.0, 0.3, 0.01};
  // Every cell follows the same block sequence: one effective cell; the drift is the mean z.
  const auto together = blocks_of(full, 6, [](std::size_t, std::size_t blk) { return 0.1 * static_cast<double>(blk % 3); });
  const auto s = stationarity(full, {a, b}, together, {"temperature"}, rule);
  const auto& dense = s.tests[0];
  EXPECT_EQ(dense.cells, 4u);
  EXPECT_NEAR(dense.effective_cells, 1.0, 1e-12);
  EXPECT_NEAR(dense.drift_z, std::sqrt(0.5), 1e-12);  // sum z / 4
  EXPECT_NEAR(dense.rms_limit, 1.0 + 3.0 * std::sqrt(0.5), 1e-12);
  // Helmert contrasts over 5 blocks: zero-mean, mutually orthogonal patterns (r_ij = 0 exactly),
  // one per cell within each region (cells 1-4 dense, 5-8 dilute).
  const auto apart = blocks_of(full, 5, [](std::size_t i, std::size_t blk) {
    const std::size_t k = (i - 1) % 4 + 1;  // contrast k: blocks < k get 1, block k gets -k
    return i == 0 || i > 8 ? 0.0 : blk < k ? 1.0 : blk == k ? -static_cast<double>(k) : 0.0;
  });
  const auto t = stationarity(full, {a, b}, apart, {"temperature"}, rule);
  EXPECT_NEAR(t.tests[0].effective_cells, 4.0, 1e-12);
  EXPECT_NEAR(t.tests[0].drift_z, std::sqrt(0.5) * 2.0, 1e-12);
  EXPECT_NEAR(t.tests[0].rms_limit, 1.0 + 3.0 * std::sqrt(1.0 / 8.0), 1e-12);
  EXPECT_NEAR(t.tests[1].effective_cells, 4.0, 1e-12);
}

/// The temperature halves of a gas in a periodic box (no gravity): elastic (stationary), or
/// inelastic without a drive (Haff cooling: the first half is hotter by far more than its errors).
StationarityTest cooling_test(double restitution) {
  particles::SystemParams<2> p;
  p.hi = {20.0, 20.0};
  p.restitution = restitution;
  p.sample_interval = 0.05;
  p.seed = 3;
  const double packing = 60 * std::numbers::pi / 4 / 400.0;  // the whole periodic box
  const auto init = particles::perturbed_lattice<2>(p, 60, packing, 1.0);
  particles::Simulation<2> sim(p, init);
  coarsegrain::Options o;
  o.coordinates = coarsegrain::Coordinates::Z;
  o.bin = 5.0;
  o.z_min = 0.0;
  o.z_max = 20.0;
  o.block_length = 100;
  coarsegrain::CoarseGrainer<2> cg(o);
  sim.add_observer(&cg);
  sim.run_until(200.0);
  const auto halves = cg.half_results();
  EXPECT_TRUE(halves.has_value());
  const auto full = cg.result();
  // All cells dilute (packing ~ 0.12), none in a wall layer.
  const Stationarity s = stationarity(full, *halves, cg.block_results(), {"temperature"}, RegionRule{0.0, 0.5, 0.0});
  return s.tests[1];
}

TEST(Stationarity, CoarseGrainerHalvesOfAStationaryAndACoolingGas) {
  const StationarityTest elastic = cooling_test(1.0);
  EXPECT_EQ(elastic.cells, 4u);
  // Energy is conserved exactly: T is the same in both halves up to the (small) redistribution
  // between cells; well inside the limit.
  EXPECT_FALSE(elastic.flagged) << describe(elastic);
  const StationarityTest cooling = cooling_test(0.8);
  EXPECT_TRUE(cooling.flagged) << describe(cooling);
  EXPECT_GT(cooling.drift_z, 3.0);  // the first half is the hotter one
}

}  // namespace
}  // namespace gw::compare
