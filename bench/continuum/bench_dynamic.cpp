// Benchmark of the time-dependent continuum solver: steps, RHS evaluations and wall time to reach
// the steady state, for the Leidenfrost case (rivas2015, F = 12, r = 0.95, T0 = 30, 2D) by default.
// Usage: bench_continuum_dynamic [cells...]   (default 100 200 400). Prints one JSON line per run.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "gw/continuum/dynamic.hpp"
#include "gw/continuum/steady.hpp"

int main(int argc, char** argv) {
  std::vector<int> cells;
  for (int i = 1; i < argc; ++i) cells.push_back(std::atoi(argv[i]));
  if (cells.empty()) cells = {100, 200, 400};
  for (int M : cells) {
    gw::continuum::DynamicParams p;
    p.closure = "rivas2015";
    p.dimension = 2;
    p.filling = 12.0;
    p.restitution = 0.95;
    p.T0 = 30.0;
    p.cells = M;
    p.initial = gw::continuum::InitialProfile::uniform;
    p.initial_packing = 0.3;
    const auto t0 = std::chrono::steady_clock::now();
    const auto sol = gw::continuum::solve_dynamic(p);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto st = gw::continuum::solve_steady(gw::continuum::steady_params(p));
    double dn = 0.0, dT = 0.0;
    for (int j = 0; j < M; ++j) {
      const auto i = static_cast<std::size_t>(M - 1 - j);
      const auto k = static_cast<std::size_t>(j);
      dn = std::max(dn, std::abs(sol.n[k] / st.n[i] - 1.0));
      dT = std::max(dT, std::abs(sol.T[k] / st.T[i] - 1.0));
    }
    std::printf("{\"bench\":\"continuum_dynamic_leidenfrost\",\"cells\":%d,\"steps\":%lld,\"rhs_evaluations\":%lld,"
                "\"jacobian_evaluations\":%lld,\"final_time\":%.6g,\"rate\":%.3g,\"seconds\":%.4f,"
                "\"max_rel_dn_vs_steady\":%.3g,\"max_rel_dT_vs_steady\":%.3g}\n",
                M, static_cast<long long>(sol.stats.steps), static_cast<long long>(sol.stats.rhs_evaluations),
                static_cast<long long>(sol.stats.jacobian_evaluations), sol.stats.final_time, sol.stats.rate, wall,
                dn, dT);
    std::fflush(stdout);
  }
  return 0;
}
