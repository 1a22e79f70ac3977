// Closure sets: analytic derivatives against finite differences, EOS inversion, chemical
// potential, known limits (dilute Boltzmann values, the thesis' printed coefficients, eq. (6.7)).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gw/common/error.hpp"
#include "gw/continuum/closure.hpp"

using namespace gw::continuum;

namespace {

struct Case {
  std::string name;
  int D;
};
const std::vector<Case> kCases = {{"rivas2015", 2}, {"kinetic", 2}, {"kinetic", 3}, {"dilute", 2}, {"dilute", 3}};

std::unique_ptr<Closure> make(const Case& c, double r = 0.8, double d = 1.0, double m = 1.0) {
  ClosureParams p;
  p.dimension = c.D;
  p.restitution = r;
  p.diameter = d;
  p.mass = m;
  p.prandtl = 1.3;
  return make_closure(c.name, p);
}

/// Test densities as fractions of n_max (or absolute for ideal gases), from dilute to very dense.
std::vector<double> densities(const Closure& c) {
  std::vector<double> out;
  const double nm = std::isfinite(c.n_max()) ? c.n_max() : 1.0;
  for (double f : {1e-4, 0.01, 0.1, 0.3, 0.5, 0.7, 0.85, 0.95, 0.99}) out.push_back(f * nm);
  return out;
}

/// Central difference with a step relative to the distance to the singularity; the expected
/// relative error of a second-order difference at h/x ~ 1e-5 is ~1e-9 (truncation) + 1e-11 (round-off).
template <class F>
double fd(F&& f, double x, double h) {
  return (f(x + h) - f(x - h)) / (2.0 * h);
}

void expect_rel(double a, double b, double tol, const std::string& what) {
  EXPECT_LE(std::abs(a - b), tol * std::max(std::abs(a), std::abs(b)) + 1e-300) << what << ": " << a << " vs " << b;
}

}  // namespace

TEST(Closures, DerivativesMatchFiniteDifferences) {
  for (const auto& cs : kCases) {
    auto c = make(cs, 0.8, 1.3, 2.1);
    const double nm = c->n_max();
    for (double n : densities(*c)) {
      for (double T : {0.01, 1.0, 37.0}) {
        const double h = 1e-5 * (std::isfinite(nm) ? std::min(n, nm - n) : n);
        const double hT = 1e-5 * T;
        const std::string tag = cs.name + " D=" + std::to_string(cs.D) + " n=" + std::to_string(n) + " T=" + std::to_string(T);
        using Fn = Deriv (Closure::*)(double, double) const;
        const std::pair<const char*, Fn> fns[] = {{"pressure", &Closure::pressure},
                                                  {"conductivity", &Closure::conductivity},
                                                  {"viscosity", &Closure::viscosity},
                                                  {"dissipation", &Closure::dissipation},
                                                  {"sound_speed_squared", &Closure::sound_speed_squared}};
        for (const auto& [label, fn] : fns) {
          const Deriv v = ((*c).*fn)(n, T);
          const double dn = fd([&](double x) { return ((*c).*fn)(x, T).value; }, n, h);
          const double dT = fd([&](double x) { return ((*c).*fn)(n, x).value; }, T, hT);
          expect_rel(v.d_n, dn, 1e-6, tag + " " + label + " d/dn");
          expect_rel(v.d_T, dT, 1e-6, tag + " " + label + " d/dT");
        }
        // Chemical potential: dG/dn analytic = FD of G = (1/n) d(p/T)/dn.
        const Deriv G = c->chemical_potential(n);
        const double dG = fd([&](double x) { return c->chemical_potential(x).value; }, n, h);
        expect_rel(G.d_n, dG, 1e-6, tag + " dG/dn vs FD");
        expect_rel(G.d_n, c->pressure(n, T).d_n / (T * n), 1e-12, tag + " dG/dn vs (1/n) d(p/T)/dn");
        // Isothermal sound speed definition.
        expect_rel(c->sound_speed_squared(n, T).value, c->pressure(n, T).d_n / c->params().mass, 1e-14, tag + " c^2");
      }
    }
  }
}

