// Closure base-class services and the hard-core equation-of-state machinery shared by all sets.
#include "gw/continuum/closure.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "closure_impl.hpp"
#include "gw/common/error.hpp"

namespace gw::continuum {

Density Closure::density(double n) const {
  const double nm = n_max();
  if (!(n >= 0.0) || !(n < nm)) {
    std::ostringstream os;
    os << "closure " << name() << ": density n = " << n << " outside [0, n_max = " << nm << ")";
    throw gw::Error(os.str());
  }
  return Density{n, std::isfinite(nm) ? 1.0 - n / nm : 1.0};
}

Deriv Closure::pressure(const Density& rho, double T) const {
  const Deriv Z = compressibility(rho);
  // p = n T Z(n): dp/dn = T (Z + n Z'), dp/dT = n Z.
  return Deriv{rho.n * T * Z.value, T * (Z.value + rho.n * Z.d_n), rho.n * Z.value};
}

Deriv Closure::density_heat_flux_coefficient(const Density&, double) const { return Deriv{}; }

Deriv Closure::contact_value(const Density& rho) const {
  // chi = (Z - 1)/(2^(D-1) phi); its n -> 0 limit is dZ/dn at 0 over 2^(D-1) v.
  const double w = std::ldexp(1.0, params_.dimension - 1) * packing_fraction(1.0);
  const Deriv Z = compressibility(rho);
  if (rho.n <= 0.0) return Deriv{Z.d_n / w, 0.0, 0.0};
  const double chi = (Z.value - 1.0) / (w * rho.n);
  return Deriv{chi, (Z.d_n - w * chi) / (w * rho.n), 0.0};
}

Deriv Closure::sound_speed_squared(const Density& rho, double T) const {
  const Deriv Z = compressibility(rho);
  // (dp/dn)_T = T h'(n) with h = n Z; d/dn needs h''.
  const double m = params_.mass;
  const double hp = Z.value + rho.n * Z.d_n;
  const double hpp = nZ_second_derivative(rho);
  return Deriv{T * hp / m, T * hpp / m, hp / m};
}

double Closure::packing_fraction(double n) const {
  return n * internal::particle_volume(params_.dimension, params_.diameter);
}

namespace internal {

double particle_volume(int dimension, double d) {
  return dimension == 2 ? std::numbers::pi * d * d / 4.0 : std::numbers::pi * d * d * d / 6.0;
}

// ----- HardCoreClosure ----------------------------------------------------------------------------

Deriv HardCoreClosure::compressibility(const Density& rho) const {
  const Shape s = shape(fraction(rho), rho.gap);
  return Deriv{s.Z, s.dZ_df / n_max_, 0.0};
}

double HardCoreClosure::nZ_second_derivative(const Density& rho) const {
  const double f = fraction(rho);
  const Shape s = shape(f, rho.gap);
  // h = n Z = n_max f Z(f): h''(n) = (2 Z' + f Z'') / n_max with ' = d/df.
  return (2.0 * s.dZ_df + f * s.d2Z_df2) / n_max_;
}

Deriv HardCoreClosure::chemical_potential(const Density& rho) const {
  const double f = fraction(rho);
  const Shape s = shape(f, rho.gap);
  const double D = params_.dimension;
  const double d = params_.diameter;
  // G = ln(n d^D) + Z - 1 + int_0^f (Z - 1)/f' df'; dG/dn = (Z + n Z')/n.
  const double G = std::log(rho.n * std::pow(d, D)) + s.Zm1 + excess_integral(f, rho.gap);
  const double dG = (s.Z + f * s.dZ_df) / rho.n;
  return Deriv{G, dG, 0.0};
}

Density HardCoreClosure::density_from_pressure(double p, double T) const {
  if (!(p >= 0.0) || !(T > 0.0) || !std::isfinite(p) || !std::isfinite(T)) {
    std::ostringstream os;
    os << "closure " << name() << ": cannot invert the equation of state at p = " << p
       << ", T = " << T;
    throw gw::Error(os.str());
  }
  if (p == 0.0) return Density{0.0, 1.0};
  // Solve F(x) = ln(f Z(f)) - ln(p / (n_max T)) = 0 in x = logit(f) = ln(f / gap): both f and gap
  // are then computed without cancellation, and ln(f Z) ~ x (dilute) or ~ 2..3 x (dense), so F is
  // increasing and nearly linear over the whole range.
  const double target = std::log(p / T) - std::log(n_max_);
  auto eval = [&](double x, double& F, double& dF, double& f, double& g) {
    // f = 1 / (1 + e^-x), g = 1 / (1 + e^x), evaluated stably on both sides.
    if (x >= 0.0) {
      const double e = std::exp(-x);
      f = 1.0 / (1.0 + e);
      g = e / (1.0 + e);
    } else {
      const double e = std::exp(x);
      f = e / (1.0 + e);
      g = 1.0 / (1.0 + e);
    }
    const Shape s = shape(f, g);
    F = std::log(f * s.Z) - target;
    // d ln(fZ)/dx = (1/f + Z'/Z) f g.
    dF = (1.0 + f * s.dZ_df / s.Z) * g;
  };
  // Newton from the ideal-gas guess; dF/dx lies in ~[g, 3] so plain Newton converges in a few
  // steps. The iterates bracket the root as they go (F increasing); a step leaving the bracket is
  // replaced by bisection (or by a doubling step while one side is still open).
  double x = target;
  double F = 0, dF = 0, f = 0, g = 0;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 400; ++it) {
    eval(x, F, dF, f, g);
    if (F == 0.0) break;
    if (F < 0.0) lo = x; else hi = x;
    double xn = x - F / dF;
    if (!(xn > lo && xn < hi)) {
      if (std::isfinite(lo) && std::isfinite(hi)) xn = 0.5 * (lo + hi);
      else if (std::isfinite(lo)) xn = lo + std::max(1.0, std::abs(lo));
      else xn = hi - std::max(1.0, std::abs(hi));
    }
    const double tol = 4e-16 * std::max(1.0, std::abs(x));
    if (std::abs(xn - x) <= tol || hi - lo <= tol) {
      x = xn;
      eval(x, F, dF, f, g);
      break;
    }
    x = xn;
    if (it == 399 || std::abs(x) > 1e4)
      throw gw::Error("closure " + name() + ": equation of state inversion did not converge");
  }
  return Density{f * n_max_, g};
}

}  // namespace internal
}  // namespace gw::continuum
