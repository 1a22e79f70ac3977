// The closure sets and their registry (one row per model). Formulas and sources: docs/closures/.
#include <cmath>
#include <numbers>
#include <sstream>

#include "closure_impl.hpp"
#include "gw/common/error.hpp"

namespace gw::continuum {
namespace {

using internal::HardCoreClosure;
constexpr double kPi = std::numbers::pi;

double log_gap(double f, double g) { return f < 0.5 ? std::log1p(-f) : std::log(g); }

// ============================== rivas2015: thesis sec. 6.3, eqs. (6.2)-(6.5) =====================
// p = n T (n_c + n)/(n_c - n), n_c = 2/(sqrt(3) d^2)                                  (6.2)
// kappa = n (alpha l + d)^2 / l sqrt(T/m)                                               (6.3)
// l = 1/(sqrt(8) n d) (n_c - n)/(n_c - a n)                                              (6.4)
// I = eps/(gamma_c l) n T sqrt(T/m), eps = 1 - r^2                                       (6.5)
// eta = Pr m kappa (the thesis fixes the viscosity through the Prandtl number).
class Rivas2015 final : public HardCoreClosure {
 public:
  static constexpr double a = 0.39, alpha = 0.6, gamma_c = 2.26;
  explicit Rivas2015(const ClosureParams& p)
      : HardCoreClosure(p, 2.0 / (std::sqrt(3.0) * p.diameter * p.diameter)) {}
  std::string name() const override { return "rivas2015"; }

  /// Closed-form inverse of (6.2) (the root (6.12) of the thesis), in forms free of cancellation:
  /// with P = p/T, f = n/n_c = 2P/(s + n_c + P) and gap = 4 n_c/(s + 3 n_c + P),
  /// s = sqrt((n_c + P)^2 + 4 n_c P).
  Density density_from_pressure(double p, double T) const override {
    if (!(p >= 0.0) || !(T > 0.0) || !std::isfinite(p) || !std::isfinite(T)) {
      std::ostringstream os;
      os << "closure rivas2015: cannot invert the equation of state at p = " << p << ", T = " << T;
      throw gw::Error(os.str());
    }
    const double P = p / T, nc = n_max_;
    if (P > 1e150 * nc) return Density{nc * (1.0 - 2.0 * nc / P), 2.0 * nc / P};  // s would overflow
    const double sq = std::sqrt((nc + P) * (nc + P) + 4.0 * nc * P);
    return Density{nc * 2.0 * P / (sq + nc + P), 4.0 * nc / (sq + 3.0 * nc + P)};
  }

  Shape shape(double f, double g) const override {
    // Z = (1 + f)/(1 - f), f = n/n_c.
    return Shape{(1.0 + f) / g, 2.0 / (g * g), 4.0 / (g * g * g), 2.0 * f / g};
  }
  double excess_integral(double f, double g) const override { return -2.0 * log_gap(f, g); }
  /// (6.2) as Z = 1 + 2 phi chi: chi = f/(phi g) = 1/(phi_c g), phi_c = v_2 n_c = pi/(2 sqrt 3).
  Deriv contact_value(const Density& rho) const override {
    const double phic = internal::particle_volume(2, params_.diameter) * n_max_, g = rho.gap;
    return Deriv{1.0 / (phic * g), 1.0 / (phic * g * g * n_max_), 0.0};
  }

  // n l = L0 R(g) with L0 = 1/(sqrt(8) d), R = g/((1-a) + a g): finite at n = 0.
  struct Path {
    double R, dR_dn;
  };
  Path path(const Density& rho) const {
    const double g = rho.gap, b = 1.0 - a;
    const double R = g / (b + a * g);
    const double dR_dg = b / ((b + a * g) * (b + a * g));
    return Path{R, -dR_dg / n_max_};
  }

