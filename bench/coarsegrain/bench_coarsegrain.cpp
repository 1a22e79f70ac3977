// Running-mode cost of the coarse-grainer per sample (synthetic snapshots of a bed), and per
// collision record. Prints one JSON line per configuration:
//   bench_coarsegrain [--quick]
// Each line: D, N, coordinates, kernel, bin, ns_per_sample, ns_per_particle, ns_per_collision.
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "gw/coarsegrain/coarse_grainer.hpp"

using namespace gw::coarsegrain;
namespace gp = gw::particles;

namespace {

struct Bed {
  std::vector<gp::Vec<3>> r, v;
  std::vector<double> d, m;
  gp::BoxView<3> box;
};

/// N spheres in a square box of base L x L (periodic), heights filling ~ 0.4 packing up to H.
Bed make_bed(std::size_t N) {
  Bed b;
  const double L = std::max(5.0, std::round(std::sqrt(static_cast<double>(N) / 40.0)));  // ~40 per unit base
  const double H = static_cast<double>(N) / (L * L * 0.76);                  // n ~ 0.76 -> phi 0.4
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> G(0.0, 1.0);
  for (std::size_t i = 0; i < N; ++i) {
    b.r.push_back({L * U(rng), L * U(rng), 0.5 + (H - 0.5) * U(rng)});
    b.v.push_back({G(rng), G(rng), G(rng)});
  }
  b.d.assign(N, 1.0);
  b.m.assign(N, 1.0);
  b.box.lo = {0.0, 0.0, 0.0};
  b.box.hi = {L, L, INFINITY};
  b.box.periodic = {true, true, false};
  return b;
}

// Process CPU time: the benchmark machine is shared, wall time would include other jobs.
double now_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void run(std::size_t N, Coordinates c, KernelType k, double bin, bool quick,
         MapVolume mv = MapVolume::Exact) {
  Bed b = make_bed(N);
  Options o;
  o.coordinates = c;
  o.kernel = k;
  o.bin = bin;
  o.map_volume = mv;
  o.width = k == KernelType::Gauss ? 0.5 : 1.0;  // Gauss: support 3 x 0.5 = 1.5
  o.z_min = 0.0;
  const double H = b.r.empty() ? 1.0 : [&] {
    double h = 0;
    for (const auto& r : b.r) h = std::max(h, r[2]);
    return std::ceil(h) + 2.0;
  }();
  o.z_max = std::ceil(H / bin) * bin;
  CoarseGrainer<3> cg(o);
  gp::Snapshot<3> s;
  s.box = b.box;
  s.position = b.r;
  s.velocity = b.v;
  s.diameter = b.d;
  s.mass = b.m;
  // samples: enough for ~0.5 s per configuration
  const int samples = quick ? 3 : std::max(5, static_cast<int>((c == Coordinates::XZ && k == KernelType::Heaviside ? 2e6 : 2e7) / static_cast<double>(N)));
  s.time = 0.0;
  cg.on_sample(s);  // first sample allocates
  const double t0 = now_s();
  for (int i = 1; i <= samples; ++i) {
    s.time = i;
    cg.on_sample(s);
  }
  const double per_sample = (now_s() - t0) / samples;
  // collisions: pairs of neighbours with random branch directions
  const std::size_t ncol = quick ? 10000 : 1000000;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> G(0.0, 1.0);
  std::vector<gp::CollisionRecord<3>> recs(1000);
  for (auto& rc : recs) {
    rc.i = static_cast<std::uint32_t>(rng() % N);
    rc.j = static_cast<std::uint32_t>(rng() % N);
    rc.position_i = b.r[rc.i];
    double nn = 0;
    for (auto& x : rc.branch) {
      x = G(rng);
      nn += x * x;
    }
    for (auto& x : rc.branch) x /= std::sqrt(nn);
    rc.impulse = rc.branch;
    rc.energy_change_i = 0.1;
    rc.energy_change_j = -0.2;
  }
  const double t1 = now_s();
  for (std::size_t i = 0; i < ncol; ++i) cg.on_collision(recs[i % recs.size()]);
  const double per_col = (now_s() - t1) / static_cast<double>(ncol);
  std::printf(
      "{\"bench\":\"coarsegrain\",\"D\":3,\"N\":%zu,\"coordinates\":\"%s\",\"kernel\":\"%s\","
      "\"bin\":%g,\"cells\":%zu,\"samples\":%d,\"ns_per_sample\":%.0f,\"ns_per_particle\":%.2f,"
      "\"ns_per_collision\":%.1f,\"map_volume\":\"%s\"}\n",
      N, to_string(c).c_str(), to_string(k).c_str(), bin, cg.grid().size(), samples, per_sample * 1e9,
      per_sample * 1e9 / static_cast<double>(N), per_col * 1e9,
      mv == MapVolume::Exact ? "exact" : "separable");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  for (std::size_t N : {std::size_t{1000}, std::size_t{100000}, std::size_t{1000000}}) {
    run(N, Coordinates::Z, KernelType::Heaviside, 1.0, quick);
    run(N, Coordinates::Z, KernelType::Heaviside, 0.25, quick);
    run(N, Coordinates::Z, KernelType::Lucy, 0.5, quick);
    run(N, Coordinates::XZ, KernelType::Heaviside, 1.0, quick);
    run(N, Coordinates::XZ, KernelType::Heaviside, 1.0, quick, MapVolume::Separable);
    run(N, Coordinates::XZ, KernelType::Gauss, 0.5, quick);
  }
  return 0;
}
