// Coarse-graining cost against the cost of simulating between samples: an elastic bed of
// spheres on a thermal floor (dense at the bottom), sampled every `dt`, run once with no
// observer and once with a CoarseGrainer (z profile, Heaviside bins of 1 d, collisions on).
//   bench_coarsegrain_engine [dt=0.05] [N...]
// Prints one JSON line per N: CPU seconds per sample with and without coarse-graining.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/particles/initial_state.hpp"
#include "gw/particles/simulation.hpp"

namespace gp = gw::particles;
using namespace gw::coarsegrain;

namespace {
double cpu() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

gp::SystemParams<3> bed(std::size_t N, double dt) {
  gp::SystemParams<3> p;
  const double L = std::max(6.0, std::round(std::sqrt(static_cast<double>(N) / 12.0)));  // 12 per base
  p.lo = {0.0, 0.0, 0.0};
  p.hi = {L, L, 0.0};
  p.walls[0] = {gp::WallSpec{gp::WallKind::Periodic}, gp::WallSpec{gp::WallKind::Periodic}};
  p.walls[1] = p.walls[0];
  p.walls[2] = {gp::WallSpec{gp::WallKind::Thermal, 1.0, 5.0}, gp::WallSpec{gp::WallKind::Open}};
  p.gravity = 1.0;
  p.seed = 4;
  p.first_sample = 2.0;
  p.sample_interval = dt;
  return p;
}

struct Timing {
  double per_sample = 0.0;
  double events_per_sample = 0.0, collisions_per_sample = 0.0;
};

Timing time_run(std::size_t N, double dt, int samples, bool coarse_grain) {
  auto p = bed(N, dt);
  gp::Simulation<3> sim(p, gp::perturbed_lattice(p, N, 0.3, 5.0));
  Options o;
  o.coordinates = Coordinates::Z;
  o.bin = 1.0;
  o.z_min = 0.0;
  o.z_max = 200.0;
  CoarseGrainer<3> cg(o);
  if (coarse_grain) sim.add_observer(&cg);
  sim.run_until(2.0);  // melt the lattice (cost not counted)
  const auto e0 = sim.stats().events;
  const auto c0 = sim.stats().pair_collisions + sim.stats().wall_collisions;
  const double t0 = cpu();
  sim.run_until(2.0 + dt * samples);
  Timing t;
  t.per_sample = (cpu() - t0) / samples;
  t.events_per_sample = static_cast<double>(sim.stats().events - e0) / samples;
  t.collisions_per_sample =
      static_cast<double>(sim.stats().pair_collisions + sim.stats().wall_collisions - c0) / samples;
  return t;
}
}  // namespace

int main(int argc, char** argv) {
  const double dt = argc > 1 ? std::atof(argv[1]) : 0.05;
  std::vector<std::size_t> Ns;
  for (int i = 2; i < argc; ++i) Ns.push_back(static_cast<std::size_t>(std::atof(argv[i])));
  if (Ns.empty()) Ns = {1000, 100000, 1000000};
  for (std::size_t N : Ns) {
    const int samples = N >= 1000000 ? 4 : N >= 100000 ? 20 : 400;
    const Timing bare = time_run(N, dt, samples, false);
    const Timing with = time_run(N, dt, samples, true);
    std::printf(
        "{\"bench\":\"coarsegrain_vs_engine\",\"D\":3,\"N\":%zu,\"dt\":%g,\"samples\":%d,"
        "\"events_per_sample\":%.0f,\"collisions_per_sample\":%.0f,\"engine_s_per_sample\":%.4g,"
        "\"engine_plus_cg_s_per_sample\":%.4g,\"cg_overhead\":%.3f}\n",
        N, dt, samples, bare.events_per_sample, bare.collisions_per_sample, bare.per_sample,
        with.per_sample, with.per_sample / bare.per_sample - 1.0);
    std::fflush(stdout);
  }
  return 0;
}