  Deriv conductivity(const Density& rho, double T) const override {
    const double d = params_.diameter, s = std::sqrt(T / params_.mass);
    const double L0 = 1.0 / (std::sqrt(8.0) * d);
    const Path P = path(rho);
    const double n = rho.n;
    // kappa/s = n (alpha l + d)^2 / l = alpha^2 (n l) + 2 alpha d n + d^2 n^2 / (n l).
    const double nl = L0 * P.R, dnl = L0 * P.dR_dn;
    const double k = alpha * alpha * nl + 2.0 * alpha * d * n + d * d * n * n / nl;
    const double dk = alpha * alpha * dnl + 2.0 * alpha * d + d * d * (2.0 * n / nl - n * n * dnl / (nl * nl));
    return Deriv{k * s, dk * s, 0.5 * k * s / T};
  }
  Deriv viscosity(const Density& rho, double T) const override {
    const Deriv k = conductivity(rho, T);
    const double c = params_.prandtl * params_.mass;
    return Deriv{c * k.value, c * k.d_n, c * k.d_T};
  }
  Deriv dissipation(const Density& rho, double T) const override {
    const double d = params_.diameter, r = params_.restitution, s = std::sqrt(T / params_.mass);
    const double eps = 1.0 - r * r;
    const double L0 = 1.0 / (std::sqrt(8.0) * d);
    const Path P = path(rho);
    const double n = rho.n;
    // I = eps n T s / (gamma_c l) = eps T s n^2 / (gamma_c L0 R).
    const double pre = eps * T * s / (gamma_c * L0);
    const double v = pre * n * n / P.R;
    const double dv = pre * (2.0 * n / P.R - n * n * P.dR_dn / (P.R * P.R));
    return Deriv{v, dv, 1.5 * v / T};
  }
};

// ============================== kinetic: Enskog (elastic coefficients) ============================
// chi from the equation of state, Z = 1 + 2^(D-1) phi chi:
//   2D Henderson:          Z = (1 + phi^2/8)/(1 - phi)^2,        chi = (1 - 7 phi/16)/(1 - phi)^2
//   3D Carnahan-Starling:  Z = (1+phi+phi^2-phi^3)/(1-phi)^3,    chi = (1 - phi/2)/(1 - phi)^3
// kappa = kappa0 [ (1 + a_k phi chi)^2 / chi + c_k phi^2 chi ],  a_k = 3 2^(D-1)/(D+2),
//          c_k = 2^(2D+2) (D-1)/((D+2)^2 pi)
// eta   = eta0   [ (1 + a_e phi chi)^2 / chi + c_e phi^2 chi ],  a_e = 2^D/(D+2),
//          c_e = D 2^(2D+2)/((D+2)^2 pi)
// kappa0 = (2/d) sqrt(T/(pi m)) (2D), (75/(64 d^2)) sqrt(T/(pi m)) (3D)
// eta0   = (1/(2d)) sqrt(m T/pi) (2D), (5/(16 d^2)) sqrt(m T/pi) (3D)
// I = (D/2) n T zeta, zeta = zeta_c chi (1 - r^2) n d^(D-1) sqrt(T/m), zeta_c = sqrt(pi) (2D),
//     4 sqrt(pi)/3 (3D)  (Haff cooling rate, physics.md).

/// Henderson (2D) / Carnahan-Starling (3D) equation of state and the contact value chi consistent
/// with it; shared by the Enskog sets (n_max = 1/v_D, f = phi).
class EnskogEos : public HardCoreClosure {
 public:
  explicit EnskogEos(const ClosureParams& p)
      : HardCoreClosure(p, 1.0 / internal::particle_volume(p.dimension, p.diameter)) {}
  bool two_d() const { return params_.dimension == 2; }

  Shape shape(double f, double g) const override {
    if (two_d()) {
      const double g2 = g * g, g3 = g2 * g, g4 = g3 * g;
      const double N = 1.0 + f * f / 8.0;
      return Shape{N / g2, f / (4.0 * g2) + 2.0 * N / g3, 1.0 / (4.0 * g2) + f / g3 + 6.0 * N / g4,
                   f * (2.0 - 7.0 * f / 8.0) / g2};
    }
    const double g3 = g * g * g, g4 = g3 * g, g5 = g4 * g;
    const double N = 1.0 + f + f * f - f * f * f, N1 = 1.0 + 2.0 * f - 3.0 * f * f, N2 = 2.0 - 6.0 * f;
    return Shape{N / g3, N1 / g3 + 3.0 * N / g4, N2 / g3 + 6.0 * N1 / g4 + 12.0 * N / g5,
                 2.0 * f * (2.0 - f) / g3};
  }
  double excess_integral(double f, double g) const override {
    if (two_d()) return -7.0 / 8.0 * log_gap(f, g) + 9.0 / 8.0 * f / g;
    return 2.0 * f / g + f * (1.0 + g) / (g * g);
  }

