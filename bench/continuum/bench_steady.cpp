// Benchmark of the steady Leidenfrost solver: wall time, Newton iterations and residual
// evaluations vs the number of cells. Default case: rivas2015, 2D, F = 12, r = 0.95, T0 = 30.
// Usage: bench_continuum_steady [--closure NAME] [--T0 X] [--filling N] [--r R] [--dim D]
//                               [--repeat K] [--dq] [cells...]   (--dq: difference-quotient Jacobian)       (default cells 100 300 1000 3000 10000)
// Prints one JSON line per grid size (best of K repeats, default 5).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gw/continuum/steady.hpp"

int main(int argc, char** argv) {
  gw::continuum::SteadyParams p;  // defaults: the thesis Leidenfrost case at T0 = 30
  std::vector<int> cells;
  int repeat = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "missing value after %s\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--closure") p.closure = next();
    else if (a == "--T0") p.T0 = std::atof(next());
    else if (a == "--filling") p.filling = std::atof(next());
    else if (a == "--r") p.restitution = std::atof(next());
    else if (a == "--dim") p.dimension = std::atoi(next());
    else if (a == "--repeat") repeat = std::max(1, std::atoi(next()));
    else if (a == "--dq") p.analytic_jacobian = false;
    else cells.push_back(std::atoi(a.c_str()));
  }
  if (cells.empty()) cells = {100, 300, 1000, 3000, 10000};
  try {
    for (int M : cells) {
      p.cells = M;
      double best = 1e300;
      gw::continuum::SteadySolution sol;
      for (int k = 0; k < repeat; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        sol = gw::continuum::solve_steady(p);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      std::printf(
          "{\"bench\":\"continuum_steady\",\"closure\":\"%s\",\"dimension\":%d,\"T0\":%g,\"filling\":%g,"
          "\"restitution\":%g,\"cells\":%d,\"seconds\":%.6f,\"newton_iterations\":%lld,\"residual_evaluations\":%lld,\"jacobian_evaluations\":%lld,"
          "\"continuation_steps\":%lld,\"residual_norm\":%.3e,\"wall_heat_flux\":%.10g}\n",
          p.closure.c_str(), p.dimension, p.T0, p.filling, p.restitution, M, best,
          static_cast<long long>(sol.stats.newton_iterations), static_cast<long long>(sol.stats.residual_evaluations),
          static_cast<long long>(sol.stats.jacobian_evaluations),
          static_cast<long long>(sol.stats.continuation_steps), sol.stats.residual_norm, sol.wall_heat_flux);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_continuum_steady: %s\n", e.what());
    return 1;
  }
  return 0;
}
