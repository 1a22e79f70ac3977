// Exact and fast tests of the event-driven engine: root finding, conservation, no overlaps,
// the bouncing ball, reproducibility and checkpoint restarts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "gw/particles/event_queue.hpp"
#include "gw/particles/free_flight.hpp"
#include "gw/particles/h5md.hpp"

#include <hdf5.h>

#include "gw/common/error.hpp"
#include "gw/test/scratch.hpp"
#include "helpers.hpp"

using namespace gw::particles;
using namespace gw::particles::test;

TEST(FreeFlight, StableRootsForGrazingAndNearContacts) {
  // Head-on approach from distance 1 + 1e-12 at unit speed: t = 1e-12 to full relative precision
  // (the naive (-b - sqrt(disc))/a form loses all digits here).
  const double h = 1e-12;
  const double t = flight::pair_time(-(1 + h), (1 + h) * (1 + h), 1.0, 1.0);
  EXPECT_NEAR(t / h, 1.0, 1e-3);
  // Grazing: impact parameter just below sigma hits, just above misses.
  EXPECT_LT(flight::pair_time(-10.0, 100.0 + 1 - 1e-6, 1.0, 1.0), flight::kNever);
  EXPECT_EQ(flight::pair_time(-10.0, 100.0 + 1 + 1e-6, 1.0, 1.0), flight::kNever);
  EXPECT_EQ(flight::pair_time(1.0, 4.0, 1.0, 1.0), flight::kNever);  // receding
  EXPECT_EQ(flight::pair_time(-1.0, 0.9, 1.0, 1.0), 0.0);           // approaching, overlapped
  // Fall from height h under g: sqrt(2h/g); thrown up at v: lands after 2v/g.
  EXPECT_DOUBLE_EQ(flight::time_down(2.0, 0.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(flight::time_down(0.0, 3.0, 1.0), 6.0);
  EXPECT_DOUBLE_EQ(flight::time_down(-1e-17, 3.0, 1.0), 6.0);  // just bounced, below by round-off
  EXPECT_EQ(flight::time_down(-1e-17, -1.0, 1.0), 0.0);        // below and falling: now
  EXPECT_NEAR(flight::time_down(1e-14, -1.0, 1.0) / 1e-14, 1.0, 1e-6);
  // Rising through a level H above: smaller root; turning below it: never.
  EXPECT_NEAR(flight::time_up(1.5, 2.0, 1.0), 1.0, 1e-15);
  EXPECT_EQ(flight::time_up(2.1, 2.0, 1.0), flight::kNever);
  EXPECT_DOUBLE_EQ(flight::time_up(3.0, 1.5, 0.0), 2.0);
}

TEST(EventQueue, OrderAndUpdates) {
  EventQueue q;
  q.reset(100);
  for (std::uint32_t i = 0; i < 100; ++i) q.update(i, std::fmod(i * 37.0, 101.0));
  ASSERT_TRUE(q.check());
  std::vector<double> out;
  for (int k = 0; k < 100; ++k) {
    out.push_back(q.top().time);
    q.update(q.top().id, 1000.0 + k);
    ASSERT_TRUE(q.check());
  }
  EXPECT_TRUE(std::is_sorted(out.begin(), out.end()));
}

// An EventQueue and a reference (a sorted set of (time, id)) updated together.
struct QueueAndReference {
  explicit QueueAndReference(std::uint32_t n) : t(n, 0.0) {
    q.reset(n);
    for (std::uint32_t i = 0; i < n; ++i) ref.insert({0.0, i});
  }
  void update(std::uint32_t id, double time) {
    ref.erase({t[id], id});
    ref.insert({time, id});
    t[id] = time;
    q.update(id, time);
  }
  bool agree() const { return q.top().time == ref.begin()->first && q.top().id == ref.begin()->second; }
  EventQueue q;
  std::vector<double> t;
  std::set<std::pair<double, std::uint32_t>> ref;
};

// The queue against the reference under random updates, with ties (times on a coarse grid),
// rebuilds and sizes that leave the last bucket or heap level partly filled.
TEST(EventQueue, MatchesReferenceUnderRandomUpdatesTiesAndRebuilds) {
  for (const std::uint32_t n : {1u, 2u, 5u, 6u, 97u, 1000u}) {
    QueueAndReference x(n);
    std::uint64_t state = 12345;
    auto next = [&] { return (state = state * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
    for (int step = 0; step < 20000; ++step) {
      const auto i = static_cast<std::uint32_t>(next() % n);
      const double time = static_cast<double>(next() % 50);  // many exact ties
      x.update(i, time);
      if (step % 5000 == 4999) x.q.rebuild(x.t);
      ASSERT_TRUE(x.agree()) << "n " << n << " step " << step;
      ASSERT_EQ(x.q.time_of(i), time);
    }
    ASSERT_TRUE(x.q.check());
  }
}

// The calendar queue's special paths against the same reference: infinite and very late times
// (overflow list, jumps over empty laps), times spread over many orders of magnitude, an event
// rate that drifts by 1e6 (self-retuning), and a check of the whole structure at every step.
TEST(EventQueue, MatchesReferenceAcrossOverflowInfinityAndDrift) {
  for (const std::uint32_t n : {1u, 3u, 64u, 2000u}) {
    QueueAndReference x(n);
    std::uint64_t state = 987654321;
    auto uniform = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(state >> 11) * 0x1p-53;
    };
    double now = 0, scale = 1;
    for (int step = 0; step < 40000; ++step) {
      // Pop the least entry like the engine does, and give it a later time.
      ASSERT_TRUE(x.agree()) << "n " << n << " step " << step;
      const auto top = x.q.top();
      now = top.time;
      if (step % 10000 == 5000) scale *= 1e3;  // the event rate falls by 1e3, twice
      const double u = uniform();
      double next = now + scale * -std::log(1 - u);
      if (u < 0.01) next = std::numeric_limits<double>::infinity();  // e.g. resting for ever
      if (u > 0.995) next = now + 1e6 * scale;                        // far beyond the ring
      // A second particle is updated too (the pair partner): any time from now on.
      const auto other = static_cast<std::uint32_t>(uniform() * n);
      const double other_t = now + scale * uniform();
      x.update(top.id, next);
      x.update(other, other_t);
      if (step % 997 == 0) {
        ASSERT_TRUE(x.q.check()) << "n " << n << " step " << step;
      }
      if (x.ref.begin()->first == std::numeric_limits<double>::infinity()) {
        // Everything resting: bring all back (the queue must find them again).
        for (std::uint32_t i = 0; i < n; ++i) {
          x.update(i, now + scale * uniform());
        }
      }
    }
    ASSERT_TRUE(x.q.check());
    for (std::uint32_t i = 0; i < n; ++i) ASSERT_EQ(x.q.time_of(i), x.t[i]);
  }
}

// Rebuilding (reordering, checkpoints) changes the bucket width but not the pop order.
TEST(EventQueue, PopOrderDoesNotDependOnTheBucketWidth) {
  const std::uint32_t n = 500;
  std::vector<double> t(n);
  for (std::uint32_t i = 0; i < n; ++i) t[i] = std::fmod(i * 0.618034, 1.0) + (i % 7 == 0 ? 0.5 : 0.0);
  EventQueue a, b;
  a.rebuild(t);
  std::vector<double> clustered(n, 0.0);  // a very different width first
  clustered[0] = 1e-9;
  b.rebuild(clustered);
  for (std::uint32_t i = 0; i < n; ++i) b.update(i, t[i]);
  EXPECT_NE(a.bucket_width(), b.bucket_width());
  for (int k = 0; k < 3000; ++k) {
    ASSERT_EQ(a.top().id, b.top().id);
    ASSERT_EQ(a.top().time, b.top().time);
    const double next = a.top().time + 0.25 + std::fmod(k * 0.414, 0.5);
    const std::uint32_t id = a.top().id;
    a.update(id, next);
    b.update(id, next);
  }
  EXPECT_TRUE(a.check());
  EXPECT_TRUE(b.check());
}

// A single particle dropped from rest at height z0 on an elastic floor: period
// 2 sqrt(2 (z0 - 1/2) / g), apex back at z0 after every bounce (exactly, up to round-off).
TEST(BouncingBall, ExactApexAndPeriodAfterMillionBounces) {
  SystemParams<3> p;
  for (int k = 0; k < 2; ++k) {
    p.lo[k] = 0;
    p.hi[k] = 2;
    p.walls[k] = {WallSpec{WallKind::Elastic}, WallSpec{WallKind::Elastic}};
  }
  p.walls[2] = {WallSpec{WallKind::Elastic}, WallSpec{WallKind::Open}};
  p.gravity = 1.0;
  p.grid_top = 3.0;  // few cells: the test measures bounces, not crossings
  const double z0 = 2.5, h = z0 - 0.5;
  InitialState<3> s;
  s.position = {{1.0, 1.0, z0}};
  s.velocity = {{0.0, 0.0, 0.0}};
  Simulation<3> sim(p, s);
  const double period = 2 * std::sqrt(2 * h);
  const std::uint64_t bounces = 1000000;
  // First contact at sqrt(2h), then one per period: run to the middle of the last flight.
  const double t_end = std::sqrt(2 * h) + (bounces - 0.5) * period;
  sim.run_until(t_end);
  EXPECT_EQ(sim.stats().wall_collisions, bounces);
  // At mid-flight the particle is at its apex.
  const auto snap = sim.snapshot();
  EXPECT_NEAR(snap.position[0][2], z0, 1e-8);
  EXPECT_NEAR(snap.velocity[0][2], 0.0, 1e-8);
  const double energy = snap.position[0][2] + 0.5 * snap.velocity[0][2] * snap.velocity[0][2];
  EXPECT_NEAR(energy, z0, 1e-9);
  EXPECT_EQ(sim.stats().overlapped_pairs + sim.stats().receding_walls, 0u);
}

template <int D>
void elastic_conservation(std::size_t N, double packing, std::uint64_t events) {
  auto p = periodic_box<D>(periodic_box_side<D>(N, packing));
  p.seed = 7;
  Simulation<D> sim(p, perturbed_lattice(p, N, packing, 1.0));
  const auto r0 = sim.measure();
  sim.run_for_events(events);
  const auto r1 = sim.measure();
  // Round-off per collision ~1e-16 relative, random walk over 10^6 events: ~1e-13.
  EXPECT_NEAR(r1.kinetic_energy / r0.kinetic_energy, 1.0, 1e-11);
  for (int k = 0; k < D; ++k) EXPECT_NEAR(r1.momentum[k], 0.0, 1e-10 * std::sqrt(double(N)));
  EXPECT_GT(sim.stats().pair_collisions, events / 4);
  EXPECT_EQ(sim.stats().overlapped_pairs, 0u);
  sim.check_state(1e-10);
}

TEST(ElasticGas, EnergyAndMomentumOverMillionEvents3D) { elastic_conservation<3>(1000, 0.3, 1000000); }
TEST(ElasticGas, EnergyAndMomentumOverMillionEvents2D) { elastic_conservation<2>(1000, 0.5, 1000000); }

// Every event followed by a full check of all pairs and cell memberships.
template <int D>
void no_overlaps(SystemParams<D> p, const InitialState<D>& s, std::uint64_t events) {
  p.validate = Validation::Full;
  Simulation<D> sim(p, s);
  EXPECT_NO_THROW(sim.run_for_events(events));
  EXPECT_EQ(sim.stats().events, events);
}

TEST(NoOverlap, DensePeriodicGas3D) {
  auto p = periodic_box<3>(periodic_box_side<3>(200, 0.45));
  no_overlaps<3>(p, perturbed_lattice(p, 200, 0.45, 1.0), 30000);
}

TEST(NoOverlap, InelasticBedOnThermalFloor2D) {
  auto p = bed<2>(6.0, WallSpec{WallKind::Thermal, 1.0, 5.0});
  p.restitution = 0.8;
  p.tc = 1e-4;
  no_overlaps<2>(p, perturbed_lattice(p, 60, 0.6, 1.0), 50000);
}

// Binary mixture (diameters 1 and 0.7, masses ~ d^3): per-particle arrays, no overlaps, energy
// and momentum conserved.
TEST(NoOverlap, BinaryMixture3D) {
  const std::size_t N = 150;
  auto p = periodic_box<3>(periodic_box_side<3>(N, 0.35));
  p.validate = Validation::Full;
  auto s = perturbed_lattice(p, N, 0.35, 1.0);
  for (std::size_t i = 0; i < N; ++i) {
    s.diameter.push_back(i % 2 ? 0.7 : 1.0);
    s.mass.push_back(i % 2 ? 0.343 : 1.0);
  }
  Simulation<3> sim(p, s);
  const auto r0 = sim.measure();
  sim.run_for_events(10000);
  const auto r1 = sim.measure();
  EXPECT_NEAR(r1.kinetic_energy / r0.kinetic_energy, 1.0, 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r1.momentum[k], r0.momentum[k], 1e-12 * std::sqrt(double(N)));
  EXPECT_GT(sim.stats().pair_collisions, 2500u);
}

// Most particles fly above grid_top and live in the last, unbounded cell row.
TEST(NoOverlap, GasAboveTheGridInTheUnboundedRow) {
  auto p = bed<3>(4.0, WallSpec{WallKind::Thermal, 1.0, 10.0});
  p.grid_top = 2.0;
  no_overlaps<3>(p, perturbed_lattice(p, 40, 0.2, 10.0), 30000);
}

TEST(NoOverlap, DissipativeBoxWithLid3D) {
  SystemParams<3> p;
  for (int k = 0; k < 3; ++k) {
    p.lo[k] = 0;
    p.hi[k] = 5;
    p.walls[k] = {WallSpec{WallKind::Dissipative, 0.9}, WallSpec{WallKind::Elastic}};
  }
  p.walls[2][0] = WallSpec{WallKind::Thermal, 1.0, 2.0};
  p.gravity = 1.0;
  p.restitution = 0.9;
  p.v_min = 1e-3;
  no_overlaps<3>(p, perturbed_lattice(p, 50, 0.3, 1.0), 30000);
}

// The AVX-512 pair scan (3D) against the portable one: the same trajectories bit for bit, on
// systems that take each of its paths: interior cells and periodic images, gravity with a
// thermal floor, the TC law and an open top, polydisperse and rough particles.
namespace {

struct PortableScan {  // GW_PORTABLE_SCAN set while it lives, then as it was
  PortableScan() : was_set(std::getenv("GW_PORTABLE_SCAN") != nullptr) { setenv("GW_PORTABLE_SCAN", "1", 1); }
  ~PortableScan() {
    if (!was_set) unsetenv("GW_PORTABLE_SCAN");
  }
  PortableScan(const PortableScan&) = delete;
  PortableScan& operator=(const PortableScan&) = delete;
  bool was_set;
};

void expect_scans_agree(const char* name, const SystemParams<3>& p, const InitialState<3>& s, std::uint64_t events) {
  SCOPED_TRACE(name);
  Simulation<3> wide(p, s);
  ASSERT_TRUE(wide.wide_scan());
  SystemParams<3> q = p;
  q.portable_scan = true;
  auto portable = std::make_unique<Simulation<3>>(q, s);
  ASSERT_FALSE(portable->wide_scan());
  wide.run_for_events(events);
  portable->run_for_events(events);
  EXPECT_EQ(wide.stats().pair_collisions, portable->stats().pair_collisions);
  EXPECT_EQ(wide.stats().wall_collisions, portable->stats().wall_collisions);
  EXPECT_EQ(wide.stats().cell_crossings, portable->stats().cell_crossings);
  EXPECT_EQ(wide.stats().stale_events, portable->stats().stale_events);
  EXPECT_GT(wide.stats().pair_collisions, events / 4);
  const auto a = wide.snapshot();
  const auto b = portable->snapshot();
  ASSERT_EQ(a.position.size(), b.position.size());
  EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), a.position.size_bytes()), 0);
  EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), a.velocity.size_bytes()), 0);
  ASSERT_EQ(a.angular_velocity.size(), b.angular_velocity.size());
  if (!a.angular_velocity.empty()) {  // smooth particles: empty spans, whose data() may be null
    EXPECT_EQ(std::memcmp(a.angular_velocity.data(), b.angular_velocity.data(), a.angular_velocity.size_bytes()), 0);
  }
}

}  // namespace

