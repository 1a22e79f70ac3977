// Opt-in (label long): the robustness sweep on a finer parameter grid and 1000 cells:
// 5 closure/dimension pairs x T0 in {5, 12, 30, 80, 200, 500} x F in {1, 3, 12, 40, 100} x
// r in {0.5, 0.7, 0.9, 0.97, 0.999, 1} = 900 solves (~10 s). Every one must converge and balance.
#include <gtest/gtest.h>

#include <cmath>

#include "gw/continuum/steady.hpp"

using namespace gw::continuum;

TEST(SteadyLong, RobustOverFineParameterBox) {
  struct Set {
    const char* closure;
    int D;
  };
  for (const Set s : {Set{"rivas2015", 2}, Set{"kinetic", 2}, Set{"kinetic", 3}, Set{"dilute", 2}, Set{"dilute", 3}}) {
    for (double T0 : {5.0, 12.0, 30.0, 80.0, 200.0, 500.0}) {
      for (double F : {1.0, 3.0, 12.0, 40.0, 100.0}) {
        for (double r : {0.5, 0.7, 0.9, 0.97, 0.999, 1.0}) {
          SteadyParams p;
          p.closure = s.closure;
          p.dimension = s.D;
          p.T0 = T0;
          p.filling = F;
          p.restitution = r;
          p.cells = 1000;
          const std::string tag = std::string(s.closure) + " D=" + std::to_string(s.D) + " T0=" + std::to_string(T0) +
                                  " F=" + std::to_string(F) + " r=" + std::to_string(r);
          SteadySolution sol;
          ASSERT_NO_THROW(sol = solve_steady(p)) << tag;
          // Round-off floor of the global balance: ~1e-16 (G T / q) sqrt(M), up to ~1e-6 for
          // hot, nearly elastic, nearly isothermal beds (r = 0.999).
          if (r < 1.0) {
            EXPECT_NEAR(sol.wall_heat_flux, sol.total_dissipation, 1e-6 * sol.total_dissipation) << tag;
          }
          EXPECT_EQ(sol.wall_pressure, p.mass * p.gravity * F) << tag;
          for (double T : sol.T) ASSERT_TRUE(T > 0.0 && T <= T0 * (1 + 1e-12)) << tag;
        }
      }
    }
  }
}
