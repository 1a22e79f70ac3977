// Speed of the event-driven engine (one thread). Prints one JSON line per case:
//   bench_particles gas <N> <packing> [events]       3D elastic periodic gas
//   bench_particles leidenfrost2d [time]             2D thermal-wall column, l_x = 5, 12 layers
//   bench_particles bed3d [time]                     3D bed, 32 x 32 base, 10 800 spheres
//   bench_particles quasi2d [time]                   3D bed, 400 x 5 base, 24 000 spheres
//   bench_particles vibrated <column|wide|closed> <sine|biparabolic> [periods]
//                                                    vibrated 3D box, A = 0.1, r = 0.9, F = 12:
//                                                    column 5 x 5 (w = 30, S = 9, thesis sec. 5.4),
//                                                    wide 400 x 5 (w = 45, S = 20.25),
//                                                    closed: the column with a lid at 22 d moving with it
//   bench_particles walls <lx> <S> <time> [equilibration] [cpu budget s] [variant...]
//                                                    the narrow box of thesis ch. 4 (convection-narrow:
//                                                    lx x 5 base, F = 12, bi-parabolic A = 0.1, r = 0.9,
//                                                    tc = 1e-5) with elastic walls, dissipative x walls
//                                                    0.9 (DBC), and dissipative x, y walls and floor
//                                                    0.9 (variants elastic dbc all, "+tc": with the TC
//                                                    model at walls): where the wall collisions come
//                                                    from, and their cost; each phase stops at the budget
//   bench_particles all [events]                     the N x packing series and both beds
//   bench_particles hash                             final-state hashes of seven short reference runs
//                                                    (engine changes must keep every hash)
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "gw/particles/initial_state.hpp"
#include "gw/particles/simulation.hpp"

using namespace gw::particles;

namespace {

// CPU time of this process: the machine is shared, so wall time overstates the cost.
struct Clock {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
};
double wall_since(const Clock& c) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - c.wall).count();
}
double cpu_since(const Clock& c) { return double(std::clock() - c.cpu) / CLOCKS_PER_SEC; }

template <int D>
void report(const char* name, Simulation<D>& sim, const Statistics& s0, const Clock& clock,
            std::size_t N, double packing) {
  const double wall = cpu_since(clock), elapsed = wall_since(clock);
  const Statistics& s = sim.stats();
  const double coll = double(s.pair_collisions - s0.pair_collisions + s.wall_collisions - s0.wall_collisions);
  const double ev = double(s.events - s0.events);
  std::printf(
      "{\"case\":\"%s\",\"dim\":%d,\"N\":%zu,\"packing\":%.3f,\"events\":%.0f,\"collisions\":%.0f,"
      "\"cpu_s\":%.3f,\"wall_s\":%.3f,\"collisions_per_s\":%.4g,\"events_per_s\":%.4g,\"ns_per_event\":%.1f,"
      "\"bytes_per_particle\":%.1f,\"stale_fraction\":%.3f,\"repairs\":%llu,\"scan\":\"%s\"}\n",
      name, D, N, packing, ev, coll, wall, elapsed, coll / wall, ev / wall, 1e9 * wall / ev,
      sim.bytes_per_particle(), double(s.stale_events - s0.stale_events) / ev,
      static_cast<unsigned long long>(s.overlapped_pairs + s.receding_pairs + s.receding_walls +
                                      s.wall_speed_floor),
      sim.wide_scan() ? "avx512" : "portable");
  std::fflush(stdout);
}

void gas(std::size_t N, double packing, double events) {
  SystemParams<3> p;
  const double L = periodic_box_side<3>(N, packing);
  for (int k = 0; k < 3; ++k) {
    p.hi[k] = L;
    p.walls[k] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  }
  Simulation<3> sim(p, perturbed_lattice(p, N, packing, 1.0));
  sim.run_for_events(static_cast<std::uint64_t>(2.0 * double(N)));  // melt the lattice
  const Statistics s0 = sim.stats();
  const Clock t0;
  sim.run_for_events(static_cast<std::uint64_t>(events));
  report("gas3d", sim, s0, t0, N, packing);
}

