#pragma once
// Internal: the hard-core equation-of-state base shared by the closure sets.
#include "gw/continuum/closure.hpp"

namespace gw::continuum::internal {

double particle_volume(int dimension, double d);

/// make_closure for a composite name ("base+ingredient:donor+...", closure.hpp); `make_row`
/// makes each registered set it draws on (make_closure itself, which validates the parameters).
std::unique_ptr<Closure> make_composite_closure(
    const std::string& name, const ClosureParams& p,
    const std::function<std::unique_ptr<Closure>(const std::string&, const ClosureParams&)>& make_row);

/// Closure whose equation of state is p = n T Z(f) with f = n / n_max and Z singular at f = 1.
/// Subclasses give Z and its f-derivatives as functions of (f, gap) so that nothing cancels near
/// close packing.
class HardCoreClosure : public Closure {
 public:
  HardCoreClosure(const ClosureParams& p, double n_max) : Closure(p), n_max_(n_max) {}
  double n_max() const override { return n_max_; }
  Deriv compressibility(const Density& rho) const override;
  Deriv chemical_potential(const Density& rho) const override;
  Density density_from_pressure(double p, double T) const override;
  Density density_from_pressure_near(double p, double T, const Density& near) const override;
  /// Closure::sound_speed_squared from one evaluation of the shape.
  Deriv sound_speed_squared(const Density& rho, double T) const override;

 protected:
  struct Shape {
    double Z;        // compressibility factor
    double dZ_df;    // dZ/df
    double d2Z_df2;  // d^2Z/df^2
    double Zm1;      // Z - 1 without cancellation
  };
  /// f = n/n_max and g = 1 - f, both accurate.
  virtual Shape shape(double f, double g) const = 0;
  /// J = int_0^f (Z(f') - 1)/f' df' (the excess chemical potential is Z - 1 + J).
  virtual double excess_integral(double f, double g) const = 0;
  double nZ_second_derivative(const Density& rho) const override;
  /// f from a Density, using whichever of n and gap carries it without cancellation.
  double fraction(const Density& rho) const {
    const double fa = rho.n / n_max_;
    return fa < 0.5 ? fa : 1.0 - rho.gap;
  }

  double n_max_;

 private:
  /// The root of ln(f Z(f)) = target in x = logit(f), iterated from x0 (density_from_pressure).
  Density invert(double target, double x0) const;
  /// h = n Z = n_max f Z(f): h''(n) = (2 Z' + f Z'') / n_max with ' = d/df, from the shape at f.
  double nZ_second_derivative(double f, const Shape& s) const { return (2.0 * s.dZ_df + f * s.d2Z_df2) / n_max_; }
};

}  // namespace gw::continuum::internal