  /// Contact value chi and d chi / d phi.
  struct Chi {
    double v, d;
  };
  Chi chi(double f, double g) const {
    if (two_d()) {
      const double num = 1.0 - 7.0 * f / 16.0;
      return Chi{num / (g * g), -7.0 / (16.0 * g * g) + 2.0 * num / (g * g * g)};
    }
    const double num = 1.0 - 0.5 * f;
    return Chi{num / (g * g * g), -0.5 / (g * g * g) + 3.0 * num / (g * g * g * g)};
  }
  Deriv contact_value(const Density& rho) const override {
    const Chi c = chi(fraction(rho), rho.gap);
    return Deriv{c.v, c.d / n_max_, 0.0};
  }
  /// d^2 chi / d phi^2 (the density derivative of mu needs the phi-derivative of d ln chi/d phi).
  double chi_second_derivative(double f, double g) const {
    if (two_d()) return -7.0 / (4.0 * g * g * g) + 6.0 * (1.0 - 7.0 * f / 16.0) / (g * g * g * g);
    return -3.0 / (g * g * g * g) + 12.0 * (1.0 - 0.5 * f) / (g * g * g * g * g);
  }
};

class Kinetic final : public EnskogEos {
 public:
  explicit Kinetic(const ClosureParams& p) : EnskogEos(p) {
    // The factors that depend on D, d, m, r only, once: the closure is evaluated at every cell and
    // face of every right-hand side of the dynamic solver.
    const int D = p.dimension;
    const double d = p.diameter, m = p.mass, r = p.restitution;
    kappa_ = {(two_d() ? 2.0 / d : 75.0 / (64.0 * d * d)) / std::sqrt(kPi * m), 3.0 * std::pow(2.0, D - 1) / (D + 2.0),
              std::pow(2.0, 2 * D + 2) * (D - 1.0) / ((D + 2.0) * (D + 2.0) * kPi)};
    eta_ = {(two_d() ? 1.0 / (2.0 * d) : 5.0 / (16.0 * d * d)) * std::sqrt(m / kPi), std::pow(2.0, D) / (D + 2.0),
            D * std::pow(2.0, 2 * D + 2) / ((D + 2.0) * (D + 2.0) * kPi)};
    const double zc = two_d() ? std::sqrt(kPi) : 4.0 * std::sqrt(kPi) / 3.0;
    dissipation_ = 0.5 * D * zc * (1.0 - r * r) * std::pow(d, D - 1) / std::sqrt(m);
  }
  std::string name() const override { return "kinetic"; }

  /// (1 + A phi chi)^2/chi + C phi^2 chi and its phi-derivative.
  static Deriv enskog_factor(double f, const Chi& c, double A, double C) {
    const double y = f * c.v, dy = c.v + f * c.d;
    const double q = 1.0 + A * y;
    const double v = q * q / c.v + C * f * f * c.v;
    const double dv = (2.0 * q * A * dy * c.v - q * q * c.d) / (c.v * c.v) + C * (2.0 * f * c.v + f * f * c.d);
    return Deriv{v, dv, 0.0};
  }

  /// A transport coefficient base sqrt(T) F(phi): base, and A, C of its Enskog factor.
  struct Transport {
    double base = 0, A = 0, C = 0;
  };
  Deriv transport(const Density& rho, double T, const Transport& t) const {
    const double f = fraction(rho), g = rho.gap;
    const Deriv F = enskog_factor(f, chi(f, g), t.A, t.C);
    // d/dn = (1/n_max) d/dphi; the base ~ sqrt(T).
    const double base = t.base * std::sqrt(T), v = base * F.value;
    return Deriv{v, base * F.d_n / n_max_, 0.5 * v / T};
  }

