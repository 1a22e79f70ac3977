// Long (opt-in, `ctest -L long`) checks of the time-dependent solver: the Leidenfrost family of the
// thesis (rivas2015, F = 12, r = 0.95, T0 = 15 ... 60) and finer grids relax to the steady solver.
#include <gtest/gtest.h>

#include <cmath>

#include "gw/continuum/dynamic.hpp"
#include "gw/continuum/steady.hpp"

namespace gc = gw::continuum;

namespace {

void expect_relaxes_to_steady(double T0, int cells) {
  gc::DynamicParams p;
  p.closure = "rivas2015";
  p.filling = 12.0;
  p.restitution = 0.95;
  p.T0 = T0;
  p.cells = cells;
  const gc::DynamicSolution d = gc::solve_dynamic(p);
  const gc::SteadySolution st = gc::solve_steady(gc::steady_params(p));
  double dn = 0.0, dT = 0.0;
  for (std::size_t j = 0; j < d.n.size(); ++j) {
    const std::size_t i = d.n.size() - 1 - j;
    dn = std::max(dn, std::abs(d.n[j] / st.n[i] - 1.0));
    dT = std::max(dT, std::abs(d.T[j] / st.T[i] - 1.0));
  }
  EXPECT_LT(dn, 1e-3) << "T0 = " << T0 << ", cells = " << cells;
  EXPECT_LT(dT, 1e-3) << "T0 = " << T0 << ", cells = " << cells;
  EXPECT_NEAR(d.wall_heat_flux, d.total_dissipation, 1e-4 * d.wall_heat_flux);
}

}  // namespace

TEST(DynamicSolverLong, LeidenfrostFamilyRelaxesToSteady) {
  for (double T0 : {15.0, 50.0, 60.0}) expect_relaxes_to_steady(T0, 200);
}

TEST(DynamicSolverLong, FineGridLeidenfrostRelaxesToSteady) { expect_relaxes_to_steady(30.0, 1000); }
