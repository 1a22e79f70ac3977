// Coarse-grainer state save/load: accumulate(1..k) -> save -> load -> accumulate(k+1..n) must
// give exactly (bit for bit) the result of an uninterrupted accumulation, for every coordinate
// system and kernel, with phase bins, merged runs, pending collisions and merged micro-blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/common/error.hpp"
#include "helpers.hpp"

using namespace gw::coarsegrain;
using gw::particles::CollisionRecord;
using gw::particles::kWall;
using cgtest::State;

namespace {

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("gw-cg-state-" + std::to_string(::getpid()) + "-" + name);
}

/// A reproducible stream of samples, each followed by collisions (the last ones stay pending).
template <int D>
struct Feed {
  std::vector<State<D>> states;
  std::vector<std::vector<CollisionRecord<D>>> collisions;  // after sample k
};

template <int D>
Feed<D> make_feed(int samples, std::uint64_t seed) {
  Feed<D> f;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int k = 0; k < samples; ++k) {
    State<D> s = cgtest::random_state<D>(40, 6.0, 0.5, 9.5, seed * 1000 + static_cast<std::uint64_t>(k), 1.0, true);
    s.time = 0.5 * k + 0.1 * U(rng);  // uneven sampling intervals
    s.phase = 6.283 * U(rng);
    f.states.push_back(s);
    std::vector<CollisionRecord<D>> cols;
    for (int n = 0; n < 7; ++n) {
      CollisionRecord<D> c;
      c.time = s.time + 0.01 * (n + 1);
      c.i = static_cast<std::uint32_t>(rng() % s.size());
      const bool wall = n % 3 == 0;
      c.j = wall ? kWall : static_cast<std::uint32_t>((c.i + 1) % s.size());
      c.position_i = s.r[c.i];
      for (std::size_t a = 0; a < D; ++a) {
        c.branch[a] = 0.5 * G(rng);
        c.impulse[a] = G(rng);
      }
      if (wall) c.branch[D - 1] = std::abs(c.branch[D - 1]);
      c.energy_change_i = G(rng);
      c.energy_change_j = wall ? 0.0 : -c.energy_change_i - 0.1 * U(rng);
      cols.push_back(c);
    }
    f.collisions.push_back(cols);
  }
  return f;
}

template <int D>
void feed(CoarseGrainer<D>& cg, const Feed<D>& f, int from, int to) {
  for (int k = from; k < to; ++k) {
    cg.on_sample(f.states[static_cast<std::size_t>(k)].snapshot());
    for (const auto& c : f.collisions[static_cast<std::size_t>(k)]) cg.on_collision(c);
  }
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_identical(const gw::fields::FieldSet& a, const gw::fields::FieldSet& b) {
  ASSERT_EQ(a.fields.size(), b.fields.size());
  EXPECT_EQ(a.grid.z_edges, b.grid.z_edges);
  EXPECT_EQ(a.grid.x_edges, b.grid.x_edges);
  for (std::size_t f = 0; f < a.fields.size(); ++f) {
    const auto& fa = a.fields[f];
    const auto& fb = b.fields[f];
    ASSERT_EQ(fa.name, fb.name);
    ASSERT_EQ(fa.value.size(), fb.value.size());
    for (std::size_t i = 0; i < fa.value.size(); ++i) {
      EXPECT_TRUE(same_bits(fa.value[i], fb.value[i])) << fa.name << "[" << i << "] " << fa.value[i] << " vs " << fb.value[i];
      EXPECT_TRUE(same_bits(fa.error[i], fb.error[i])) << fa.name << " error [" << i << "]";
      EXPECT_EQ(fa.count[i], fb.count[i]) << fa.name << " count [" << i << "]";
    }
  }
  EXPECT_EQ(a.metadata, b.metadata);
}

/// Samples per micro-block recorded in a state file (stream_0/layout[4]).
std::int64_t stored_micro_length(const std::filesystem::path& path) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, "stream_0/layout", H5P_DEFAULT);
  std::int64_t layout[6] = {};
  H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, layout);
  H5Dclose(ds);
  H5Fclose(f);
  return layout[4];
}