  Deriv conductivity(const Density& rho, double T) const override { return transport(rho, T, kappa_); }
  Deriv viscosity(const Density& rho, double T) const override { return transport(rho, T, eta_); }
  Deriv dissipation(const Density& rho, double T) const override {
    const double pre = dissipation_ * T * std::sqrt(T);
    const double f = fraction(rho), n = rho.n;
    const Chi c = chi(f, rho.gap);
    const double v = pre * n * n * c.v;
    const double dv = pre * (2.0 * n * c.v + n * n * c.d / n_max_);
    return Deriv{v, dv, 1.5 * v / T};
  }

 private:
  Transport kappa_, eta_;
  double dissipation_ = 0;  // I = dissipation_ T^(3/2) n^2 chi
};

// ============================== garzo-dufty: Enskog, inelastic, first Sonine =====================
// Garzo & Dufty, Phys. Rev. E 59, 5895 (1999), in the D-dimensional form, and the modified Sonine
// approximation of Garzo, Santos & Montanero (2007) as a second row; every formula and its source:
// docs/closures/garzo-dufty.md. Reduced coefficients (starred) are in units of the dilute
// elastic values eta0, kappa0 (as in `kinetic`) and T kappa0 / n (mu); each of zeta*, nu_eta*,
// nu_kappa* is chi times a function of (D, r) only.

/// A value and its derivative in one variable (here phi). The Garzo-Dufty coefficients are nested
/// rational functions of phi and chi(phi); carrying d/dphi through every operation gives their
/// exact derivatives without a hand-expanded formula for each.
struct Dual {
  Dual(double value, double derivative = 0.0) : v(value), d(derivative) {}
  double v, d;
};
Dual operator+(const Dual& a, const Dual& b) { return Dual{a.v + b.v, a.d + b.d}; }
Dual operator-(const Dual& a, const Dual& b) { return Dual{a.v - b.v, a.d - b.d}; }
Dual operator*(const Dual& a, const Dual& b) { return Dual{a.v * b.v, a.d * b.v + a.v * b.d}; }
Dual operator/(const Dual& a, const Dual& b) {
  const double q = a.v / b.v;
  return Dual{q, (a.d - q * b.d) / b.v};
}

/// Which trial function the Sonine expansion is weighted with.
enum class Sonine {
  standard,  // Maxwellian weight: GD99
  modified,  // homogeneous-cooling-state weight: Garzo, Santos & Montanero, Physica A 376, 94 (2007)
};

class GarzoDufty final : public EnskogEos {
 public:
  GarzoDufty(const ClosureParams& p, Sonine sonine)
      : EnskogEos(p), sonine_(sonine), c_(coefficients(p.dimension, p.restitution, sonine)) {}
  std::string name() const override {
    return sonine_ == Sonine::standard ? "garzo-dufty" : "garzo-dufty-modified";
  }

  /// Fourth cumulant of the homogeneous cooling state in the first Sonine approximation
  /// (van Noije & Ernst 1998; the same for Boltzmann and Enskog: chi cancels).
  static double a2(int D, double r) {
    return 16.0 * (1.0 - r) * (1.0 - 2.0 * r * r) / (9.0 + 24.0 * D + (8.0 * D - 41.0) * r + 30.0 * r * r * (1.0 - r));
  }

  /// The parts of the coefficients that depend on D and r only.
  struct Coefficients {
    double a2;
    double zeta;      // zeta* / chi
    double nu_eta;    // nu_eta* / chi
    double nu_kappa;  // nu_kappa* / chi (= nu_mu* / chi in the first Sonine approximation)
    double s;         // (1 + r)/2: momentum transferred per collision relative to an elastic one
  };
  /// The two approximations differ only in the a2 terms of the collision frequencies.
  static Coefficients coefficients(int D, double r, Sonine sonine) {
    const double A = a2(D, r);
    const bool modified = sonine == Sonine::modified;
    const double eta_a2 = modified ? 7.0 / 16.0 : -1.0 / 32.0;
    const double kappa_a2 = modified ? (296.0 + 217.0 * D - 3.0 * (160.0 + 11.0 * D) * r) / 256.0
                                     : (4.0 + 5.0 * D - 3.0 * (4.0 - D) * r) / 512.0;
    return Coefficients{A, (D + 2.0) / (4.0 * D) * (1.0 - r * r) * (1.0 + 3.0 * A / 16.0),
                        3.0 / (4.0 * D) * (1.0 - r + 2.0 * D / 3.0) * (1.0 + r) * (1.0 + eta_a2 * A),
                        (1.0 + r) / D * (0.5 * (D - 1.0) + 3.0 / 16.0 * (D + 8.0) * (1.0 - r) + kappa_a2 * A),
                        0.5 * (1.0 + r)};
  }