// The speed options select the scan and the huge-page advice; GW_PORTABLE_SCAN overrides the
// parameter for a whole process; a checkpoint keeps the options.
TEST(WideScan, ChosenByTheParameterOrTheEnvironment) {
  auto p = periodic_box<3>(periodic_box_side<3>(300, 0.3));
  const auto init = perturbed_lattice(p, 300, 0.3, 1.0);
  if (!Simulation<3>(p, init).wide_scan())
    GTEST_SKIP() << "the AVX-512 scan is off (no AVX-512 on this CPU, or GW_PORTABLE_SCAN is set)";
  {
    PortableScan scope;
    EXPECT_FALSE(Simulation<3>(p, init).wide_scan());
  }
  p.portable_scan = true;
  p.huge_pages = false;
  Simulation<3> sim(p, init);
  EXPECT_FALSE(sim.wide_scan());
  sim.run_for_events(1000);
  const auto path = gw::test::scratch_path("gw_particles_speed_options", ".h5");
  sim.save_checkpoint(path);
  Simulation<3> restored(path);
  std::filesystem::remove(path);
  EXPECT_TRUE(restored.params().portable_scan);
  EXPECT_FALSE(restored.params().huge_pages);
  EXPECT_FALSE(restored.wide_scan());
}

TEST(WideScan, SameTrajectoriesAsThePortableScan) {
  {
    auto p = periodic_box<3>(periodic_box_side<3>(300, 0.3));
    if (!Simulation<3>(p, perturbed_lattice(p, 300, 0.3, 1.0)).wide_scan())
      GTEST_SKIP() << "the AVX-512 scan is off (no AVX-512 on this CPU, or GW_PORTABLE_SCAN is set)";
  }
  {
    auto p = periodic_box<3>(periodic_box_side<3>(2000, 0.3));  // 12^3 cells: most are interior
    expect_scans_agree("elastic gas", p, perturbed_lattice(p, 2000, 0.3, 1.0), 100000);
  }
  {
    auto p = bed<3>(6.0, WallSpec{WallKind::Thermal, 1.0, 50.0});
    p.restitution = 0.9;
    p.tc = 1e-4;
    expect_scans_agree("bed on a thermal floor", p, perturbed_lattice(p, 300, 0.3, 50.0), 100000);
  }
  {
    const std::size_t N = 600;
    auto p = periodic_box<3>(periodic_box_side<3>(N, 0.35));
    auto s = perturbed_lattice(p, N, 0.35, 1.0);
    for (std::size_t i = 0; i < N; ++i) {
      s.diameter.push_back(i % 2 ? 0.7 : 1.0);
      s.mass.push_back(i % 2 ? 0.343 : 1.0);
    }
    expect_scans_agree("binary mixture", p, s, 50000);
  }
  {
    auto p = periodic_box<3>(periodic_box_side<3>(600, 0.3));
    p.restitution = 0.9;
    p.rough = true;
    p.tangential_restitution = 0.4;
    p.friction = 0.3;
    p.tc = 1e-3;
    expect_scans_agree("rough gas", p, perturbed_lattice(p, 600, 0.3, 1.0), 50000);
  }
}