TEST(Closures, PressureInversionRoundTrips) {
  for (const auto& cs : kCases) {
    auto c = make(cs);
    for (double n : densities(*c)) {
      for (double T : {1e-3, 1.0, 500.0}) {
        const double p = c->pressure(n, T).value;
        const Density rho = c->density_from_pressure(p, T);
        expect_rel(rho.n, n, 1e-13, cs.name + " inversion");
        expect_rel(c->pressure(rho, T).value, p, 1e-13, cs.name + " p(n(p))");
      }
    }
    EXPECT_EQ(c->density_from_pressure(0.0, 1.0).n, 0.0);
    EXPECT_THROW((void)c->density_from_pressure(-1.0, 1.0), gw::Error);
    EXPECT_THROW((void)c->density_from_pressure(1.0, 0.0), gw::Error);
  }
}

TEST(Closures, InversionKeepsTheGapNearClosePacking) {
  // Cold dense layers: p/T up to 1e40 must give a gap 1 - n/n_max that is positive and accurate,
  // with p(n(p)) = p to round-off although n itself equals n_max in double precision.
  for (const auto& cs : kCases) {
    auto c = make(cs);
    if (!std::isfinite(c->n_max())) continue;
    double prev_gap = 1.0;
    for (double P : {1e2, 1e6, 1e10, 1e20, 1e40}) {
      const Density rho = c->density_from_pressure(P, 1.0);
      EXPECT_GT(rho.gap, 0.0);
      EXPECT_LT(rho.gap, prev_gap);
      prev_gap = rho.gap;
      expect_rel(c->pressure(rho, 1.0).value, P, 1e-12, cs.name + " dense p(n(p))");
    }
  }
}

TEST(Closures, DiluteBoltzmannLimits) {
  const double pi = std::numbers::pi;
  const double n = 1e-7, T = 2.0;
  for (const std::string name : {"kinetic", "dilute"}) {
    auto c2 = make({name, 2}, 0.6);
    expect_rel(c2->conductivity(n, T).value, 2.0 / std::sqrt(pi) * std::sqrt(T), 1e-6, name + " kappa0 2D");
    expect_rel(c2->viscosity(n, T).value, 0.5 * std::sqrt(T / pi), 1e-6, name + " eta0 2D");
    // I = (D/2) n T zeta, zeta = sqrt(pi) (1 - r^2) n d sqrt(T/m)  (Haff, physics.md)
    expect_rel(c2->dissipation(n, T).value, n * T * std::sqrt(pi) * (1 - 0.36) * n * std::sqrt(T), 1e-6, name + " I 2D");
    auto c3 = make({name, 3}, 0.6);
    expect_rel(c3->conductivity(n, T).value, 75.0 / 64.0 * std::sqrt(T / pi), 1e-6, name + " kappa0 3D");
    expect_rel(c3->viscosity(n, T).value, 5.0 / 16.0 * std::sqrt(T / pi), 1e-6, name + " eta0 3D");
    expect_rel(c3->dissipation(n, T).value, 1.5 * n * T * 4.0 * std::sqrt(pi) / 3.0 * (1 - 0.36) * n * std::sqrt(T), 1e-6,
               name + " I 3D");
    expect_rel(c2->pressure(n, T).value, n * T, 1e-6, name + " ideal 2D");
  }
  // rivas2015 as printed: dilute kappa -> alpha^2/sqrt(8) sqrt(T/m)/d (~9x below Boltzmann) and
  // I -> sqrt(8) eps/gamma_c n^2 d T^(3/2) (1.25 eps against sqrt(pi) eps = 1.77 eps).
  auto rv = make({"rivas2015", 2}, 0.6);
  expect_rel(rv->conductivity(n, T).value, 0.36 / std::sqrt(8.0) * std::sqrt(T), 1e-6, "rivas kappa dilute");
  expect_rel(rv->dissipation(n, T).value, std::sqrt(8.0) * 0.64 / 2.26 * n * n * std::pow(T, 1.5), 1e-6, "rivas I dilute");
  EXPECT_NEAR(rv->conductivity(0.0, T).value, 0.36 / std::sqrt(8.0) * std::sqrt(T), 1e-15);
}

