#include <chrono>
#include <cstdio>
#include <cstdlib>
#include "gw/continuum/dynamic_run.hpp"
#include "gw/continuum/steady.hpp"
namespace gc = gw::continuum;
int main(int argc, char** argv) {
  int M = argc > 1 ? std::atoi(argv[1]) : 100;
  double periods = argc > 2 ? std::atof(argv[2]) : 20;
  int shape = argc > 3 ? std::atoi(argv[3]) : 1;
  gc::DynamicParams p;
  p.closure = "kinetic"; p.dimension = 3; p.filling = 12; p.restitution = 0.9; p.cells = M;
  p.bottom = gc::BottomWall::moving_floor;
  p.floor = gc::FloorDrive{shape ? gc::FloorShape::biparabolic : gc::FloorShape::sine, 1.0, 12.0, 0.9};
  if (argc > 5) { p.rtol = std::atof(argv[5]); p.atol = p.rtol * 1e-2; p.steady_tolerance = 10 * p.rtol; }
  if (argc > 6) p.floor_resolved = std::atoi(argv[6]) != 0;
  p.T0 = 144.0; p.initial = gc::InitialProfile::steady; p.max_steps = 100000000; p.t_max = 1e9;
  const auto st = gc::solve_steady(gc::steady_params(p));
  std::printf("steady Tw=%g top T=%g bed=%g\n", st.wall_temperature, st.T.front(), st.bed_height());
  auto t0 = std::chrono::steady_clock::now();
  gc::DynamicRun run(p);
  const double T = p.floor.period();
  std::vector<double> out;
  for (int k = 1; k <= periods * 20; ++k) out.push_back(k * T / 20);
  int c = 0;
  run.advance(periods * T, out, [&](const gc::DynamicFrame& f) {
    if (c++ % (20 * (argc > 4 ? std::atoi(argv[4]) : 1)) == 0) std::printf("t=%8.3f zcm=%.6f E=%.6g q=%.4g D=%.4g steps=%lld mach=%.3g\n", f.sample.t, f.sample.centre_of_mass, f.sample.total_energy, f.wall_heat_flux, f.dissipation, (long long)f.sample.step, f.sample.max_mach);
  });
  double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto s = run.stats();
  std::printf("wall %.2f s steps %lld rhs %lld jac %lld\n", w, (long long)s.steps, (long long)s.rhs_evaluations, (long long)s.jacobian_evaluations);
}
