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
//   bench_particles all [events]                     the N x packing series and both beds
//   bench_particles hash                             final-state hashes of seven short reference runs
//                                                    (engine changes must keep every hash)
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>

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