  // Z = 1 + 2^(D-2) (1 + r) phi chi = 1 + s (Z_elastic - 1): the collisional pressure carries (1 + r)/2.
  Shape shape(double f, double g) const override {
    const Shape e = EnskogEos::shape(f, g);
    const double s = c_.s;
    return Shape{e.Z + (s - 1.0) * e.Zm1, s * e.dZ_df, s * e.d2Z_df2, s * e.Zm1};
  }
  double excess_integral(double f, double g) const override { return c_.s * EnskogEos::excess_integral(f, g); }

  /// eta*, kappa*, mu* as functions of phi (value and d/dphi).
  struct Reduced {
    Dual eta, kappa, mu;
  };
  Reduced reduced(double f, double g) const {
    const double D = params_.dimension, r = params_.restitution, A = c_.a2;
    const Chi ch = chi(f, g);
    const Dual phi{f, 1.0}, chi_d{ch.v, ch.d}, dchi{ch.d, chi_second_derivative(f, g)};
    const Dual L = phi * dchi / chi_d;  // phi d ln chi / d phi
    const double p2 = std::pow(2.0, D - 2.0);
    // Collisional transfer factor of the kinetic parts (eta and kappa, mu).
    const Dual eta_transfer = 1.0 + 2.0 * p2 / (D + 2.0) * (1.0 + r) * phi * chi_d;
    const Dual heat_transfer = 1.0 + 3.0 * p2 / (D + 2.0) * (1.0 + r) * phi * chi_d;
    // Shear viscosity.
    const Dual eta_k = (1.0 / chi_d - p2 / (D + 2.0) * (1.0 + r) * (1.0 - 3.0 * r) * phi) / (c_.nu_eta - 0.5 * c_.zeta);
    const Dual gamma = 32.0 * p2 * p2 / (kPi * (D + 2.0)) * (1.0 + r) * (1.0 - A / 16.0) * phi * phi * chi_d;
    const Dual eta = eta_k * eta_transfer + D / (D + 2.0) * gamma;
    // Thermal conductivity.
    const double Bk = 3.0 * p2 / (2.0 * (D + 2.0)) * (1.0 + r) * (1.0 + r) * (2.0 * r - 1.0 + A * (1.0 + r));
    const Dual kappa_k = (D - 1.0) / D * ((1.0 + 2.0 * A) / chi_d + Bk * phi) / (c_.nu_kappa - 2.0 * c_.zeta);
    const double Kc = 32.0 * p2 * p2 * (D - 1.0) / ((D + 2.0) * (D + 2.0) * kPi) * (1.0 + r) * (1.0 + 7.0 * A / 16.0);
    const Dual kappa = kappa_k * heat_transfer + Kc * phi * phi * chi_d;
    // Density-gradient coefficient (zero for r = 1: zeta = a2 = r (r - 1) = 0).
    const double Cm = 3.0 * p2 * (D - 1.0) / (D * (D + 2.0)) * (1.0 + r) *
                      (r * (r - 1.0) + A / 6.0 * (10.0 + 2.0 * D - 3.0 * r + 3.0 * r * r));
    const Dual mu_k = 2.0 / (2.0 * c_.nu_kappa - 3.0 * c_.zeta) *
                      ((1.0 + L) * c_.zeta * kappa_k + (D - 1.0) / D * A / chi_d + Cm * phi * (1.0 + 0.5 * L));
    return Reduced{eta, kappa, mu_k * heat_transfer};
  }