template <int D>
std::vector<Vec<D>> run_positions(const SystemParams<D>& p, std::size_t N, double t) {
  Simulation<D> sim(p, perturbed_lattice(p, N, 0.5, 2.0));
  sim.run_until(t);
  auto s = sim.snapshot();
  return {s.position.begin(), s.position.end()};
}

TEST(Reproducibility, SameSeedSameTrajectory) {
  auto p = bed<2>(8.0, WallSpec{WallKind::Thermal, 1.0, 10.0});
  p.restitution = 0.9;
  p.seed = 42;
  const auto a = run_positions<2>(p, 80, 30.0);
  const auto b = run_positions<2>(p, 80, 30.0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 2; ++k) ASSERT_EQ(a[i][k], b[i][k]) << "particle " << i;
  p.seed = 43;  // and a different seed gives a different trajectory
  const auto c = run_positions<2>(p, 80, 30.0);
  bool differ = false;
  for (std::size_t i = 0; i < a.size(); ++i) differ = differ || a[i][1] != c[i][1];
  EXPECT_TRUE(differ);
}

// The engine keeps last-collision times only for a law with the TC model. A TC law set after a
// law without it starts without history: times from before the gap would be stale.
TEST(TcModel, HistoryStartsAfterAPeriodWithoutTheModel) {
  const double L = periodic_box_side<3>(200, 0.3);
  auto p = periodic_box<3>(L);
  p.restitution = 0.9;
  p.tc = 1e9;  // every collision of a particle after its first one is elastic
  Simulation<3> sim(p, perturbed_lattice(p, 200, 0.3, 1.0));
  sim.run_for_events(4000);
  ASSERT_GT(sim.stats().elastic_by_tc, 0u);
  sim.set_pair_law(std::make_unique<SmoothPairLaw<3>>(0.9, 0.0, 0.0));
  sim.run_for_events(4000);
  sim.set_pair_law(std::make_unique<SmoothPairLaw<3>>(0.9, 1e9, 0.0));
  const Statistics before = sim.stats();
  while (sim.stats().pair_collisions == before.pair_collisions) sim.run_for_events(1);
  EXPECT_EQ(sim.stats().elastic_by_tc, before.elastic_by_tc);  // both partners: no history
  sim.run_for_events(4000);
  EXPECT_GT(sim.stats().elastic_by_tc, before.elastic_by_tc);  // their second collisions are
}