void leidenfrost2d(double T) {
  SystemParams<2> p;
  p.hi[0] = 5;
  p.walls[0] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  p.walls[1] = {WallSpec{WallKind::Thermal, 1.0, 30.0}, WallSpec{WallKind::Open}};
  p.gravity = 1;
  p.restitution = 0.95;
  p.v_min = 1e-4;
  Simulation<2> sim(p, perturbed_lattice(p, 60, 0.6, 30.0));
  sim.run_until(100.0);  // reach the Leidenfrost state
  const Statistics s0 = sim.stats();
  const Clock t0;
  sim.run_until(100.0 + T);
  report("leidenfrost2d", sim, s0, t0, 60, 0.6);
}

void bed3d(double T) {
  SystemParams<3> p;
  for (int k = 0; k < 2; ++k) {
    p.hi[k] = 32;
    p.walls[k] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  }
  p.walls[2] = {WallSpec{WallKind::Thermal, 1.0, 50.0}, WallSpec{WallKind::Open}};
  p.gravity = 1;
  p.restitution = 0.9;
  p.tc = 1e-4;
  Simulation<3> sim(p, perturbed_lattice(p, 10800, 0.45, 50.0));
  sim.run_until(20.0);  // reach the Leidenfrost state
  const Statistics s0 = sim.stats();
  const Clock t0;
  sim.run_until(20.0 + T);
  report("bed3d", sim, s0, t0, 10800, 0.45);
}

// Wide quasi-2D bed of the issue: l_x = 400, l_y = 5, 12 layers (N = 12 l_x l_y), r = 0.9,
// TC model, thermal floor T0 = 50 as in bed3d.
void quasi2d(double T) {
  SystemParams<3> p;
  p.hi[0] = 400;
  p.hi[1] = 5;
  for (int k = 0; k < 2; ++k) p.walls[k] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
  p.walls[2] = {WallSpec{WallKind::Thermal, 1.0, 50.0}, WallSpec{WallKind::Open}};
  p.gravity = 1;
  p.restitution = 0.9;
  p.tc = 1e-4;
  Simulation<3> sim(p, perturbed_lattice(p, 24000, 0.35, 50.0));
  sim.run_until(20.0);
  const Statistics s0 = sim.stats();
  const Clock t0;
  sim.run_until(20.0 + T);
  report("quasi2d", sim, s0, t0, 24000, 0.35);
}

// Vibrated box of the thesis' ch. 4-5: the whole box moves as A sin(w t) (or bi-parabolically),
// dissipative side walls and floor with the particle restitution, r = 0.9, TC model 1e-5,
// cut-off 1e-4. Prints events/s and simulated drive periods per CPU second.
void vibrated(const std::string& geometry, const std::string& shape, double periods) {
  const bool wide = geometry == "wide";
  const double A = 0.1, w = wide ? 45.0 : 30.0, T = 2 * 3.14159265358979323846 / w;
  SystemParams<3> p;
  p.hi[0] = wide ? 400 : 5;
  p.hi[1] = 5;
  for (int k = 0; k < 2; ++k) p.walls[k] = {WallSpec{WallKind::Dissipative, 0.9}, WallSpec{WallKind::Dissipative, 0.9}};
  p.walls[2] = {WallSpec{WallKind::Dissipative, 0.9}, WallSpec{WallKind::Open}};
  if (geometry == "closed") {  // lid just above the initial lattice bed (21.2 d)
    p.hi[2] = 22;
    p.walls[2][1] = WallSpec{WallKind::Dissipative, 0.9};
  }
  p.gravity = 1;
  p.restitution = 0.9;
  p.tc = 1e-5;
  p.v_min = 1e-4;
  p.wall_v_min = 1e-4;
  p.drive = {shape == "sine" ? DriveShape::Sine : DriveShape::Biparabolic, A, w};
  const std::size_t N = static_cast<std::size_t>(12 * p.hi[0] * p.hi[1]);
  Simulation<3> sim(p, perturbed_lattice(p, N, 0.3, 5.0));
  sim.run_until(100 * T);  // settle into the driven state
  const Statistics s0 = sim.stats();
  const auto r0 = sim.floor_root_stats();
  const Clock t0;
  sim.run_until((100 + periods) * T);
  const std::string name = "vibrated_" + geometry + "_" + shape;
  report(name.c_str(), sim, s0, t0, N, 0.3);
  const double cpu = cpu_since(t0);
  const auto r1 = sim.floor_root_stats();
  std::printf("{\"case\":\"%s\",\"periods\":%.0f,\"periods_per_cpu_s\":%.4g,\"floor_collisions\":%llu,"
              "\"sine_steps_per_search\":%.3g,\"floor_repairs\":%llu}\n",
              name.c_str(), periods, periods / cpu,
              static_cast<unsigned long long>(sim.stats().wall_collisions - s0.wall_collisions),
              r1.calls > r0.calls ? double(r1.steps - r0.steps) / double(r1.calls - r0.calls) : 0.0,
              static_cast<unsigned long long>(sim.stats().floor_repairs));
  std::fflush(stdout);
}