  /// eta0 = (D+2) Gamma(D/2) / (8 pi^((D-1)/2)) sqrt(m T) / d^(D-1) (2D: 1/(2 d sqrt(pi)), 3D: 5/(16 d^2 sqrt(pi))).
  double eta0(double T) const {
    const double d = params_.diameter, m = params_.mass;
    return (two_d() ? 1.0 / (2.0 * d) : 5.0 / (16.0 * d * d)) * std::sqrt(m * T / kPi);
  }
  /// kappa0 = D (D+2) / (2 (D-1)) eta0 / m.
  double kappa0(double T) const {
    const double D = params_.dimension;
    return D * (D + 2.0) / (2.0 * (D - 1.0)) * eta0(T) / params_.mass;
  }

  /// base(T) X*(phi) with base ~ sqrt(T).
  Deriv scaled(double base, const Dual& X, double T) const {
    return Deriv{base * X.v, base * X.d / n_max_, 0.5 * base * X.v / T};
  }
  Deriv conductivity(const Density& rho, double T) const override {
    return scaled(kappa0(T), reduced(fraction(rho), rho.gap).kappa, T);
  }
  Deriv viscosity(const Density& rho, double T) const override {
    return scaled(eta0(T), reduced(fraction(rho), rho.gap).eta, T);
  }
  /// mu = (T kappa0 / n) mu*(phi) ~ T^(3/2) / n.
  Deriv density_heat_flux_coefficient(const Density& rho, double T) const override {
    const Dual mu = reduced(fraction(rho), rho.gap).mu;
    const double n = rho.n, c = T * kappa0(T);
    const double v = c * mu.v / n;
    return Deriv{v, c * (mu.d / n_max_ - mu.v / n) / n, 1.5 * v / T};
  }
  /// I = (D/2) n T zeta, zeta = zeta* nu0, nu0 = n T / eta0, zeta* = chi zeta (D, r).
  Deriv dissipation(const Density& rho, double T) const override {
    const double f = fraction(rho), n = rho.n;
    const Chi ch = chi(f, rho.gap);
    const double pre = 0.5 * params_.dimension * c_.zeta * T * T / eta0(T);
    const double v = pre * n * n * ch.v;
    return Deriv{v, pre * (2.0 * n * ch.v + n * n * ch.d / n_max_), 1.5 * v / T};
  }