TEST(Observers, CollisionRecordsCloseTheEnergyBudget) {
  struct Budget : Observer<2> {
    double delta = 0;
    std::uint64_t pairs = 0, walls = 0;
    bool wants_collisions() const override { return true; }
    void on_collision(const CollisionRecord<2>& c) override {
      delta += c.energy_change_i + c.energy_change_j;
      (c.j == kWall ? walls : pairs)++;
    }
  } budget;
  auto p = bed<2>(6.0, WallSpec{WallKind::Thermal, 1.0, 10.0});
  p.restitution = 0.9;
  Simulation<2> sim(p, perturbed_lattice(p, 40, 0.5, 1.0));
  sim.add_observer(&budget);
  const auto r0 = sim.measure();
  sim.run_until(20.0);
  const auto r1 = sim.measure();
  // Kinetic + potential energy changes only at collisions.
  const double E0 = r0.kinetic_energy + 40 * r0.centre_of_mass[1];
  const double E1 = r1.kinetic_energy + 40 * r1.centre_of_mass[1];
  EXPECT_NEAR(E1 - E0, budget.delta, 1e-9 * std::abs(E0));
  EXPECT_EQ(budget.pairs, sim.stats().pair_collisions);
  EXPECT_EQ(budget.walls, sim.stats().wall_collisions);
}