// ---------------------------------------------------------------- walls of the narrow box
// Who makes the wall collisions: counts by wall, the time since the particle's previous
// collision (pair or wall: the TC model's criterion) and the normal speed at the wall (from the
// impulse, |J| / 2m: exact for an elastic collision, 5 % high for r_w = 0.9).
class WallCensus final : public Observer<3> {
 public:
  WallCensus(std::size_t n, double tc) : last_(n, -1e300), last_wall_(n, -1e300), per_particle_(n, 0), tc_(tc) {}
  bool wants_collisions() const override { return true; }
  // The bed: particles per 1 d slice of height above the floor, summed over the samples.
  void on_sample(const Snapshot<3>& s) override {
    for (const auto& x : s.position) {
      const double h = x[2] - s.box.floor_z;
      if (h >= 0 && h < double(profile.size())) ++profile[static_cast<std::size_t>(h)];
    }
    ++samples;
  }
  void on_collision(const CollisionRecord<3>& c) override {
    if (c.j != kWall) {
      last_[c.i] = last_[c.j] = c.time;
      return;
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::fabs(c.branch[k]) > std::fabs(c.branch[axis])) axis = k;
    ++by_wall[static_cast<std::size_t>(2 * axis + (c.branch[axis] > 0 ? 0 : 1))];
    within_tc += c.time - last_[c.i] < tc_;
    wall_within_tc += c.time - last_wall_[c.i] < tc_;
    const double vn = std::fabs(c.impulse[axis]) / 2;  // m = 1
    std::size_t bin = 0;  // decades below 1e-8, 1e-6, 1e-4, 1e-2, and above
    for (const double edge : {1e-8, 1e-6, 1e-4, 1e-2})
      if (vn >= edge) ++bin;
    ++speed[bin];
    ++per_particle_[c.i];
    last_[c.i] = last_wall_[c.i] = c.time;
  }
  /// Fraction of the wall collisions made by the 1 % of particles with the most of them.
  double top_percent_share() const {
    std::vector<std::uint64_t> v = per_particle_;
    std::sort(v.begin(), v.end(), std::greater<>());
    std::uint64_t all = 0, top = 0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      all += v[k];
      if (k < std::max<std::size_t>(1, v.size() / 100)) top += v[k];
    }
    return all ? double(top) / double(all) : 0.0;
  }
  std::array<double, 60> profile{};
  std::uint64_t samples = 0;
  std::array<std::uint64_t, 6> by_wall{};
  std::array<std::uint64_t, 5> speed{};
  std::uint64_t within_tc = 0, wall_within_tc = 0;

 private:
  std::vector<double> last_, last_wall_;
  std::vector<std::uint64_t> per_particle_;
  double tc_;
};

