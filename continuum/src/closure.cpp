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

Density Closure::density_from_pressure_near(double p, double T, const Density&) const {
  return density_from_pressure(p, T);
}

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
  return nZ_second_derivative(f, shape(f, rho.gap));
}

Deriv HardCoreClosure::sound_speed_squared(const Density& rho, double T) const {
  const double f = fraction(rho), m = params_.mass;
  const Shape s = shape(f, rho.gap);
  // h = n Z: h' = Z + f dZ/df.
  const double hp = s.Z + f * s.dZ_df, hpp = nZ_second_derivative(f, s);
  return Deriv{T * hp / m, T * hpp / m, hp / m};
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
  const double target = std::log(p / (T * n_max_));
  return invert(target, target);  // from the ideal-gas guess
}

Density HardCoreClosure::density_from_pressure_near(double p, double T, const Density& near) const {
  if (!(near.n > 0.0) || !(near.gap > 0.0) || !(p > 0.0)) return density_from_pressure(p, T);
  if (!(T > 0.0) || !std::isfinite(p) || !std::isfinite(T)) return density_from_pressure(p, T);  // its error
  return invert(std::log(p / (T * n_max_)), std::log(fraction(near) / near.gap));
}

Density HardCoreClosure::invert(double target, double x0) const {
  // Solve F(x) = ln(f Z(f)) - ln(p / (n_max T)) = 0 in x = logit(f) = ln(f / gap): both f and gap
  // are then computed without cancellation, and ln(f Z) ~ x (dilute) or ~ 2..3 x (dense), so F is
  // increasing and nearly linear over the whole range.
  double f = 0, g = 0;
  auto logistic = [&](double x) {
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
  };
  // Halley steps (F'' from the shape's Z''): dF/dx lies in ~[g, 3] and F'' is of order one, so
  // from the ideal-gas guess it converges in a few steps and from a neighbouring cell's density in
  // two. The iterates bracket the root as they go (F increasing); a step leaving the bracket is
  // replaced by bisection (or by a doubling step while one side is still open). A Halley step below
  // 1e-6 (a Newton step below 1e-9) leaves an error of order 1e-18, below round-off: it is the last.
  double x = x0;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 400; ++it) {
    logistic(x);
    const Shape s = shape(f, g);
    const double F = std::log(f * s.Z) - target;
    if (F == 0.0) break;
    // d ln(fZ)/dx = g + fg Z'/Z, and its x-derivative with d/dx = fg d/df.
    const double fg = f * g, L = s.dZ_df / s.Z;
    const double dF = g + fg * L;
    const double d2F = -fg + fg * (g - f) * L + fg * fg * (s.d2Z_df2 / s.Z - L * L);
    if (F < 0.0) lo = x; else hi = x;
    // Where the Halley correction is large (far from the root), a plain Newton step.
    const double newton = F / dF, den = 1.0 - 0.5 * newton * d2F / dF;
    const bool halley = den > 0.5;
    double xn = x - (halley ? newton / den : newton);
    // The error left after a step of size s: ~s^3 (Halley), ~s^2 (Newton), unknown (bisection).
    double last = halley ? 1e-6 : 1e-9;
    if (!(xn > lo && xn < hi)) {
      if (std::isfinite(lo) && std::isfinite(hi)) xn = 0.5 * (lo + hi);
      else if (std::isfinite(lo)) xn = lo + std::max(1.0, std::abs(lo));
      else xn = hi - std::max(1.0, std::abs(hi));
      last = 0.0;
    }
    const double scale = std::max(1.0, std::abs(x));
    if (std::abs(xn - x) <= last * scale || hi - lo <= 4e-16 * scale) {
      x = xn;
      logistic(x);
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