TEST(Closures, PrintedRivasFormulas) {
  // Spot values straight from (6.2)-(6.5) and (6.7) at d = 1.3, m = 2.1 (no shared code path).
  const double d = 1.3, m = 2.1, r = 0.8, T = 3.0;
  auto c = make({"rivas2015", 2}, r, d, m);
  const double nc = 2.0 / (std::sqrt(3.0) * d * d);
  for (double n : {0.05, 0.3, 0.6}) {
    expect_rel(c->pressure(n, T).value, n * T * (nc + n) / (nc - n), 1e-14, "(6.2)");
    const double l = 1.0 / (std::sqrt(8.0) * n * d) * (nc - n) / (nc - 0.39 * n);
    expect_rel(c->conductivity(n, T).value, n * std::pow(0.6 * l + d, 2) / l * std::sqrt(T / m), 1e-13, "(6.3)");
    expect_rel(c->dissipation(n, T).value, (1 - r * r) / (2.26 * l) * n * T * std::sqrt(T / m), 1e-13, "(6.5)");
    expect_rel(c->viscosity(n, T).value, 1.3 * m * c->conductivity(n, T).value, 1e-14, "Pr");
    expect_rel(c->sound_speed_squared(n, T).value,
               T / m * (nc * nc + 2 * n * nc - n * n) / ((n - nc) * (n - nc)), 1e-13, "(6.7)");
  }
  EXPECT_NEAR(c->n_max(), nc, 1e-15);
}

TEST(Closures, EquationsOfStateAndContactValues) {
  const double pi = std::numbers::pi;
  auto h = make({"kinetic", 2});
  auto cs = make({"kinetic", 3});
  for (double phi : {0.1, 0.4, 0.7}) {
    const double n2 = phi / (pi / 4.0), n3 = phi / (pi / 6.0);
    expect_rel(h->pressure(n2, 1.0).value / n2, (1 + phi * phi / 8) / std::pow(1 - phi, 2), 1e-14, "Henderson");
    if (phi < 0.6)
      expect_rel(cs->pressure(n3, 1.0).value / n3,
                 (1 + phi + phi * phi - std::pow(phi, 3)) / std::pow(1 - phi, 3), 1e-14, "Carnahan-Starling");
    EXPECT_NEAR(h->packing_fraction(n2), phi, 1e-15);
  }
  // CS excess chemical potential, known closed form (8e - 9e^2 + 3e^3)/(1-e)^3.
  const double e = 0.3, n3 = e / (pi / 6.0);
  expect_rel(cs->chemical_potential(n3).value - std::log(n3), (8 * e - 9 * e * e + 3 * e * e * e) / std::pow(1 - e, 3), 1e-13,
             "CS mu_ex");
}

TEST(Closures, RegistryAndInputErrors) {
  EXPECT_EQ(closure_registry().size(), 3u);
  ClosureParams p;
  EXPECT_THROW((void)make_closure("nope", p), gw::InputError);
  p.dimension = 3;
  EXPECT_THROW((void)make_closure("rivas2015", p), gw::InputError);
  p.dimension = 2;
  p.restitution = 1.2;
  EXPECT_THROW((void)make_closure("kinetic", p), gw::InputError);
  p.restitution = 1.0;
  p.diameter = 0.0;
  EXPECT_THROW((void)make_closure("dilute", p), gw::InputError);
  p.diameter = 1.0;
  auto c = make_closure("kinetic", p);
  EXPECT_EQ(c->name(), "kinetic");
  EXPECT_EQ(c->dissipation(0.5, 1.0).value, 0.0);  // r = 1 exactly: no dissipation
  EXPECT_THROW((void)c->density(c->n_max()), gw::Error);
}