// One run of the narrow box: `walls` is "elastic", "dbc" (x walls 0.9) or "all" (x, y walls and
// floor 0.9); the cut-offs as the case gives them (v_min = wall_v_min = 1e-10, compare's mapping).
void narrow_walls(const std::string& walls, bool wall_tc, double lx, double S, double time, double equilibration,
                  double cpu_budget) {
  const double A = 0.1, w = std::sqrt(S) / A;
  SystemParams<3> p;
  p.hi = {lx, 5, 0};
  const WallSpec elastic{WallKind::Elastic}, dissipative{WallKind::Dissipative, 0.9};
  p.walls[0] = walls == "elastic" ? std::array{elastic, elastic} : std::array{dissipative, dissipative};
  p.walls[1] = walls == "all" ? std::array{dissipative, dissipative} : std::array{elastic, elastic};
  p.walls[2] = {walls == "all" ? dissipative : elastic, WallSpec{WallKind::Open}};
  p.gravity = 1;
  p.restitution = 0.9;
  p.tc = 1e-5;
  p.v_min = 1e-10;
  p.wall_v_min = 1e-10;
  p.wall_tc = wall_tc;
  p.drive = {DriveShape::Biparabolic, A, w};
  p.seed = 1;
  p.sample_interval = 0.1;  // the bed's profile (a sample is an event: the same for every variant)
  const std::size_t N = static_cast<std::size_t>(std::lround(12 * lx * 5));
  Simulation<3> sim(p, perturbed_lattice(p, N, 0.3, 10.0));
  // A collapsing run may take hours per time unit: each phase runs in steps of 2 10^4 events (or
  // up to its end) until its time or the CPU budget is used up; the report gives the time reached.
  auto run_for = [&](double t_end) {
    const Clock c;
    // The last step may end the phase a little late (its true length is reported).
    while (sim.time() < t_end && cpu_since(c) < cpu_budget) sim.run_for_events(20000);
  };
  run_for(equilibration);
  const double t_start = sim.time();
  WallCensus census(N, p.tc);
  sim.add_observer(&census);
  const Statistics s0 = sim.stats();
  const Clock t0;
  run_for(t_start + time);
  const double cpu = cpu_since(t0);
  time = sim.time() - t_start;
  const Statistics& s = sim.stats();
  const double ev = double(s.events - s0.events), pairs = double(s.pair_collisions - s0.pair_collisions);
  const double wall_coll = double(s.wall_collisions - s0.wall_collisions);
  // The bed at the end: mean height above the floor and the fraction touching it (within 0.1 d).
  const Snapshot<3> snap = sim.snapshot();
  double height = 0, touching = 0;
  for (const auto& x : snap.position) {
    const double h = x[2] - snap.box.floor_z - 0.5;
    height += h;
    touching += h < 0.1;
  }
  // The mean packing fraction per slice: where the densest slice lies, and the packing at the
  // floor (a Leidenfrost bed floats: its densest slice is above a dilute one at the floor).
  const double slice = lx * 5.0 / (3.14159265358979323846 / 6);  // particles per unit packing
  std::size_t densest = 0;
  for (std::size_t k = 0; k < census.profile.size(); ++k)
    if (census.profile[k] > census.profile[densest]) densest = k;
  const double norm = census.samples ? 1.0 / (double(census.samples) * slice) : 0.0;
  const auto& b = census.by_wall;
  const auto& v = census.speed;
  std::printf(
      "{\"case\":\"narrow_walls\",\"walls\":\"%s\",\"wall_tc\":%s,\"lx\":%g,\"N\":%zu,\"S\":%g,\"t_start\":%g,"
      "\"time\":%g,\"events\":%.0f,\"cell_crossings\":%llu,\"stale_events\":%llu,\"pair_collisions\":%.0f,\"wall_collisions\":%.0f,"
      "\"wall_x\":[%llu,%llu],\"wall_y\":[%llu,%llu],\"floor\":%llu,"
      "\"wall_within_tc_of_any\":%llu,\"wall_within_tc_of_wall\":%llu,"
      "\"wall_vn_decades\":[%llu,%llu,%llu,%llu,%llu],\"top1pct_share\":%.3f,"
      "\"elastic_by_tc\":%llu,\"wall_elastic_by_tc\":%llu,\"wall_speed_floor\":%llu,"
      "\"events_per_pair_collision\":%.3f,\"events_per_time\":%.4g,\"cpu_s_per_time\":%.4g,"
      "\"mean_height\":%.3f,\"touching_floor\":%.3f,\"samples\":%llu,\"densest_slice\":%zu,"
      "\"packing_densest\":%.3f,\"packing_floor_slice\":%.3f}\n",
      walls.c_str(), wall_tc ? "true" : "false", lx, N, S, t_start, time, ev,
      static_cast<unsigned long long>(s.cell_crossings - s0.cell_crossings),
      static_cast<unsigned long long>(s.stale_events - s0.stale_events), pairs, wall_coll,
      static_cast<unsigned long long>(b[0]), static_cast<unsigned long long>(b[1]),
      static_cast<unsigned long long>(b[2]), static_cast<unsigned long long>(b[3]),
      static_cast<unsigned long long>(b[4]), static_cast<unsigned long long>(census.within_tc),
      static_cast<unsigned long long>(census.wall_within_tc), static_cast<unsigned long long>(v[0]),
      static_cast<unsigned long long>(v[1]), static_cast<unsigned long long>(v[2]),
      static_cast<unsigned long long>(v[3]), static_cast<unsigned long long>(v[4]), census.top_percent_share(),
      static_cast<unsigned long long>(s.elastic_by_tc - s0.elastic_by_tc),
      static_cast<unsigned long long>(s.wall_elastic_by_tc - s0.wall_elastic_by_tc),
      static_cast<unsigned long long>(s.wall_speed_floor - s0.wall_speed_floor), ev / pairs, ev / time,
      cpu / time, height / double(N), touching / double(N), static_cast<unsigned long long>(census.samples),
      densest, census.profile[densest] * norm, census.profile[0] * norm);
  std::printf("{\"case\":\"narrow_walls_profile\",\"walls\":\"%s\",\"wall_tc\":%s,\"packing_per_slice\":[",
              walls.c_str(), wall_tc ? "true" : "false");
  for (std::size_t k = 0; k < 24; ++k) std::printf("%s%.3f", k ? "," : "", census.profile[k] * norm);
  std::printf("]}\n");
  std::fflush(stdout);
}