namespace {
// The checkpoint tests' system: 150 spheres on a thermal floor, inelastic, with the TC model.
SystemParams<3> checkpoint_bed() {
  auto p = bed<3>(6.0, WallSpec{WallKind::Thermal, 1.0, 20.0});
  p.restitution = 0.9;
  p.tc = 1e-4;
  return p;
}
// Runs (p, init) to t_save and writes a checkpoint there.
void write_checkpoint_at(const SystemParams<3>& p, const InitialState<3>& init, double t_save,
                         const std::filesystem::path& path) {
  Simulation<3> b(p, init);
  b.run_until(t_save);
  b.save_checkpoint(path);
}
void expect_same_state(Simulation<3>& a, Simulation<3>& c) {
  EXPECT_EQ(a.stats().events, c.stats().events);
  EXPECT_EQ(a.stats().pair_collisions, c.stats().pair_collisions);
  const auto sa = a.snapshot();
  const auto sc = c.snapshot();
  for (std::size_t i = 0; i < sa.position.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(sa.position[i][k], sc.position[i][k]) << i;
      ASSERT_EQ(sa.velocity[i][k], sc.velocity[i][k]) << i;
    }
}
}  // namespace

TEST(Checkpoint, RestartIsBitExact) {
  auto p = checkpoint_bed();
  p.sample_interval = 1.0;
  p.reorder_interval = 5000;
  const auto init = perturbed_lattice(p, 150, 0.35, 1.0);
  Simulation<3> a(p, init);
  a.run_until(20.0);
  const auto path = gw::test::scratch_path("gw_particles_checkpoint_test", ".h5");
  write_checkpoint_at(p, init, 8.0, path);
  Simulation<3> c(path);
  c.run_until(20.0);
  std::filesystem::remove(path);
  EXPECT_GT(a.stats().reorders, 0u);
  expect_same_state(a, c);
  ASSERT_EQ(a.time_series().size(), c.time_series().size());
  EXPECT_EQ(a.time_series().back().kinetic_energy, c.time_series().back().kinetic_energy);
  EXPECT_EQ(a.stats().wall_collisions, c.stats().wall_collisions);
  EXPECT_EQ(a.stats().reorders, c.stats().reorders);
}

namespace {
// Raw byte datasets of a checkpoint (the engine stores its arrays verbatim as uint8).
std::vector<unsigned char> read_raw(hid_t f, const char* name) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  std::vector<unsigned char> bytes(n);
  H5Dread(ds, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
  H5Sclose(space);
  H5Dclose(ds);
  return bytes;
}
void replace_raw(hid_t f, const char* name, const void* data, std::size_t n) {
  if (H5Lexists(f, name, H5P_DEFAULT) > 0) H5Ldelete(f, name, H5P_DEFAULT);
  const hsize_t dims[1] = {n};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  const hid_t ds = H5Dcreate2(f, name, H5T_NATIVE_UINT8, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(ds);
  H5Sclose(space);
}
// Writes a checkpoint of the checkpoint bed at t = 5, turns it into the older format `version`
// (every older format: the scalars block without the last counter; then `rewrite` on the open
// file) and checks that it resumes to t = 12 exactly as the uninterrupted run, without the TC
// model at walls.
template <class Rewrite>
void expect_older_format_resumes(const std::filesystem::path& path, int version, Rewrite rewrite) {
  const auto p = checkpoint_bed();
  const auto init = perturbed_lattice(p, 150, 0.35, 1.0);
  Simulation<3> a(p, init);
  a.run_until(12.0);
  write_checkpoint_at(p, init, 5.0, path);
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const auto scalars = read_raw(f, "scalars");
    replace_raw(f, "scalars", scalars.data(), scalars.size() - sizeof(std::uint64_t));
    rewrite(f);
    replace_raw(f, "format_version", &version, sizeof version);
    H5Fclose(f);
  }
  Simulation<3> c(path);
  EXPECT_FALSE(c.params().wall_tc);
  c.run_until(12.0);
  expect_same_state(a, c);
  EXPECT_EQ(c.stats().wall_elastic_by_tc, 0u);
}
}  // namespace

// A checkpoint of format 2 stored the event queue as a 4-ary heap of {time, id} entries instead
// of one time per particle. Rewriting a current checkpoint into that form (entries in an order
// that is not the id order, as in a heap) must resume exactly like the current form.
TEST(Checkpoint, Version2HeapQueueResumesBitExact) {
  const auto path = gw::test::scratch_path("gw_particles_checkpoint_v2_test", ".h5");
  struct HeapEntry {  // the version-2 layout
    double time;
    std::uint32_t id;
  };
  expect_older_format_resumes(path, 2, [](hid_t f) {
    const auto raw = read_raw(f, "queue_times");
    std::vector<double> times(raw.size() / sizeof(double));
    std::memcpy(times.data(), raw.data(), raw.size());
    ASSERT_EQ(times.size(), 150u);
    std::vector<HeapEntry> heap;
    for (std::size_t k = times.size(); k-- > 0;) heap.push_back({times[k], static_cast<std::uint32_t>(k)});
    H5Ldelete(f, "queue_times", H5P_DEFAULT);
    replace_raw(f, "queue_heap", heap.data(), heap.size() * sizeof(HeapEntry));
  });
  {  // a heap that misses an entry is refused
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const auto raw = read_raw(f, "queue_heap");
    replace_raw(f, "queue_heap", raw.data(), raw.size() - sizeof(HeapEntry));
    H5Fclose(f);
  }
  EXPECT_THROW(Simulation<3>{path}, gw::InputError);
  std::filesystem::remove(path);
}

// A checkpoint whose per-particle arrays (events, collision times, ids, cell lists) are shorter
// than its particles (a truncated or foreign file) is refused with an input error, not read past
// their end.
TEST(Checkpoint, TruncatedPerParticleArraysAreRefused) {
  const auto p = checkpoint_bed();
  const auto init = perturbed_lattice(p, 150, 0.35, 1.0);
  const auto path = gw::test::scratch_path("gw_particles_checkpoint_truncated_test", ".h5");
  for (const char* name : {"events", "t_last", "ids", "cell_index", "cell_prev"}) {
    write_checkpoint_at(p, init, 2.0, path);
    EXPECT_NO_THROW(Simulation<3>{path});
    {
      const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      ASSERT_GE(f, 0);
      const auto raw = read_raw(f, name);
      replace_raw(f, name, raw.data(), raw.size() - raw.size() / 150);  // one particle fewer
      H5Fclose(f);
    }
    EXPECT_THROW(Simulation<3>{path}, gw::InputError) << name;
  }
  std::filesystem::remove(path);
}

