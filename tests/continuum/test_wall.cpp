// The temperature-jump wall (gw/continuum/wall.hpp) in both solvers: the pair correlation behind
// its mean free path, the analytic Jacobian against difference quotients, its limits (no jump
// without a gradient, none in a packed wall layer, Dirichlet for c = 0), the closed-form dilute
// (Bessel) solution with the jump and its convergence order, the balances, and the dynamic solver
// relaxing to the steady jump solution.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gw/common/error.hpp"
#include "gw/continuum/dynamic.hpp"
#include "gw/continuum/models.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/continuum/wall.hpp"

using namespace gw::continuum;

namespace {

struct Set {
  std::string closure;
  int D;
};
const std::vector<Set> kSets = {{"rivas2015", 2},   {"kinetic", 2},     {"kinetic", 3},
                                {"garzo-dufty", 2}, {"garzo-dufty", 3}, {"dilute", 2},
                                {"dilute", 3},      {"rivas2015+eos:kinetic", 2}};

SteadyParams jump_params(const Set& s) {
  SteadyParams p;
  p.closure = s.closure;
  p.dimension = s.D;
  p.bottom = BottomWall::temperature_jump;
  return p;
}

/// The discrete wall gradient of the solvers: the quadratic through T_w and the two cells beside
/// the wall (steady cells run top to wall).
double wall_gradient(const SteadySolution& s) {
  const std::size_t M = s.T.size();
  const double N = s.sigma_faces.back(), a = N - s.sigma[M - 1], b = N - s.sigma[M - 2];
  return s.wall_temperature * (1.0 / a + 1.0 / b) - s.T[M - 1] * b / (a * (b - a)) + s.T[M - 2] * a / (b * (b - a));
}

}  // namespace

TEST(TemperatureJump, CoefficientIsSonesHardSphereValue) {
  // c = d_1 sqrt(pi)/2, d_1 = 2.4001 (Sone, Ohwada and Aoki 1989).
  EXPECT_DOUBLE_EQ(kTemperatureJumpCoefficient, 2.4001 * std::sqrt(std::numbers::pi) / 2.0);
  EXPECT_NEAR(kTemperatureJumpCoefficient, 2.1270, 5e-5);
  EXPECT_EQ(SteadyParams{}.jump_coefficient, kTemperatureJumpCoefficient);
  EXPECT_EQ(DynamicParams{}.jump_coefficient, kTemperatureJumpCoefficient);
}

TEST(TemperatureJump, ContactValueIsTheEquationOfStatesAndMeanFreePathEnskogs) {
  for (int D : {2, 3}) {
    ClosureParams cp;
    cp.dimension = D;
    cp.diameter = 1.3;
    cp.restitution = 1.0;  // garzo-dufty's EOS carries (1 + r)/2 in front of chi
    for (const char* name : {"rivas2015", "kinetic", "garzo-dufty", "rivas2015+eos:kinetic"}) {
      if (D == 3 && std::string(name).rfind("rivas2015", 0) == 0) continue;
      const auto c = make_closure(name, cp);
      for (double f : {1e-6, 0.05, 0.3, 0.6, 0.85}) {
        const double n = f * (std::isfinite(c->n_max()) ? c->n_max() : 1.0);
        const Density rho = c->density(n);
        const Deriv chi = c->contact_value(rho);
        // Z = 1 + 2^(D-1) phi chi (Enskog's virial pressure of elastic hard cores).
        const double Zm1 = c->compressibility(rho).value - 1.0;
        EXPECT_NEAR(chi.value, Zm1 / (std::ldexp(1.0, D - 1) * c->packing_fraction(n)), 1e-9 * chi.value)
            << name << " D=" << D << " f=" << f;
        const double h = 1e-5 * std::max(n, 0.01 * c->n_max());
        const double fd = (c->contact_value(n + h).value - c->contact_value(n - h).value) / (2 * h);
        EXPECT_NEAR(chi.d_n, fd, 1e-7 * std::abs(fd) + 1e-9) << name << " D=" << D << " f=" << f;
        // ell = 1/(sqrt(2) s_D n chi), s_2 = 2 d, s_3 = pi d^2.
        const double s = D == 2 ? 2.0 * cp.diameter : std::numbers::pi * cp.diameter * cp.diameter;
        EXPECT_NEAR(enskog_mean_free_path(*c, rho), 1.0 / (std::sqrt(2.0) * s * n * chi.value),
                    1e-14 / (s * n * chi.value));
      }
      // The packed limit: chi -> inf, so the jump's mass depth n ell -> 0.
      const Density packed{c->n_max() * (1.0 - 1e-12), 1e-12};
      EXPECT_LT(wall_mass_free_path(*c, packed).value, 1e-10) << name;
    }
    // Henderson (2D) / Carnahan-Starling (3D) contact values in closed form.
    const auto k = make_closure("kinetic", cp);
    const double phi = 0.4;
    const double chi = D == 2 ? (1 - 7 * phi / 16) / std::pow(1 - phi, 2) : (1 - phi / 2) / std::pow(1 - phi, 3);
    EXPECT_NEAR(k->contact_value(phi * k->n_max()).value, chi, 1e-14 * chi);
    // An ideal gas: chi = 1, the Boltzmann mean free path.
    const auto dil = make_closure("dilute", cp);
    EXPECT_EQ(dil->contact_value(0.2).value, 1.0);
    EXPECT_EQ(dil->contact_value(0.2).d_n, 0.0);
  }
}