// The variants (elastic, dbc, all; "+tc" with the TC model at walls) one after the other in one
// process (paired: the same machine state for all).
void walls_bench(double lx, double S, double time, double equilibration, double cpu_budget,
                 const std::vector<std::string>& variants) {
  for (const std::string& v : variants) {
    const bool wall_tc = v.ends_with("+tc");
    const std::string walls = wall_tc ? v.substr(0, v.size() - 3) : v;
    if (walls != "elastic" && walls != "dbc" && walls != "all") {
      std::fprintf(stderr, "bench_particles walls: unknown variant %s\n", v.c_str());
      std::exit(2);
    }
    narrow_walls(walls, wall_tc, lx, S, time, equilibration, cpu_budget);
  }
}

// ---------------------------------------------------------------- hash check
// A refactoring of the engine must keep trajectories bit for bit: each reference run prints a
// 64-bit FNV-1a hash of its final state (positions, velocities and angular velocities in the
// original particle order, the time, the event and collision counts). Short runs from fixed
// seeds, together a few seconds; every boundary kind and both scans (GW_PORTABLE_SCAN=1) are
// covered by running it twice.
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ c[k]) * 0x100000001b3ull;
  }
  template <class T>
  void span(std::span<const T> s) { bytes(s.data(), s.size_bytes()); }
  template <class T>
  void value(const T& v) { bytes(&v, sizeof v); }
};

