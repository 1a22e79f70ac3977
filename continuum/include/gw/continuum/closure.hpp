#pragma once
// Closure sets for granular hydrodynamics: equation of state, transport coefficients and the
// collisional dissipation, as named, swappable objects (one registry row per model, LAMMPS-style).
//
// Conventions (all closure sets):
// - T is the granular temperature PER DEGREE OF FREEDOM (k_B = 1): T = m <|v - u|^2> / D, so the
//   fluctuating kinetic energy density is (D/2) n T.  Units: d = m = g = 1 by default, but diameter
//   and mass are kept explicit (scaling studies change d).
// - n is the number density (d^-D).  Every equation of state is of hard-core form p = n T Z(n).
// - Near the maximum density the closures are singular; to stay accurate there (cold dense layers
//   reach 1 - n/n_max ~ 1e-30 in strongly dissipative beds) densities are carried as a `Density`
//   {n, gap} with gap = 1 - n/n_max computed without cancellation.  Ideal-gas sets have
//   n_max = +inf and gap = 1.
// - Heat flux q = -kappa dT/dz - mu dn/dz (mu, the density-gradient coefficient of inelastic
//   gases, is zero for the sets without it); dissipation I is the energy lost per unit volume and
//   time.
// - Sound speed: c^2 = (dp/drho)_T = (1/m) (dp/dn)_T, the isothermal definition used by the thesis,
//   eqs. (6.6)-(6.7) (for (6.2) this reproduces (6.7) with k_B T -> T/m).
// - Every function returns its value together with analytic partial derivatives d/dn (at fixed T)
//   and d/dT (at fixed n); the tests check them against finite differences.
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace gw::continuum {

namespace internal {
class CompositeClosure;
}

/// A value with its partial derivatives with respect to n (fixed T) and T (fixed n).
struct Deriv {
  double value = 0.0;
  double d_n = 0.0;
  double d_T = 0.0;
};

/// Number density with its gap to the maximum density, gap = 1 - n / n_max (accurate when tiny).
struct Density {
  double n = 0.0;
  double gap = 1.0;
};

/// Parameters common to all closure sets.
struct ClosureParams {
  int dimension = 2;          // 2 (disks) or 3 (spheres)
  double diameter = 1.0;      // d
  double mass = 1.0;          // m
  double restitution = 1.0;   // normal restitution r in [0, 1]; eps = 1 - r^2 enters I
  double prandtl = 1.0;       // used only by sets whose viscosity is eta = Pr m kappa (rivas2015)
};

class Closure {
 public:
  explicit Closure(const ClosureParams& params) : params_(params) {}
  virtual ~Closure() = default;
  Closure(const Closure&) = default;
  Closure& operator=(const Closure&) = delete;

  /// Registry name, e.g. "rivas2015".
  virtual std::string name() const = 0;
  const ClosureParams& params() const { return params_; }

  // --- Equation of state ------------------------------------------------------------------------
  /// Density at which p diverges (close packing of the EOS); +inf for an ideal gas.
  virtual double n_max() const = 0;
  /// Builds a Density from n (gap = 1 - n/n_max, 1 for ideal gases). Throws gw::Error if n < 0
  /// or n >= n_max.
  Density density(double n) const;
  /// Compressibility factor Z = p / (n T) and dZ/dn (functions of the density only).
  virtual Deriv compressibility(const Density& rho) const = 0;
  /// p = n T Z(n), with dp/dn and dp/dT.
  Deriv pressure(const Density& rho, double T) const;
  Deriv pressure(double n, double T) const { return pressure(density(n), T); }
  /// Chemical-potential-like function, dimensionless, G = ln(n d^D) + mu_ex(n), mu_ex(0) = 0, with
  /// dG/dn = (1/n) d(p/T)/dn; isothermal hydrostatics: z = (T0/(m g)) [G(n0) - G(n)].
  /// `value` = G, `d_n` = dG/dn, `d_T` = 0.
  virtual Deriv chemical_potential(const Density& rho) const = 0;
  Deriv chemical_potential(double n) const { return chemical_potential(density(n)); }
  /// Inverse of the equation of state: the density with p(n, T) = p.  Monotone and robust:
  /// Newton with a bisection safeguard in a variable in which p/T is nearly linear; converged to
  /// round-off.  p >= 0, T > 0 (throws gw::Error otherwise).
  virtual Density density_from_pressure(double p, double T) const = 0;
  /// The same inverse started from `near`, a density close to the answer (the dynamic solver's
  /// faces start from their neighbouring cells): the same root to round-off, in fewer iterations
  /// where the inverse is iterative. Default: the guess is not needed (closed-form inverses).
  virtual Density density_from_pressure_near(double p, double T, const Density& near) const;

  // --- Transport and dissipation ----------------------------------------------------------------
  /// Thermal conductivity kappa(n, T) (heat flux q = -kappa grad T).
  virtual Deriv conductivity(const Density& rho, double T) const = 0;
  Deriv conductivity(double n, double T) const { return conductivity(density(n), T); }
  /// Density-gradient heat-flux coefficient mu(n, T) (q = -kappa grad T - mu grad n): zero for
  /// elastic particles; inelastic sets with it override. Default: zero.
  virtual Deriv density_heat_flux_coefficient(const Density& rho, double T) const;
  Deriv density_heat_flux_coefficient(double n, double T) const {
    return density_heat_flux_coefficient(density(n), T);
  }
  /// Pair correlation at contact chi(n) (value, d/dn; d_T = 0), the one consistent with the
  /// equation of state: Z = 1 + 2^(D-1) phi chi for elastic hard cores. It sets the Enskog mean
  /// free path of the temperature-jump wall (gw/continuum/wall.hpp). Default: (Z - 1)/(2^(D-1) phi)
  /// from compressibility(); sets that know their chi, and ideal gases (chi = 1), override.
  virtual Deriv contact_value(const Density& rho) const;
  Deriv contact_value(double n) const { return contact_value(density(n)); }
  /// Shear viscosity eta(n, T).
  virtual Deriv viscosity(const Density& rho, double T) const = 0;
  Deriv viscosity(double n, double T) const { return viscosity(density(n), T); }
  /// Energy dissipation rate per unit volume I(n, T; r) (r from params()).
  virtual Deriv dissipation(const Density& rho, double T) const = 0;
  Deriv dissipation(double n, double T) const { return dissipation(density(n), T); }

  // --- Derived -----------------------------------------------------------------------------------
  /// Isothermal sound speed squared c^2 = (1/m) (dp/dn)_T, with derivatives.
  virtual Deriv sound_speed_squared(const Density& rho, double T) const;
  Deriv sound_speed_squared(double n, double T) const { return sound_speed_squared(density(n), T); }
  /// Packing fraction phi = n v_D with v_2 = pi d^2/4, v_3 = pi d^3/6 (same for every set).
  double packing_fraction(double n) const;

 protected:
  friend class internal::CompositeClosure;  // forwards its equation of state's second derivative
  /// d^2(n Z)/dn^2, needed for d(c^2)/dn; zero for an ideal gas.
  virtual double nZ_second_derivative(const Density& rho) const = 0;

  ClosureParams params_;
};

/// One registry row: the name used in case files, the dimensions it supports, a one-line summary,
/// its documentation page and a factory.
struct ClosureInfo {
  std::string name;
  std::vector<int> dimensions;
  std::string summary;
  std::string doc_page;  // relative to the repository root, e.g. "docs/closures/rivas2015.md"
  std::function<std::unique_ptr<Closure>(const ClosureParams&)> factory;
};

/// All registered closure sets, in a fixed order.
const std::vector<ClosureInfo>& closure_registry();

/// Creates the named closure set. Throws gw::InputError for an unknown name (listing the known
/// ones), an unsupported dimension, or parameters out of range (d, m > 0, r in [0, 1], Pr > 0).
/// A composite name (below) gives a set whose ingredients come from several registered sets.
std::unique_ptr<Closure> make_closure(const std::string& name, const ClosureParams& params);

// --- Composite sets, for attributing a gap to one ingredient ----------------------------------------
//
// "rivas2015+dissipation:kinetic" is rivas2015 with the dissipation of kinetic; any number of
// "+<ingredient>:<set>" may follow the base set. The equation of state brings its n_max (the
// composite's close packing); every other ingredient is evaluated at the same n with its own set's
// gap to close packing, and is undefined (gw::Error) where n reaches that set's n_max.

/// The ingredients a composite can take from another set: "eos" (p, n_max, chemical potential,
/// inverse), "conductivity" (kappa), "mu" (the density-gradient heat flux coefficient),
/// "viscosity" (eta) and "dissipation" (I).
const std::vector<std::string>& closure_ingredients();
/// "<base>+<ingredient>:<donor>".
std::string composite_name(const std::string& base, const std::string& ingredient, const std::string& donor);

}  // namespace gw::continuum