 private:
  Sonine sonine_;
  Coefficients c_;
};

// ============================== dilute: ideal gas, Boltzmann coefficients =========================
// p = n T, kappa = K sqrt(T), I = c n^2 T^(3/2), eta = eta0 (dilute Boltzmann values above, chi = 1).
class Dilute final : public Closure {
 public:
  explicit Dilute(const ClosureParams& p) : Closure(p) {}
  std::string name() const override { return "dilute"; }
  bool two_d() const { return params_.dimension == 2; }
  double n_max() const override { return std::numeric_limits<double>::infinity(); }
  Deriv compressibility(const Density&) const override { return Deriv{1.0, 0.0, 0.0}; }
  Deriv contact_value(const Density&) const override { return Deriv{1.0, 0.0, 0.0}; }
  double nZ_second_derivative(const Density&) const override { return 0.0; }
  Deriv chemical_potential(const Density& rho) const override {
    return Deriv{std::log(rho.n * std::pow(params_.diameter, params_.dimension)), 1.0 / rho.n, 0.0};
  }
  Density density_from_pressure(double p, double T) const override {
    if (!(p >= 0.0) || !(T > 0.0) || !std::isfinite(p) || !std::isfinite(T)) {
      std::ostringstream os;
      os << "closure dilute: cannot invert the equation of state at p = " << p << ", T = " << T;
      throw gw::Error(os.str());
    }
    return Density{p / T, 1.0};
  }
  /// kappa = K sqrt(T).
  double K() const {
    const double d = params_.diameter, m = params_.mass;
    return (two_d() ? 2.0 / d : 75.0 / (64.0 * d * d)) / std::sqrt(kPi * m);
  }
  /// I = c n^2 T^(3/2).
  double c() const {
    const double d = params_.diameter, m = params_.mass, r = params_.restitution;
    const double zc = two_d() ? std::sqrt(kPi) : 4.0 * std::sqrt(kPi) / 3.0;
    return 0.5 * params_.dimension * zc * (1.0 - r * r) * std::pow(d, params_.dimension - 1) / std::sqrt(m);
  }
  Deriv conductivity(const Density&, double T) const override {
    const double v = K() * std::sqrt(T);
    return Deriv{v, 0.0, 0.5 * v / T};
  }
  Deriv viscosity(const Density&, double T) const override {
    const double d = params_.diameter, m = params_.mass;
    const double v = (two_d() ? 1.0 / (2.0 * d) : 5.0 / (16.0 * d * d)) * std::sqrt(m * T / kPi);
    return Deriv{v, 0.0, 0.5 * v / T};
  }
  Deriv dissipation(const Density& rho, double T) const override {
    const double v = c() * rho.n * rho.n * T * std::sqrt(T);
    return Deriv{v, 2.0 * c() * rho.n * T * std::sqrt(T), 1.5 * v / T};
  }
};

template <class C>
std::unique_ptr<Closure> make(const ClosureParams& p) {
  return std::make_unique<C>(p);
}
template <Sonine S>
std::unique_ptr<Closure> make_garzo_dufty(const ClosureParams& p) {
  return std::make_unique<GarzoDufty>(p, S);
}

}  // namespace

const std::vector<ClosureInfo>& closure_registry() {
  static const std::vector<ClosureInfo> rows = {
      {"rivas2015", {2}, "Thesis sec. 6.3 as printed: EOS (6.2), conductivity (6.3)-(6.4), dissipation (6.5)",
       "docs/closures/rivas2015.md", &make<Rivas2015>},
      {"kinetic", {2, 3}, "Enskog kinetic theory, Henderson (2D) / Carnahan-Starling (3D), Haff dissipation",
       "docs/closures/kinetic.md", &make<Kinetic>},
      {"garzo-dufty", {2, 3},
       "Enskog inelastic Navier-Stokes transport (Garzo-Dufty 1999, first Sonine): kappa, mu, eta, "
       "cooling rate with a2",
       "docs/closures/garzo-dufty.md", &make_garzo_dufty<Sonine::standard>},
      {"garzo-dufty-modified", {2, 3},
       "garzo-dufty in the modified first Sonine approximation (Garzo-Santos-Montanero 2007): better kappa, mu "
       "at strong dissipation",
       "docs/closures/garzo-dufty.md", &make_garzo_dufty<Sonine::modified>},
      {"dilute", {2, 3}, "Ideal gas with dilute Boltzmann kappa = K sqrt(T), I = c n^2 T^(3/2)",
       "docs/closures/dilute.md", &make<Dilute>},
  };
  return rows;
}

std::unique_ptr<Closure> make_closure(const std::string& name, const ClosureParams& p) {
  if (name.find('+') != std::string::npos) return internal::make_composite_closure(name, p, make_closure);
  const ClosureInfo* row = nullptr;
  std::string known;
  for (const auto& r : closure_registry()) {
    if (r.name == name) row = &r;
    known += (known.empty() ? "" : ", ") + r.name;
  }
  if (!row) throw gw::InputError("closure: unknown closure set '" + name + "' (known: " + known + ")");
  bool dim_ok = false;
  for (int D : row->dimensions) dim_ok = dim_ok || D == p.dimension;
  std::ostringstream os;
  if (!dim_ok) {
    os << "closure " << name << ": dimension = " << p.dimension << " not supported";
    throw gw::InputError(os.str());
  }
  auto bad = [&](const char* key, double v) {
    os << "closure " << name << ": " << key << " = " << v << " out of range";
    throw gw::InputError(os.str());
  };
  if (!(p.diameter > 0.0) || !std::isfinite(p.diameter)) bad("diameter", p.diameter);
  if (!(p.mass > 0.0) || !std::isfinite(p.mass)) bad("mass", p.mass);
  if (!(p.restitution >= 0.0 && p.restitution <= 1.0)) bad("restitution", p.restitution);
  if (!(p.prandtl > 0.0) || !std::isfinite(p.prandtl)) bad("prandtl", p.prandtl);
  return row->factory(p);
}

}  // namespace gw::continuum
