// Closed vibrated box: the lid moves with the box (docs/particles.md, "Vibrated containers").
// The lid and stroboscopic sampling from a case file: tests/compare/test_case_engine.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "gw/common/error.hpp"
#include "gw/particles/initial_state.hpp"
#include "gw/particles/simulation.hpp"
#include "gw/particles/vibration.hpp"
#include "helpers.hpp"
#include "wall_roots.hpp"

namespace gw::particles {
namespace {

using vibration::FloorMotion;
using vibration::MovingWall;
constexpr double kPi = std::numbers::pi;

// ------------------------------------------------------------------ lid root finders

using test::WallSide;

// Against a dense scan: no penetration deeper than 1e-10 before the returned time (or within the
// search window when none is returned); at a returned time the particle touches the lid and
// approaches it.
void check_lid_roots(DriveShape shape, double A, double w) {
  const double g = 1.0;
  const FloorMotion f(shape, A, w);
  int found = 0, checked = 0;
  for (const auto& c : test::adversarial_starts(f, WallSide::lid, g, 11u + static_cast<unsigned>(w))) {
    const double window = 4 * f.period() + std::max(0.0, 2 * c.v / g);
    const double t = f.first_contact(c.t0, c.h, c.v, g, c.t0 + window, nullptr, MovingWall::Lid);
    const double end = std::isfinite(t) ? t : c.t0 + window;
    const double s = end - c.t0;
    if (std::isfinite(t)) {
      EXPECT_NEAR(test::wall_gap(f, WallSide::lid, c.t0, c.h, c.v, g, s), 0.0, 1e-10)
          << c.t0 << " " << c.h << " " << c.v;
      EXPECT_GE(c.v - g * s - f.velocity(t), -1e-9);  // moving up relative to the lid
      ++found;
    }
    const int n = std::max(20000, static_cast<int>(200 * s / f.period()));
    const double first_pen = test::first_penetration(f, WallSide::lid, c.t0, c.h, c.v, g, s, 1e-10, n);
    EXPECT_FALSE(first_pen < end) << "missed lid root before " << t << ": penetration at " << first_pen;
    ++checked;
  }
  EXPECT_GT(checked, 400);
  EXPECT_GT(found, 250);  // most starts do reach the lid: the scan checks real roots
}

TEST(LidRoots, SineNeverMissesFirstRoot) {
  check_lid_roots(DriveShape::Sine, 0.1, 2 * kPi);
  check_lid_roots(DriveShape::Sine, 0.1, 100.0);  // S = 100
  check_lid_roots(DriveShape::Sine, 1.0, 12.0);   // S = 144, A = 1
}

TEST(LidRoots, BiparabolicNeverMissesFirstRoot) {
  check_lid_roots(DriveShape::Biparabolic, 0.1, 2 * kPi);
  check_lid_roots(DriveShape::Biparabolic, 0.1, 100.0);
  check_lid_roots(DriveShape::Biparabolic, 1.0, 12.0);
}

// ------------------------------------------------------------------ single ball, floor and lid

SystemParams<2> closed_box(DriveShape shape, double A, double w, double height, double r_w) {
  const WallKind kind = r_w < 1 ? WallKind::Dissipative : WallKind::Elastic;
  SystemParams<2> p = test::bed<2>(4.0, WallSpec{kind, r_w});
  p.hi[1] = height;
  p.walls[1][1] = WallSpec{kind, r_w};
  p.drive = {shape, A, w};
  return p;
}

// Wall collisions of the ball: floor (branch > 0) and lid (branch < 0), each checked against
// the wall position at the collision time (to the engine's time resolution).
struct WallHits : Observer<2> {
  const Simulation<2>* sim = nullptr;
  double lid_rest = 0;
  std::uint64_t floor = 0, lid = 0, beyond = 0;
  bool wants_collisions() const override { return true; }
  void on_collision(const CollisionRecord<2>& c) override {
    if (c.j != kWall) return;
    const auto& f = sim->floor_motion();
    const double tiny = 1e-9 + 2 * f.contact_tolerance(c.time, std::fabs(c.impulse[1]));
    const double z = c.position_i[1];
    if (c.branch[1] > 0) {
      ++floor;
      if (z - 0.5 < f.position(c.time) - tiny) ++beyond;
    } else if (c.branch[1] < 0) {
      ++lid;
      if (z + 0.5 > lid_rest + f.position(c.time) + tiny) ++beyond;
    }
  }
};

// >= 1e5 impacts on each wall at S = 100, the lid 2.5 d above the floor: after every event the ball
// is inside (Validation::Partners throws otherwise), every impact is at the walls' positions and
// no repair or capped search was needed.
void check_ball_between_walls(DriveShape shape) {
  const double A = 0.1, w = 100;
  SystemParams<2> p = closed_box(shape, A, w, 2.5, 0.95);
  p.wall_v_min = 1e-3;
  p.validate = Validation::Partners;
  InitialState<2> init;
  init.position = {{1.5, 1.0}};
  init.velocity = {{0.3, 2.0}};
  Simulation<2> sim(p, init);
  ASSERT_TRUE(sim.moving_lid());
  WallHits hits;
  hits.sim = &sim;
  hits.lid_rest = p.hi[1];
  sim.add_observer(&hits);
  std::uint64_t events = 0;
  while (std::min(hits.floor, hits.lid) < 100000) {
    sim.run_for_events(10000);
    ASSERT_GT(sim.stats().events, events) << "stalled";
    events = sim.stats().events;
  }
  EXPECT_EQ(hits.beyond, 0u);
  EXPECT_EQ(sim.stats().floor_repairs, 0u);
  EXPECT_EQ(sim.floor_root_stats().capped, 0u);
  const auto s = sim.snapshot();
  const double tol = 1e-9 + 2 * sim.floor_motion().contact_tolerance(sim.time(), 100.0);
  EXPECT_GE(s.position[0][1] - 0.5, s.box.floor_z - tol);
  EXPECT_LE(s.position[0][1] + 0.5, sim.lid_height() + tol);
  EXPECT_NEAR(sim.lid_height() - s.box.floor_z, 2.5, 1e-12);  // the box moves rigidly
}

TEST(VibratedLid, BallBetweenFloorAndLidSine) { check_ball_between_walls(DriveShape::Sine); }
TEST(VibratedLid, BallBetweenFloorAndLidBiparabolic) { check_ball_between_walls(DriveShape::Biparabolic); }

// A ball thrown straight up at a lid moving with the box leaves it with the lid's restitution
// relative to the lid: v' - u = -r_w (v - u), both shapes.
TEST(VibratedLid, RestitutionRelativeToTheLid) {
  for (auto shape : {DriveShape::Sine, DriveShape::Biparabolic}) {
    SystemParams<2> p = closed_box(shape, 0.2, 7.0, 3.0, 0.6);
    p.walls[1][0] = WallSpec{WallKind::Elastic};
    InitialState<2> init;
    init.position = {{2.0, 1.0}};
    init.velocity = {{0.0, 3.0}};
    Simulation<2> sim(p, init);
    struct First : Observer<2> {
      double t = -1, v_in = 0, v_out = 0;
      bool wants_collisions() const override { return true; }
      void on_collision(const CollisionRecord<2>& c) override {
        if (c.j != kWall || c.branch[1] >= 0 || t >= 0) return;
        const double dv = c.impulse[1];
        v_out = 0.5 * (dv + 2 * c.energy_change_i / dv);
        v_in = v_out - dv;
        t = c.time;
      }
    } first;
    sim.add_observer(&first);
    while (first.t < 0) sim.run_for_events(1);
    const double u = sim.floor_motion().velocity(first.t);
    EXPECT_GT(first.v_in - u, 0.0);
    EXPECT_NEAR(first.v_out - u, -0.6 * (first.v_in - u), 1e-12);
  }
}

// All pairs, cell memberships, the floor and the lid checked after every event in a closed box
// whose lid dips A = 0.6 below its rest level (two cell rows reach each wall); the energy balance
// closes with floor and lid both injecting energy.
TEST(VibratedLid, FullValidationAfterEveryEvent) {
  for (auto shape : {DriveShape::Sine, DriveShape::Biparabolic}) {
    SystemParams<3> p = test::bed<3>(4.0, WallSpec{WallKind::Dissipative, 0.8});
    p.hi[2] = 8.0;
    p.walls[2][1] = WallSpec{WallKind::Dissipative, 0.7};
    p.drive = {shape, 0.6, 8.0};
    p.restitution = 0.8;
    p.tc = 1e-5;
    p.v_min = p.wall_v_min = 1e-4;
    p.validate = Validation::Full;
    Simulation<3> sim(p, perturbed_lattice(p, 40, 0.2, 2.0));
    struct Lid : Observer<3> {
      std::uint64_t n = 0;
      bool wants_collisions() const override { return true; }
      void on_collision(const CollisionRecord<3>& c) override { n += c.j == kWall && c.branch[2] < 0; }
    } lid;
    sim.add_observer(&lid);
    sim.run_until(30.0);
    EXPECT_GT(lid.n, 50u);
    EXPECT_EQ(sim.stats().floor_repairs, 0u);
    EXPECT_EQ(sim.stats().overlapped_pairs, 0u);
  }
}

TEST(VibratedLid, LidMustBeAReflectingWall) {
  SystemParams<2> p = closed_box(DriveShape::Sine, 0.1, 10.0, 3.0, 1.0);
  p.walls[1][1] = WallSpec{WallKind::Thermal, 1.0, 1.0};
  InitialState<2> init;
  init.position = {{1.5, 1.0}};
  init.velocity = {{0.0, 0.0}};
  EXPECT_THROW(Simulation<2>(p, init), gw::InputError);
}

}  // namespace
}  // namespace gw::particles
