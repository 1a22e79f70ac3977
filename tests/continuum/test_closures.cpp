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
const std::vector<Case> kCases = {{"rivas2015", 2}, {"kinetic", 2}, {"kinetic", 3},
    {"garzo-dufty", 2}, {"garzo-dufty", 3}, {"garzo-dufty-modified", 2},
    {"garzo-dufty-modified", 3}, {"dilute", 2}, {"dilute", 3}};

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

/// Fourth-order central difference with a step relative to the distance to the singularity: at
/// h/x ~ 1e-3 the truncation error is ~1e-12 and the round-off ~1e-13 |f| / |x f'|. A
/// second-order difference needs h/x ~ 1e-5, where round-off reaches 1e-6 for coefficients whose
/// density derivative is small against f/x (the Garzo-Dufty viscosity in the dilute limit).
template <class F>
double fd(F&& f, double x, double h) {
  return (8.0 * (f(x + h) - f(x - h)) - (f(x + 2.0 * h) - f(x - 2.0 * h))) / (12.0 * h);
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
        const double h = 1e-3 * (std::isfinite(nm) ? std::min(n, nm - n) : n);
        const double hT = 1e-3 * T;
        const std::string tag = cs.name + " D=" + std::to_string(cs.D) + " n=" + std::to_string(n) + " T=" + std::to_string(T);
        using Fn = Deriv (Closure::*)(double, double) const;
        const std::pair<const char*, Fn> fns[] = {{"pressure", &Closure::pressure},
                                                  {"conductivity", &Closure::conductivity},
                                                  {"viscosity", &Closure::viscosity},
                                                  {"density_heat_flux_coefficient",
                                                   &Closure::density_heat_flux_coefficient},
                                                  {"dissipation", &Closure::dissipation},
                                                  {"sound_speed_squared", &Closure::sound_speed_squared}};
        for (const auto& [label, fn] : fns) {
          const Deriv v = ((*c).*fn)(n, T);
          const double dn = fd([&](double x) { return ((*c).*fn)(x, T).value; }, n, h);
          const double dT = fd([&](double x) { return ((*c).*fn)(n, x).value; }, T, hT);
          expect_rel(v.d_n, dn, 1e-7, tag + " " + label + " d/dn");
          expect_rel(v.d_T, dT, 1e-7, tag + " " + label + " d/dT");
        }
        // Chemical potential: dG/dn analytic = FD of G = (1/n) d(p/T)/dn.
        const Deriv G = c->chemical_potential(n);
        const double dG = fd([&](double x) { return c->chemical_potential(x).value; }, n, h);
        expect_rel(G.d_n, dG, 1e-7, tag + " dG/dn vs FD");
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

TEST(Closures, InversionFromANearbyDensityFindsTheSameRoot) {
  // density_from_pressure_near (the dynamic solver's faces, started from the neighbouring cells)
  // must give the root of density_from_pressure to round-off from any guess: close ones (a few
  // per cent, the faces' case), far ones on either side, and near close packing, where the gap
  // carries the answer.
  for (const auto& cs : kCases) {
    auto c = make(cs);
    const bool hard = std::isfinite(c->n_max());
    for (double n : densities(*c)) {
      for (double T : {1e-3, 1.0, 500.0}) {
        const double p = c->pressure(n, T).value;
        const Density exact = c->density_from_pressure(p, T);
        for (double factor : {1.0, 0.97, 1.005, 1e-3, 0.5}) {
          const Density near = c->density(n * factor);
          const Density rho = c->density_from_pressure_near(p, T, near);
          expect_rel(rho.n, exact.n, 1e-14, cs.name + " n from a guess");
          expect_rel(rho.gap, exact.gap, hard ? 1e-13 : 0.0, cs.name + " gap from a guess");
        }
      }
    }
    if (!hard) continue;
    for (double P : {1e2, 1e10, 1e40}) {
      const Density exact = c->density_from_pressure(P, 1.0);
      for (double g : {exact.gap * 3.0, exact.gap / 3.0, 0.5}) {
        const Density rho = c->density_from_pressure_near(P, 1.0, Density{c->n_max() * (1.0 - g), g});
        expect_rel(rho.gap, exact.gap, 1e-13, cs.name + " dense gap from a guess");
      }
    }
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
  EXPECT_EQ(closure_registry().size(), 5u);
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
  // Only the inelastic Enskog set has a density-gradient heat flux.
  p.restitution = 0.7;
  for (const auto& row : closure_registry()) {
    auto k = make_closure(row.name, p);
    const double mu = k->density_heat_flux_coefficient(0.3, 2.0).value;
    if (row.name.rfind("garzo-dufty", 0) == 0)
      EXPECT_GT(mu, 0.0) << row.name;
    else
      EXPECT_EQ(mu, 0.0) << row.name;
  }
}

// ------------------------------------------ garzo-dufty -------------------------------------------

namespace {

/// Fourth cumulant a2 = c*/2 with c* as printed for spheres in the Garzo-Dufty 3D notation;
/// the D-dimensional van Noije-Ernst form for disks.
double a2_spheres(double r) {
  const double c = 32.0 * (1 - r) * (1 - 2 * r * r) / (81.0 - 17.0 * r + 30.0 * r * r * (1 - r));
  return 0.5 * c;
}
double a2_disks(double r) { return 16.0 * (1 - r) * (1 - 2 * r * r) / (57.0 - 25.0 * r + 30.0 * r * r * (1 - r)); }

}  // namespace

TEST(GarzoDufty, ElasticLimitIsKinetic) {
  for (const auto& [name, D] : std::vector<Case>{{"garzo-dufty", 2}, {"garzo-dufty", 3}, {"garzo-dufty-modified", 2},
                                                 {"garzo-dufty-modified", 3}}) {
    auto gd = make({name, D}, 1.0, 1.3, 2.1);
    auto kin = make({"kinetic", D}, 1.0, 1.3, 2.1);
    ASSERT_EQ(gd->n_max(), kin->n_max());
    std::vector<Density> rhos;
    for (double n : densities(*kin)) rhos.push_back(kin->density(n));
    rhos.push_back(Density{kin->n_max() * (1.0 - 1e-30), 1e-30});
    for (const Density& rho : rhos) {
      for (double T : {0.01, 3.0}) {
        const std::string tag = name + " D=" + std::to_string(D) + " gap=" + std::to_string(rho.gap);
        expect_rel(gd->pressure(rho, T).value, kin->pressure(rho, T).value, 1e-14, tag + " p");
        expect_rel(gd->compressibility(rho).d_n, kin->compressibility(rho).d_n, 1e-14, tag + " dZ/dn");
        expect_rel(gd->chemical_potential(rho).value, kin->chemical_potential(rho).value, 1e-14, tag + " G");
        expect_rel(gd->conductivity(rho, T).value, kin->conductivity(rho, T).value, 1e-13, tag + " kappa");
        expect_rel(gd->conductivity(rho, T).d_n, kin->conductivity(rho, T).d_n, 1e-12, tag + " dkappa/dn");
        expect_rel(gd->viscosity(rho, T).value, kin->viscosity(rho, T).value, 1e-13, tag + " eta");
        expect_rel(gd->viscosity(rho, T).d_n, kin->viscosity(rho, T).d_n, 1e-12, tag + " deta/dn");
        EXPECT_EQ(gd->density_heat_flux_coefficient(rho, T).value, 0.0) << tag;
        EXPECT_EQ(gd->dissipation(rho, T).value, 0.0) << tag;
      }
    }
  }
}

TEST(GarzoDufty, FourthCumulantOfTheCoolingState) {
  // a2 vanishes at r = 1 and r = 1/sqrt(2) and is 16/(9 + 24 D) at r = 0; spheres at r = 0.8:
  // c* = 32 (0.2)(-0.28)/(81 - 13.6 + 3.84) = -0.025154 (a2 = -0.012577).
  const double T = 2.0;
  for (double r : {0.0, 0.3, 0.5, 1.0 / std::sqrt(2.0), 0.8, 0.9, 0.99, 1.0}) {
    for (int D : {2, 3}) {
      const double a2 = D == 2 ? a2_disks(r) : a2_spheres(r);
      auto gd = make({"garzo-dufty", D}, r);
      auto kin = make({"kinetic", D}, r);
      // zeta = zeta_Haff (1 + 3 a2/16): I / I_kinetic at any density.
      for (double phi : {1e-6, 0.3, 0.7}) {
        const double nn = phi * gd->n_max();
        if (r < 1.0)
          expect_rel(gd->dissipation(nn, T).value / kin->dissipation(nn, T).value, 1.0 + 3.0 * a2 / 16.0, 1e-13,
                     "zeta a2 correction r=" + std::to_string(r));
      }
    }
  }
  EXPECT_NEAR(a2_spheres(0.8), -0.012577, 5e-7);
  EXPECT_NEAR(a2_spheres(0.0), 16.0 / 81.0, 1e-15);
  EXPECT_NEAR(a2_disks(0.0), 16.0 / 57.0, 1e-15);
  EXPECT_NEAR(a2_spheres(1.0 / std::sqrt(2.0)), 0.0, 1e-16);
}


namespace {

/// The low-density coefficients against the Boltzmann closed forms (BDKS 1998) in units of the
/// elastic eta0, kappa0 and T kappa0/n, from the reduced collision frequencies given.
void check_dilute_limit(const std::string& name, int D, double r, double a2, double zeta, double nu_eta,
                        double nu_kappa) {
  const double pi = std::numbers::pi, n = 1e-7, T = 2.0, d = 1.3, m = 2.1;
  const double eta_s = 1.0 / (nu_eta - 0.5 * zeta);
  const double kappa_s = (D - 1.0) / D * (1 + 2 * a2) / (nu_kappa - 2 * zeta);
  const double mu_s = 2 * zeta * (kappa_s + (D - 1.0) * a2 / (D * zeta)) / (2 * nu_kappa - 3 * zeta);
  const double eta0 = (D == 2 ? 1.0 / (2.0 * d) : 5.0 / (16.0 * d * d)) * std::sqrt(m * T / pi);
  const double kappa0 = D * (D + 2.0) / (2.0 * (D - 1.0)) * eta0 / m;
  auto gd = make({name, D}, r, d, m);
  const std::string tag = name + " D=" + std::to_string(D) + " r=" + std::to_string(r);
  expect_rel(gd->viscosity(n, T).value, eta0 * eta_s, 1e-6, tag + " eta");
  expect_rel(gd->conductivity(n, T).value, kappa0 * kappa_s, 1e-6, tag + " kappa");
  expect_rel(gd->density_heat_flux_coefficient(n, T).value * n / (T * kappa0), mu_s, 1e-6, tag + " mu");
  // I = (D/2) n T zeta* nu0, nu0 = n T/eta0.
  expect_rel(gd->dissipation(n, T).value, 0.5 * D * n * T * zeta * n * T / eta0, 1e-6, tag + " I");
  expect_rel(gd->pressure(n, T).value, n * T, 1e-6, tag + " p");
}

}  // namespace

TEST(GarzoDufty, DiluteLimitIsTheInelasticBoltzmannGas) {
  // Boltzmann limit (Brey, Dufty, Kim & Santos 1998), written here independently: in units of the
  // elastic eta0, kappa0 and T kappa0/n,
  //   eta* = 1/(nu_eta - zeta/2),  kappa* = ((D-1)/D)(1 + 2 a2)/(nu_kappa - 2 zeta),
  //   mu* = 2 zeta (kappa* + (D-1) a2/(D zeta))/(2 nu_kappa - 3 zeta),
  // spheres in the 3D notation of Garzo-Dufty (c* = 2 a2), disks at D = 2 of the D-dimensional form.
  for (double r : {0.2, 0.6, 0.9}) {
    for (int D : {2, 3}) {
      double zeta, nu_eta, nu_kappa, a2;
      if (D == 3) {
        const double c = 2.0 * a2_spheres(r);
        a2 = 0.5 * c;
        zeta = 5.0 / 12.0 * (1 - r * r) * (1 + 3.0 * c / 32.0);
        nu_eta = (1 - 0.25 * (1 - r) * (1 - r)) * (1 - c / 64.0);
        nu_kappa = (1 + r) / 3.0 * (1 + 33.0 / 16.0 * (1 - r) + (19.0 - 3.0 * r) / 1024.0 * c);
      } else {
        a2 = a2_disks(r);
        zeta = 0.5 * (1 - r * r) * (1 + 3.0 * a2 / 16.0);
        nu_eta = 3.0 / 8.0 * (7.0 / 3.0 - r) * (1 + r) * (1 - a2 / 32.0);
        nu_kappa = (1 + r) / 2.0 * (0.5 + 15.0 / 8.0 * (1 - r) + (14.0 - 6.0 * r) / 512.0 * a2);
      }
      check_dilute_limit("garzo-dufty", D, r, a2, zeta, nu_eta, nu_kappa);
      // Modified Sonine approximation (Garzo, Santos & Montanero 2007; spheres as in Garzo,
      // Tenneti, Subramaniam & Hrenya 2012 without gas): only the a2 terms of nu_eta, nu_kappa change.
      if (D == 3) {
        nu_eta = 0.25 * (3 - r) * (1 + r) * (1 + 7.0 * a2 / 16.0);
        nu_kappa = (1 + r) / 3.0 * (1 + 33.0 / 16.0 * (1 - r) + (947.0 - 579.0 * r) / 256.0 * a2);
      } else {
        nu_eta = 3.0 / 8.0 * (7.0 / 3.0 - r) * (1 + r) * (1 + 7.0 * a2 / 16.0);
        nu_kappa = (1 + r) / 2.0 * (0.5 + 15.0 / 8.0 * (1 - r) + (730.0 - 546.0 * r) / 256.0 * a2);
      }
      check_dilute_limit("garzo-dufty-modified", D, r, a2, zeta, nu_eta, nu_kappa);
    }
  }
}

TEST(GarzoDufty, DensePressureAndFiniteNearClosePacking) {
  // Z = 1 + 2^(D-2) (1 + r) phi chi with the Henderson / Carnahan-Starling chi.
  const double pi = std::numbers::pi, r = 0.7;
  for (int D : {2, 3}) {
    auto gd = make({"garzo-dufty", D}, r);
    for (double phi : {0.1, 0.4, 0.6}) {
      const double chi = D == 2 ? (1 - 7 * phi / 16) / std::pow(1 - phi, 2) : (1 - phi / 2) / std::pow(1 - phi, 3);
      const double n = phi / (D == 2 ? pi / 4.0 : pi / 6.0);
      expect_rel(gd->pressure(n, 1.0).value / n, 1 + std::pow(2.0, D - 2) * (1 + r) * phi * chi, 1e-13, "Z");
      const Density back = gd->density_from_pressure(gd->pressure(n, 1.5).value, 1.5);
      expect_rel(back.n, n, 1e-13, "inversion");
    }
    // Cold dense layers reach gaps ~1e-30: every coefficient stays finite, kappa and eta ~ chi.
    for (double gap : {1e-10, 1e-30}) {
      const Density rho{gd->n_max() * (1.0 - gap), gap};
      for (const Deriv& v : {gd->conductivity(rho, 1.0), gd->viscosity(rho, 1.0), gd->density_heat_flux_coefficient(rho, 1.0),
                             gd->dissipation(rho, 1.0), gd->pressure(rho, 1.0)}) {
        EXPECT_TRUE(std::isfinite(v.value) && std::isfinite(v.d_n) && std::isfinite(v.d_T)) << "gap " << gap;
        EXPECT_GT(v.value, 0.0) << "gap " << gap;
      }
      const double chi_scale = std::pow(gap, -D);
      EXPECT_GT(gd->conductivity(rho, 1.0).value, 1e-3 * chi_scale);
      EXPECT_LT(gd->conductivity(rho, 1.0).value, 1e3 * chi_scale);
    }
  }
}