template <int D>
void print_hash(const char* name, Simulation<D>& sim) {
  const Snapshot<D> s = sim.snapshot();
  const Statistics& st = sim.stats();
  Fnv1a f;
  f.span(s.position);
  f.span(s.velocity);
  f.span(s.angular_velocity);
  f.value(s.time);
  f.value(st.events);
  f.value(st.pair_collisions);
  f.value(st.wall_collisions);
  f.value(st.cell_crossings);
  f.value(st.stale_events);
  std::printf("{\"case\":\"%s\",\"N\":%zu,\"time\":%.17g,\"events\":%llu,\"collisions\":%llu,"
              "\"hash\":\"%016llx\",\"scan\":\"%s\"}\n",
              name, sim.size(), sim.time(), static_cast<unsigned long long>(st.events),
              static_cast<unsigned long long>(st.pair_collisions + st.wall_collisions),
              static_cast<unsigned long long>(f.h), sim.wide_scan() ? "avx512" : "portable");
  std::fflush(stdout);
}

SystemParams<3> vibrated_params(bool closed, DriveShape shape) {
  SystemParams<3> p;
  p.hi = {5, 5, closed ? 22.0 : 0.0};
  for (int k = 0; k < 2; ++k) p.walls[k] = {WallSpec{WallKind::Dissipative, 0.9}, WallSpec{WallKind::Dissipative, 0.9}};
  p.walls[2] = {WallSpec{WallKind::Dissipative, 0.9}, closed ? WallSpec{WallKind::Dissipative, 0.9} : WallSpec{WallKind::Open}};
  p.gravity = 1;
  p.restitution = 0.9;
  p.tc = 1e-5;
  p.v_min = 1e-4;
  p.wall_v_min = 1e-4;
  p.drive = {shape, 0.1, 30.0};
  p.seed = 7;
  return p;
}