TEST(TemperatureJump, AnalyticJacobianMatchesDifferenceQuotients) {
  // At the solved state and at an arbitrary smooth state, for every set, both walls; non-unit
  // d, m, g so every factor is exercised.
  for (const auto& s : kSets) {
    for (BottomWall wall : {BottomWall::temperature_jump, BottomWall::thermal}) {
      SteadyParams p = jump_params(s);
      p.bottom = wall;
      p.restitution = 0.9;
      p.diameter = 0.8;
      p.mass = 1.7;
      p.gravity = 1.2;
      p.cells = 40;
      const SteadySolution sol = solve_steady(p);
      std::vector<double> u;
      for (double T : sol.T) u.push_back(std::log(T / p.T0));
      if (wall == BottomWall::temperature_jump) u.push_back(std::log(sol.wall_temperature / p.T0));
      EXPECT_LT(detail::steady_jacobian_mismatch(p, u, 1e-5), 1e-8) << s.closure << " D=" << s.D;
      for (std::size_t i = 0; i < u.size(); ++i) u[i] += 0.2 * std::sin(0.7 * static_cast<double>(i)) - 0.3;
      EXPECT_LT(detail::steady_jacobian_mismatch(p, u, 1e-5), 1e-8) << s.closure << " D=" << s.D << " perturbed";
    }
  }
}

TEST(TemperatureJump, ElasticAtmosphereIsUnchanged) {
  // dT/dz = 0: no jump, the Dirichlet (isothermal, hydrostatic) solution exactly.
  for (const auto& s : kSets) {
    SteadyParams p = jump_params(s);
    p.restitution = 1.0;
    p.cells = 200;
    SteadyParams d = p;
    d.bottom = BottomWall::thermal;
    const SteadySolution a = solve_steady(p), b = solve_steady(d);
    EXPECT_EQ(a.wall_temperature, p.T0) << s.closure;
    for (std::size_t i = 0; i < a.T.size(); ++i) {
      ASSERT_EQ(a.T[i], b.T[i]) << s.closure << " i=" << i;
      ASSERT_EQ(a.z[i], b.z[i]) << s.closure << " i=" << i;
    }
  }
}

TEST(TemperatureJump, ZeroCoefficientIsDirichlet) {
  // c = 0: T_w = T0. The jump wall's one-sided wall flux differs from the Dirichlet wall's
  // two-point one by the discretisation error only, which falls at second order.
  for (const auto& s : kSets) {
    std::vector<double> diff;
    for (int M : {100, 200, 400}) {
      SteadyParams p = jump_params(s);
      p.jump_coefficient = 0.0;
      p.cells = M;
      SteadyParams d = p;
      d.bottom = BottomWall::thermal;
      const SteadySolution a = solve_steady(p), b = solve_steady(d);
      EXPECT_NEAR(a.wall_temperature, p.T0, 1e-13 * p.T0) << s.closure;
      double e = 0.0;
      for (std::size_t i = 0; i < a.T.size(); ++i) e = std::max(e, std::abs(a.T[i] / b.T[i] - 1.0));
      diff.push_back(e);
    }
    EXPECT_LT(diff[0], 1e-3) << s.closure;
    EXPECT_GT(std::log2(diff[0] / diff[1]), 1.7) << s.closure << " " << diff[0] << " " << diff[1];
    EXPECT_GT(std::log2(diff[1] / diff[2]), 1.7) << s.closure << " " << diff[1] << " " << diff[2];
  }
}