namespace {
// Sets one double of a dataset (read whole, written back).
void poke_double(const std::filesystem::path& path, const char* name, std::size_t index, double value) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  v.at(index) = value;
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
}
// The message of the InputError that f throws ("" if it throws none).
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const gw::InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// A NaN or infinite coordinate or velocity is refused wherever a state enters the engine (an
// initial state, an H5MD frame, a checkpoint), naming the particle and the file.
TEST(NonFiniteState, IsRefusedNamingParticleAndFile) {
  auto p = checkpoint_bed();
  const auto init = perturbed_lattice(p, 150, 0.35, 1.0);
  for (const double bad : {std::nan(""), HUGE_VAL}) {
    auto broken = init;
    broken.velocity[7][2] = bad;
    EXPECT_NE(input_error([&] { Simulation<3>(p, broken); }).find("particle 7"), std::string::npos);
  }
  const auto ckpt = gw::test::scratch_path("gw_particles_nonfinite_ckpt", ".h5");
  write_checkpoint_at(p, init, 2.0, ckpt);
  EXPECT_NO_THROW(Simulation<3>{ckpt});
  // readable_* are copies; the engine reads "particles" (64-byte records: x, v, t, ...).
  {
    const hid_t f = H5Fopen(ckpt.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    auto raw = read_raw(f, "particles");
    double x;
    std::memcpy(&x, raw.data() + 64 * 5, sizeof x);
    x = std::nan("");
    std::memcpy(raw.data() + 64 * 5, &x, sizeof x);
    replace_raw(f, "particles", raw.data(), raw.size());
    H5Fclose(f);
  }
  const auto msg = input_error([&] { Simulation<3>{ckpt}; });
  EXPECT_NE(msg.find(ckpt.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
  std::filesystem::remove(ckpt);
  // An H5MD frame (initial.file) with a NaN velocity.
  auto q = periodic_box<2>(10.0);
  q.sample_interval = 0.5;
  const auto traj = gw::test::scratch_path("gw_particles_nonfinite_traj", ".h5");
  {
    Simulation<2> sim(q, perturbed_lattice(q, 30, 0.0, 1.0));
    H5mdWriter<2> w({traj, "name = \"test\"", "tester", 1}, sim.box(), sim.size());
    sim.add_observer(&w);
    sim.run_until(1.9);
    w.close();
  }
  EXPECT_NO_THROW(read_h5md_frame<2>(traj, -1));
  poke_double(traj, "/particles/all/velocity/value", 3 * 60 + 2 * 12 + 1, std::nan(""));  // frame 3, particle 12
  const auto m2 = input_error([&] { read_h5md_frame<2>(traj, -1); });
  EXPECT_NE(m2.find(traj.string()), std::string::npos) << m2;
  EXPECT_NE(m2.find("particle 12"), std::string::npos) << m2;
  std::filesystem::remove(traj);
}

// The checkpoint's readable seed attribute is the seed exactly, also above 2^53.
TEST(Checkpoint, ReadableSeedIsExact) {
  auto p = checkpoint_bed();
  p.seed = 0xfffffffffffffffdull;
  const auto path = gw::test::scratch_path("gw_particles_seed_ckpt", ".h5");
  write_checkpoint_at(p, perturbed_lattice(p, 150, 0.35, 1.0), 1.0, path);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t a = H5Aopen(f, "seed", H5P_DEFAULT);
  std::uint64_t seed = 0;
  H5Aread(a, H5T_NATIVE_UINT64, &seed);
  H5Aclose(a);
  H5Fclose(f);
  std::filesystem::remove(path);
  EXPECT_EQ(seed, 0xfffffffffffffffdull);
}

// A checkpoint edited so that one particle sits on another is refused as an overlap (not as a
// particle outside its cell), as an input error naming the file.
TEST(Checkpoint, OverlapIsReportedAsOverlap) {
  const auto p = checkpoint_bed();
  const auto path = gw::test::scratch_path("gw_particles_overlap_ckpt", ".h5");
  write_checkpoint_at(p, perturbed_lattice(p, 150, 0.35, 1.0), 2.0, path);
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    auto raw = read_raw(f, "particles");
    std::memcpy(raw.data() + 64 * 5, raw.data() + 64 * 90, 7 * sizeof(double));  // x, v, t of 90
    double x0;
    std::memcpy(&x0, raw.data() + 64 * 5, sizeof x0);
    x0 += 0.3;  // 0.3 d beside particle 90
    std::memcpy(raw.data() + 64 * 5, &x0, sizeof x0);
    replace_raw(f, "particles", raw.data(), raw.size());
    H5Fclose(f);
  }
  const auto msg = input_error([&] { Simulation<3>{path}; });
  EXPECT_NE(msg.find("overlap of particles"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  std::filesystem::remove(path);
}

// In 2D the vertical axis is z, as in every case file: a disk below the floor says so.
TEST(InitialState, BelowTheFloorIsNamedInZ) {
  auto p = bed<2>(5.0, WallSpec{WallKind::Thermal, 1.0, 1.0});
  InitialState<2> init;
  init.position = {{1.0, 0.2}};
  init.velocity = {{0.0, 0.0}};
  const auto msg = input_error([&] { Simulation<2>(p, init); });
  EXPECT_NE(msg.find("at z = 0.2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("below the floor"), std::string::npos) << msg;
}

TEST(H5md, TrajectoryLayout) {
  auto p = periodic_box<2>(10.0);
  p.sample_interval = 0.5;
  const auto path = gw::test::scratch_path("gw_particles_h5md_test", ".h5");
  Simulation<2> sim(p, perturbed_lattice(p, 30, 0.0, 1.0));
  {
    H5mdWriter<2> w({path, "name = \"test\"", "tester", 2}, sim.box(), sim.size());
    sim.add_observer(&w);
    sim.run_until(4.9);  // samples at 0, 0.5, ..., 4.5: 10 samples, every 2nd written
    EXPECT_EQ(w.frames(), 5u);
    w.close();
  }
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t ds = H5Dopen2(f, "/particles/all/position/value", H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  hsize_t dims[3];
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 3);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_EQ(dims[0], 5u);
  EXPECT_EQ(dims[1], 30u);
  EXPECT_EQ(dims[2], 2u);
  std::vector<double> x(5 * 30 * 2);
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
  for (double v : x) {
    EXPECT_GE(v, 0.0);
    EXPECT_LT(v, 10.0);
  }
  std::vector<double> t(5);
  const hid_t ts = H5Dopen2(f, "/particles/all/position/time", H5P_DEFAULT);
  H5Dread(ts, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data());
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(t[k], 1.0 * k);
  int version[2] = {0, 0};
  const hid_t a = H5Aopen_by_name(f, "/h5md", "version", H5P_DEFAULT, H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT, version);
  EXPECT_EQ(version[0], 1);
  EXPECT_EQ(version[1], 1);
  EXPECT_GT(H5Aexists_by_name(f, "/parameters", "case", H5P_DEFAULT), 0);
  EXPECT_GT(H5Aexists_by_name(f, "/particles/all/box", "boundary", H5P_DEFAULT), 0);
  H5Aclose(a);
  H5Dclose(ts);
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
  // The last frame read back as an initial state equals the snapshot at t = 4.
  const auto back = read_h5md_frame<2>(path, -1);
  ASSERT_EQ(back.size(), 30u);
  EXPECT_EQ(back.position[7][0], x[4 * 60 + 14]);
  EXPECT_EQ(back.diameter.size(), 30u);
  EXPECT_THROW(read_h5md_frame<2>(path, 5), gw::InputError);
  EXPECT_THROW(read_h5md_frame<3>(path, 0), gw::InputError);
  std::filesystem::remove(path);
  // Built-in time series: one row per sample, as CSV (two header lines).
  ASSERT_EQ(sim.time_series().size(), 10u);
  EXPECT_NEAR(sim.time_series()[3].time, 1.5, 1e-15);
  const auto csv = gw::test::scratch_path("gw_particles_series_test", ".csv");
  write_time_series_csv<2>(csv, sim.time_series());
  std::ifstream in(csv);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 12);
  std::filesystem::remove(csv);
}

// A ball dropped on a dissipative floor (r_w = 0.5) settles into elastic micro-bounces at the
// wall cut-off speed instead of collapsing (which would stall the run); without a cut-off the
// engine refuses the parameters.
TEST(DissipativeFloor, RestingParticleNeitherStallsNorSinks) {
  SystemParams<2> p;
  p.hi[0] = 4;
  p.walls[0] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  p.walls[1] = {WallSpec{WallKind::Dissipative, 0.5}, WallSpec{WallKind::Open}};
  p.gravity = 1.0;
  InitialState<2> s;
  s.position = {{1.5, 3.0}};
  s.velocity = {{0.0, 0.0}};
  EXPECT_THROW(Simulation<2>(p, s), gw::InputError);
  p.wall_v_min = 1e-3;
  Simulation<2> sim(p, s);
  sim.run_until(50.0);
  const auto snap = sim.snapshot();
  // Speed at the floor stays at most the cut-off (then elastic): height below v^2/2g = 5e-7.
  EXPECT_GE(snap.position[0][1], 0.5 - 1e-12);
  EXPECT_LE(snap.position[0][1], 0.5 + 1e-6);
  // Elastic micro-bounces of period ~2 v/g: about 50 / 2e-3 collisions, not infinitely many.
  EXPECT_LT(sim.stats().wall_collisions, 100000u);
  EXPECT_EQ(sim.stats().wall_speed_floor, 0u);
}

namespace {
// A ball dropped from z = 3 on a dissipative floor (r_w = 0.9, cut-off 1e-5), TC time
// tc = 1e-2: the system of the TC model at walls.
SystemParams<2> resting_ball_params(bool wall_tc) {
  SystemParams<2> p;
  p.hi[0] = 4;
  p.walls[0] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  p.walls[1] = {WallSpec{WallKind::Dissipative, 0.9}, WallSpec{WallKind::Open}};
  p.gravity = 1.0;
  p.restitution = 0.9;
  p.tc = 1e-2;
  p.wall_v_min = 1e-5;
  p.wall_tc = wall_tc;
  return p;
}
InitialState<2> resting_ball() {
  InitialState<2> s;
  s.position = {{1.5, 3.0}};
  s.velocity = {{0.0, 0.0}};
  return s;
}
double ball_energy(Simulation<2>& sim) {
  const auto snap = sim.snapshot();
  return snap.position[0][1] + 0.5 * (snap.velocity[0][0] * snap.velocity[0][0] + snap.velocity[0][1] * snap.velocity[0][1]);
}
}  // namespace

// The bounces of a ball on a dissipative floor shorten by r_w each: they accumulate (at t = 45
// here) and, without the TC model at walls, continue as elastic micro-bounces at the cut-off
// speed, 2 v_min / g apart (5e4 per time unit). With it, a bounce less than tc after the previous
// one is elastic: the bounces stop shortening at the first interval below tc, which is at least
// r_w tc, so a resting ball collides between 1 / tc and 1 / (r_w tc) times per time unit, each
// collision elastic by the TC model and the energy constant.
TEST(WallTc, RestingBallCollidesAtMostOncePerTcTimesRw) {
  const auto p = resting_ball_params(true);
  Simulation<2> with(p, resting_ball());
  with.run_until(60.0);
  const double e60 = ball_energy(with);
  const Statistics s60 = with.stats();
  with.run_until(70.0);
  const std::uint64_t n = with.stats().wall_collisions - s60.wall_collisions;
  EXPECT_GE(double(n), 10 / p.tc - 1);
  EXPECT_LE(double(n), 10 / (0.9 * p.tc) + 1);
  EXPECT_EQ(with.stats().wall_elastic_by_tc - s60.wall_elastic_by_tc, n);
  EXPECT_NEAR(ball_energy(with), e60, 1e-12);
  // The energy balance over the whole run: the floor took what the ball lost (E(0) = 3).
  EXPECT_NEAR(ball_energy(with) - 3.0, with.stats().wall_energy_input, 1e-12);
  EXPECT_EQ(with.stats().wall_speed_floor, 0u);
  EXPECT_LT(ball_energy(with) - 0.5, p.tc * p.tc / 8);  // at rest: bounces of height < g tc^2 / 8

  Simulation<2> without(resting_ball_params(false), resting_ball());
  without.run_until(60.0);
  const std::uint64_t before = without.stats().wall_collisions;
  without.run_until(70.0);
  const std::uint64_t m = without.stats().wall_collisions - before;
  EXPECT_GT(m, 100 * n);  // 2 v_min / g = 2e-5 apart: 5e5 in 10 time units
  EXPECT_EQ(without.stats().wall_elastic_by_tc, 0u);
}

// The TC model at walls changes nothing where no wall dissipates, nor without the TC model
// (tc = 0): the trajectories stay bit for bit.
TEST(WallTc, NoChangeWithoutDissipativeWallsOrWithoutTc) {
  auto same = [](auto p, const auto& init, double t) {
    p.wall_tc = false;
    Simulation<3> a(p, init);
    p.wall_tc = true;
    Simulation<3> b(p, init);
    a.run_until(t);
    b.run_until(t);
    EXPECT_EQ(b.stats().wall_elastic_by_tc, 0u);
    expect_same_state(a, b);
  };
  auto elastic = bed<3>(6.0, WallSpec{WallKind::Elastic});
  elastic.restitution = 0.9;
  elastic.tc = 1e-4;
  same(elastic, perturbed_lattice(elastic, 150, 0.35, 5.0), 10.0);
  auto dissipative = bed<3>(6.0, WallSpec{WallKind::Dissipative, 0.8});
  dissipative.restitution = 0.9;
  dissipative.wall_v_min = 1e-4;
  same(dissipative, perturbed_lattice(dissipative, 150, 0.35, 5.0), 10.0);
}

// The laws: a recent collision makes a dissipative wall elastic (a rough one also smooth) and is
// counted; an elastic wall has nothing to count.
TEST(WallTc, LawsActElasticallyOnARecentCollision) {
  Vec<3> v{0.3, -0.2, -1.0};
  WallContact<3> c;
  c.axis = 2;
  c.v = &v;
  c.recent = true;
  ReflectingWall<3>(0.9, 1e-4).collide(c);
  EXPECT_EQ(v[2], 1.0);
  EXPECT_TRUE(c.elastic_by_tc);
  v[2] = -1.0;
  ReflectingWall<3>(1.0, 0.0).collide(c);
  EXPECT_EQ(v[2], 1.0);
  EXPECT_FALSE(c.elastic_by_tc);
  // Rough: no tangential impulse, no change of spin.
  Spin<3> w{1.0, 2.0, 3.0};
  v = {0.3, -0.2, -1.0};
  c.w = &w;
  c.I = 0.1;
  RoughWall<3>(0.9, WaltonTangential{0.4, 0.3, 0.3}, 1e-4).collide(c);
  EXPECT_EQ(v, (Vec<3>{0.3, -0.2, 1.0}));
  EXPECT_EQ(w, (Spin<3>{1.0, 2.0, 3.0}));
  EXPECT_TRUE(c.elastic_by_tc);
  c.recent = false;
  v[2] = -1.0;
  RoughWall<3>(0.9, WaltonTangential{0.4, 0.3, 0.3}, 1e-4).collide(c);
  EXPECT_NEAR(v[2], 0.9, 1e-15);
  EXPECT_NE(w, (Spin<3>{1.0, 2.0, 3.0}));
  EXPECT_FALSE(c.elastic_by_tc);
}

// A run with the TC model at walls continues from a checkpoint bit for bit (the collision times,
// the switch and the counter are in the checkpoint).
TEST(Checkpoint, WallTcRestartIsBitExact) {
  auto p = bed<3>(6.0, WallSpec{WallKind::Dissipative, 0.8});
  p.restitution = 0.9;
  p.tc = 1e-2;  // long, so that many wall collisions are made elastic
  p.wall_v_min = 1e-4;
  p.wall_tc = true;
  const auto init = perturbed_lattice(p, 150, 0.35, 1.0);
  Simulation<3> a(p, init);
  a.run_until(20.0);
  ASSERT_GT(a.stats().wall_elastic_by_tc, 0u);
  const auto path = gw::test::scratch_path("gw_particles_checkpoint_wall_tc_test", ".h5");
  write_checkpoint_at(p, init, 8.0, path);
  Simulation<3> c(path);
  EXPECT_TRUE(c.params().wall_tc);
  c.run_until(20.0);
  std::filesystem::remove(path);
  expect_same_state(a, c);
  EXPECT_EQ(a.stats().wall_collisions, c.stats().wall_collisions);
  EXPECT_EQ(a.stats().wall_elastic_by_tc, c.stats().wall_elastic_by_tc);
}

// A checkpoint of format 5 has no wall_tc in its params (padding there) and a scalars block
// without the last counter: it resumes as it ran, without the TC model at walls, bit for bit.
TEST(Checkpoint, Version5ResumesWithoutWallTc) {
  const auto path = gw::test::scratch_path("gw_particles_checkpoint_v5_test", ".h5");
  expect_older_format_resumes(path, 5, [](hid_t f) {
    auto params = read_raw(f, "params");
    SystemParams<3> q;
    ASSERT_EQ(params.size(), sizeof q);
    std::memcpy(&q, params.data(), sizeof q);
    reinterpret_cast<unsigned char&>(q.wall_tc) = 0xa5;  // what padding may hold
    replace_raw(f, "params", &q, sizeof q);
  });
  std::filesystem::remove(path);
}