void hash_check() {
  {  // 3D periodic elastic gas, past a Morton reorder (16 N events)
    SystemParams<3> p;
    const double L = periodic_box_side<3>(2000, 0.3);
    for (int k = 0; k < 3; ++k) {
      p.hi[k] = L;
      p.walls[k] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
    }
    p.seed = 11;
    Simulation<3> sim(p, perturbed_lattice(p, 2000, 0.3, 1.0));
    sim.run_for_events(1000000);
    print_hash("gas3d", sim);
  }
  {  // 2D Leidenfrost column: thermal floor, gravity, open top
    SystemParams<2> p;
    p.hi[0] = 5;
    p.walls[0] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
    p.walls[1] = {WallSpec{WallKind::Thermal, 1.0, 30.0}, WallSpec{WallKind::Open}};
    p.gravity = 1;
    p.restitution = 0.95;
    p.v_min = 1e-4;
    p.seed = 12;
    p.sample_interval = 0.5;  // sampling events interleaved with the others
    Simulation<2> sim(p, perturbed_lattice(p, 60, 0.6, 30.0));
    sim.run_until(100.0);  // past the first move of the time origin (64)
    print_hash("leidenfrost2d", sim);
  }
  {  // 3D bed (bed3d on a quarter of its base): thermal floor, TC model
    SystemParams<3> p;
    for (int k = 0; k < 2; ++k) {
      p.hi[k] = 16;
      p.walls[k] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
    }
    p.walls[2] = {WallSpec{WallKind::Thermal, 1.0, 50.0}, WallSpec{WallKind::Open}};
    p.gravity = 1;
    p.restitution = 0.9;
    p.tc = 1e-4;
    p.seed = 13;
    Simulation<3> sim(p, perturbed_lattice(p, 2700, 0.45, 50.0));
    sim.run_until(10.0);
    print_hash("bed3d_small", sim);
  }
  {  // rough spheres: Walton pairs, rough dissipative side walls, rough thermal floor
    SystemParams<3> p;
    p.hi = {6, 6, 0};
    p.walls[0] = {WallSpec{WallKind::Periodic}, WallSpec{WallKind::Periodic}};
    const WallSpec side{WallKind::Dissipative, 0.8, 0.0, 0.3, 0.4};
    p.walls[1] = {side, side};
    p.walls[2] = {WallSpec{WallKind::Thermal, 1.0, 20.0}, WallSpec{WallKind::Open}};
    p.gravity = 1;
    p.restitution = 0.9;
    p.wall_v_min = 1e-4;
    p.tc = 1e-4;
    p.rough = true;
    p.tangential_restitution = 0.4;
    p.friction = 0.3;
    p.seed = 14;
    Simulation<3> sim(p, perturbed_lattice(p, 300, 0.3, 20.0));
    sim.run_until(10.0);
    print_hash("rough3d", sim);
  }
  {  // vibrated column, bi-parabolic drive, open top
    const SystemParams<3> p = vibrated_params(false, DriveShape::Biparabolic);
    Simulation<3> sim(p, perturbed_lattice(p, 300, 0.3, 5.0));
    sim.run_until(200 * 2 * 3.14159265358979323846 / 30.0);
    print_hash("vibrated_biparabolic", sim);
  }
  {  // vibrated column, sine drive, open top
    const SystemParams<3> p = vibrated_params(false, DriveShape::Sine);
    Simulation<3> sim(p, perturbed_lattice(p, 300, 0.3, 5.0));
    sim.run_until(200 * 2 * 3.14159265358979323846 / 30.0);
    print_hash("vibrated_sine", sim);
  }
  {  // closed vibrated column: the lid at 22 d moves with the box (sine)
    const SystemParams<3> p = vibrated_params(true, DriveShape::Sine);
    Simulation<3> sim(p, perturbed_lattice(p, 300, 0.3, 5.0));
    sim.run_until(200 * 2 * 3.14159265358979323846 / 30.0);
    print_hash("closed_lid_sine", sim);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  if (what == "gas") {
    gas(std::strtoull(argv[2], nullptr, 10), std::atof(argv[3]), argc > 4 ? std::atof(argv[4]) : 2e7);
  } else if (what == "leidenfrost2d") {
    leidenfrost2d(argc > 2 ? std::atof(argv[2]) : 200.0);
  } else if (what == "quasi2d") {
    quasi2d(argc > 2 ? std::atof(argv[2]) : 5.0);
  } else if (what == "vibrated") {
    vibrated(argc > 2 ? argv[2] : "column", argc > 3 ? argv[3] : "biparabolic", argc > 4 ? std::atof(argv[4]) : 1000.0);
  } else if (what == "walls") {
    std::vector<std::string> variants(argv + std::min(argc, 7), argv + argc);
    if (variants.empty()) variants = {"elastic", "dbc", "dbc+tc", "all", "all+tc"};
    walls_bench(argc > 2 ? std::atof(argv[2]) : 20.0, argc > 3 ? std::atof(argv[3]) : 12.5,
                argc > 4 ? std::atof(argv[4]) : 20.0, argc > 5 ? std::atof(argv[5]) : 50.0,
                argc > 6 ? std::atof(argv[6]) : 60.0, variants);
  } else if (what == "hash") {
    hash_check();
  } else if (what == "bed3d") {
    bed3d(argc > 2 ? std::atof(argv[2]) : 5.0);
  } else {
    const double events = argc > 2 ? std::atof(argv[2]) : 1e7;
    for (std::size_t N : {10648ul, 103823ul, 1000000ul})  // cubes: simple-cubic start at 0.5
      for (double phi : {0.1, 0.3, 0.5}) gas(N, phi, events);
    leidenfrost2d(200.0);
    bed3d(5.0);
    quasi2d(5.0);
    for (const char* shape : {"biparabolic", "sine"}) {
      vibrated("column", shape, 1000.0);
      vibrated("wide", shape, 20.0);
      vibrated("closed", shape, 1000.0);
    }
  }
  return 0;
}