TEST(TemperatureJump, HeatedGasIsColderThanTheWallByCellGradient) {
  // T_w = T0 - c (n ell)_w dT/dsigma holds in the solution (the discrete condition), the gas is
  // colder than a heating wall, the balances hold, and the jump is a small fraction of T0 for
  // the leidenfrost bed.
  for (const auto& s : kSets) {
    SteadyParams p = jump_params(s);
    p.filling = 12.0;
    p.T0 = 30.0;
    p.restitution = s.closure.rfind("garzo", 0) == 0 ? 0.95 : 0.9;
    const SteadySolution sol = solve_steady(p);
    const Closure& c = sol.closure();
    const Density rw = c.density_from_pressure(p.mass * p.gravity * p.filling, sol.wall_temperature);
    const double L = p.jump_coefficient * wall_mass_free_path(c, rw).value;
    // To the solver's tolerance (1e-13 of a temperature) times the gradient weights' size L / h.
    const double N = p.filling, h = N - sol.sigma.back();
    EXPECT_NEAR(sol.wall_temperature, p.T0 - L * wall_gradient(sol), 1e-12 * p.T0 * (1 + 4 * L / h)) << s.closure;
    EXPECT_LT(sol.wall_temperature, p.T0) << s.closure;
    EXPECT_GT(sol.wall_temperature, sol.T.back()) << s.closure;  // the gas keeps cooling upward
    EXPECT_NEAR(sol.wall_heat_flux, sol.total_dissipation, 1e-9 * sol.wall_heat_flux) << s.closure;
    EXPECT_NEAR(sol.wall_density, rw.n, 1e-14 * rw.n);
    EXPECT_EQ(std::get<std::string>(sol.native_fields().metadata.at("bottom_wall")), "temperature-jump");
  }
}

TEST(TemperatureJump, VanishesWithTheGradientAndInAPackedWallLayer) {
  // The jump T0 - T_w is linear in the gradient: as r -> 1 (eps = 1 - r^2 -> 0) it falls in
  // proportion to eps.
  SteadyParams p = jump_params({"kinetic", 2});
  std::vector<double> ratio;
  for (double r : {0.999, 0.9999, 0.99999}) {
    p.restitution = r;
    const SteadySolution sol = solve_steady(p);
    ratio.push_back((p.T0 - sol.wall_temperature) / (1 - r * r) / p.T0);
  }
  // ratio = a + b eps: its changes shrink tenfold per decade of eps.
  EXPECT_GT(ratio[0], 0.0);
  EXPECT_NEAR(ratio[1], ratio[2], 5e-3 * ratio[2]);
  EXPECT_LT(std::abs(ratio[2] - ratio[1]), 0.12 * std::abs(ratio[1] - ratio[0]));
  // Denser wall layers (more layers on a colder wall): chi grows, n ell shrinks, and so does the
  // jump relative to the temperature drop across the wall cells.
  double last = 1.0;
  for (double F : {2.0, 20.0, 200.0}) {
    SteadyParams q = jump_params({"kinetic", 2});
    q.filling = F;
    q.T0 = 5.0;
    q.restitution = 0.99;
    const SteadySolution sol = solve_steady(q);
    const Closure& c = sol.closure();
    const double nl = wall_mass_free_path(c, c.density(sol.wall_density)).value;
    EXPECT_LT(nl, last) << F;
    last = nl;
  }
  EXPECT_LT(last, 0.02);  // against 1/(2 sqrt 2) = 0.35 of a dilute wall
}