template <int D>
void round_trip(const Options& o, int n, int k, const std::string& tag, bool merged = false,
                std::int64_t expected_micro_len = 1) {
  const Feed<D> f = make_feed<D>(n, 7);
  const Feed<D> other = make_feed<D>(n / 2, 99);
  CoarseGrainer<D> whole(o);
  feed(whole, f, 0, n);
  CoarseGrainer<D> first(o);
  feed(first, f, 0, k);
  if (merged) {
    CoarseGrainer<D> run(o);
    feed(run, other, 0, n / 2);
    whole.merge(run);
    first.merge(run);
  }
  const auto path = temp_file(tag + ".h5");
  first.save_state(path);
  if (k > 0) {
    EXPECT_EQ(stored_micro_length(path), expected_micro_len);
  }
  CoarseGrainer<D> resumed = CoarseGrainer<D>::load_state(path, o);
  std::filesystem::remove(path);
  EXPECT_EQ(resumed.samples(), k);
  feed(resumed, f, k, n);
  // With an equation of state too: its fields come from the same restored primaries.
  const EquationOfState eos{"thesis", thesis_sound_speed_squared()};
  expect_identical(whole.result(), resumed.result());
  expect_identical(whole.result({}, &eos), resumed.result({}, &eos));
  const auto pa = whole.phase_results({}, &eos), pb = resumed.phase_results({}, &eos);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t p = 0; p < pa.size(); ++p) expect_identical(pa[p], pb[p]);
}

Options options(Coordinates c, KernelType k, double bin) {
  Options o;
  o.coordinates = c;
  o.kernel = k;
  o.bin = bin;
  o.width = k == KernelType::Gauss ? 0.5 : 1.5;
  o.z_min = 0.0;
  o.z_max = 10.0;
  o.min_blocks = 4;
  return o;
}

}  // namespace

TEST(CoarseGrainState, ProfileHeavisideRoundTripIsExact) {
  round_trip<2>(options(Coordinates::Z, KernelType::Heaviside, 0.5), 120, 47, "z-heaviside");
}

TEST(CoarseGrainState, LucyWithPhaseBinsAndComShift) {
  Options o = options(Coordinates::Z, KernelType::Lucy, 0.25);
  o.phase_bins = 4;
  o.com_shift = true;
  o.z_min = -6.0;
  o.z_max = 6.0;
  round_trip<3>(o, 90, 61, "z-lucy-phase");
}

TEST(CoarseGrainState, MapGaussWithMergedMicroBlocks) {
  // A fine 3D x-z map: the micro-block memory cap is at its minimum (32), so the
  // micro-blocks have been merged pairwise twice by sample 77 (saved micro-block length 4).
  Options o = options(Coordinates::XZ, KernelType::Heaviside, 0.1);
  o.map_volume = MapVolume::Separable;
  round_trip<3>(o, 100, 77, "xz-heaviside-merged", false, 4);
  Options g = options(Coordinates::XZ, KernelType::Gauss, 0.5);
  round_trip<2>(g, 60, 13, "xz-gauss");
}

TEST(CoarseGrainState, GlobalWithMergedIndependentRuns) {
  round_trip<2>(options(Coordinates::Global, KernelType::Heaviside, 1.0), 50, 20, "global-merged", true);
}

TEST(CoarseGrainState, SaveBeforeTheFirstSampleAndAtTheEnd) {
  const Options o = options(Coordinates::Z, KernelType::Heaviside, 1.0);
  round_trip<2>(o, 30, 0, "empty");
  round_trip<2>(o, 30, 30, "full");
}

TEST(CoarseGrainState, RefusesAStateWithOtherOptions) {
  const Options o = options(Coordinates::Z, KernelType::Heaviside, 0.5);
  const Feed<2> f = make_feed<2>(5, 3);
  CoarseGrainer<2> cg(o);
  feed(cg, f, 0, 5);
  const auto path = temp_file("refuse.h5");
  cg.save_state(path);
  Options other = o;
  other.bin = 1.0;
  try {
    (void)CoarseGrainer<2>::load_state(path, other);
    ADD_FAILURE() << "a state with another bin width was accepted";
  } catch (const gw::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bin = 0.5"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)CoarseGrainer<3>::load_state(path, o), gw::InputError);  // other dimension
  {
    // Same options, but the next sample comes from a wider box: the grid would not fit.
    CoarseGrainer<2> loaded = CoarseGrainer<2>::load_state(path, o);
    State<2> wide = f.states.back();
    wide.time += 1.0;
    wide.box.hi[0] = 7.0;
    EXPECT_THROW(loaded.on_sample(wide.snapshot()), gw::InputError);
    CoarseGrainer<2> same = CoarseGrainer<2>::load_state(path, o);
    State<2> next = f.states.back();
    next.time += 1.0;
    EXPECT_NO_THROW(same.on_sample(next.snapshot()));
  }
  std::filesystem::remove(path);
  EXPECT_THROW((void)CoarseGrainer<2>::load_state(path, o), gw::InputError);  // missing file
}