TEST(TemperatureJump, DiluteBesselSolutionWithJumpConvergesAtSecondOrder) {
  // Ideal gas (chi = 1): T = C I0(k sigma)^2 solves the energy balance with a zero-flux top for
  // every C (docs/closures/dilute.md); the jump T(N) = T0 - c (n ell) dT/dsigma(N) with the
  // constant n ell = 1/(sqrt 2 s_D) fixes C = T0 / (I0^2 + 2 c (n ell) k I0 I1) at k N.
  for (int D : {2, 3}) {
    SteadyParams p = jump_params({"dilute", D});
    p.restitution = 0.7;
    p.T0 = 20.0;
    p.filling = 4.0;
    p.grid_stretch = 0.0;
    const double pi = std::numbers::pi;
    const double K = (D == 2 ? 2.0 : 75.0 / 64.0) / std::sqrt(pi);
    const double cc = 0.5 * D * (D == 2 ? std::sqrt(pi) : 4.0 * std::sqrt(pi) / 3.0) * (1 - 0.49);
    const double k = std::sqrt(cc / (2.0 * K));
    const double nl = 1.0 / (std::sqrt(2.0) * (D == 2 ? 2.0 : pi));
    const double I0 = std::cyl_bessel_i(0.0, k * p.filling), I1 = std::cyl_bessel_i(1.0, k * p.filling);
    const double C = p.T0 / (I0 * I0 + 2.0 * p.jump_coefficient * nl * k * I0 * I1);
    const double Tw_exact = C * I0 * I0;
    ASSERT_LT(Tw_exact, 0.8 * p.T0);  // a large jump: a strong test
    std::vector<double> err;
    for (int M : {40, 80, 160, 320}) {
      p.cells = M;
      const SteadySolution sol = solve_steady(p);
      double e = std::abs(sol.wall_temperature - Tw_exact) / p.T0;
      for (std::size_t i = 0; i < sol.T.size(); ++i)
        e = std::max(e, std::abs(sol.T[i] - C * std::pow(std::cyl_bessel_i(0.0, k * sol.sigma[i]), 2)) / p.T0);
      err.push_back(e);
    }
    for (std::size_t j = 1; j < err.size(); ++j) {
      const double order = std::log2(err[j - 1] / err[j]);
      EXPECT_GE(order, 1.8) << "D=" << D << " errors " << err[j - 1] << " " << err[j];
      EXPECT_LE(order, 2.3) << "D=" << D << " errors " << err[j - 1] << " " << err[j];
    }
    EXPECT_LT(err.back(), 1e-4);
  }
}

TEST(TemperatureJump, DynamicSolverRelaxesToTheSteadyJumpSolution) {
  for (const Set& s : {Set{"rivas2015", 2}, Set{"kinetic", 3}}) {
    DynamicParams p;
    p.closure = s.closure;
    p.dimension = s.D;
    p.filling = s.D == 2 ? 12.0 : 4.0;
    p.restitution = 0.95;
    p.T0 = 30.0;
    p.cells = 100;
    p.bottom = BottomWall::temperature_jump;
    const DynamicSolution d = solve_dynamic(p);
    const SteadySolution st = solve_steady(steady_params(p));
    EXPECT_EQ(steady_params(p).bottom, BottomWall::temperature_jump);
    const std::size_t M = d.n.size();
    double dn = 0.0, dT = 0.0;
    for (std::size_t j = 0; j < M; ++j) {
      dn = std::max(dn, std::abs(d.n[j] / st.n[M - 1 - j] - 1.0));
      dT = std::max(dT, std::abs(d.T[j] / st.T[M - 1 - j] - 1.0));
    }
    EXPECT_LT(dn, 1e-3) << s.closure;
    EXPECT_LT(dT, 1e-3) << s.closure;
    EXPECT_NEAR(d.wall_temperature, st.wall_temperature, 1e-4 * p.T0) << s.closure;
    EXPECT_LT(d.wall_temperature, p.T0 - 0.1) << s.closure;
    EXPECT_NEAR(d.wall_heat_flux, st.wall_heat_flux, 1e-3 * st.wall_heat_flux) << s.closure;
  }
}

TEST(TemperatureJump, RowAndInputErrors) {
  const auto& row = bottom_walls().at("temperature-jump");
  SteadyParams p;
  row.make({{"T0", 12.0}}, p);
  EXPECT_EQ(p.bottom, BottomWall::temperature_jump);
  EXPECT_EQ(p.T0, 12.0);
  EXPECT_EQ(p.jump_coefficient, kTemperatureJumpCoefficient);
  p.jump_coefficient = -1.0;
  EXPECT_THROW(solve_steady(p), gw::InputError);
  DynamicParams d;
  d.bottom = BottomWall::vibrating;
  EXPECT_THROW(solve_dynamic(d), gw::InputError);
  d.bottom = BottomWall::temperature_jump;
  d.jump_coefficient = std::nan("");
  EXPECT_THROW(solve_dynamic(d), gw::InputError);
}
