// Composite closure sets: a base set with ingredients taken from other registered sets
// (closure.hpp, "Composite sets"). Used by the ablation table of the comparison report.
#include <map>
#include <sstream>

#include "closure_impl.hpp"
#include "gw/common/error.hpp"

namespace gw::continuum {

const std::vector<std::string>& closure_ingredients() {
  static const std::vector<std::string> names{"eos", "conductivity", "mu", "viscosity", "dissipation"};
  return names;
}

std::string composite_name(const std::string& base, const std::string& ingredient, const std::string& donor) {
  return base + "+" + ingredient + ":" + donor;
}

namespace internal {

class CompositeClosure final : public Closure {
 public:
  /// `sets` by ingredient name; every ingredient of closure_ingredients() is present.
  CompositeClosure(const ClosureParams& p, std::string name, std::map<std::string, std::unique_ptr<Closure>> sets)
      : Closure(p), name_(std::move(name)), sets_(std::move(sets)), eos_(*sets_.at("eos")) {}

  std::string name() const override { return name_; }
  double n_max() const override { return eos_.n_max(); }
  Deriv compressibility(const Density& rho) const override { return eos_.compressibility(rho); }
  Deriv chemical_potential(const Density& rho) const override { return eos_.chemical_potential(rho); }
  Deriv contact_value(const Density& rho) const override { return eos_.contact_value(rho); }
  Density density_from_pressure(double p, double T) const override { return eos_.density_from_pressure(p, T); }
  Density density_from_pressure_near(double p, double T, const Density& near) const override {
    return eos_.density_from_pressure_near(p, T, near);
  }
  Deriv conductivity(const Density& rho, double T) const override {
    return part("conductivity").conductivity(own("conductivity", rho), T);
  }
  Deriv density_heat_flux_coefficient(const Density& rho, double T) const override {
    return part("mu").density_heat_flux_coefficient(own("mu", rho), T);
  }
  Deriv viscosity(const Density& rho, double T) const override {
    return part("viscosity").viscosity(own("viscosity", rho), T);
  }
  Deriv dissipation(const Density& rho, double T) const override {
    return part("dissipation").dissipation(own("dissipation", rho), T);
  }

 protected:
  double nZ_second_derivative(const Density& rho) const override { return eos_.nZ_second_derivative(rho); }

 private:
  const Closure& part(const std::string& ingredient) const { return *sets_.at(ingredient); }
  /// The density as the ingredient's own set carries it: the same gap when it shares the
  /// equation of state's close packing (exact even for a nearly jammed layer), else its own.
  Density own(const std::string& ingredient, const Density& rho) const {
    const Closure& s = part(ingredient);
    return s.n_max() == eos_.n_max() ? rho : s.density(rho.n);
  }

  std::string name_;
  std::map<std::string, std::unique_ptr<Closure>> sets_;
  const Closure& eos_;
};

std::unique_ptr<Closure> make_composite_closure(
    const std::string& name, const ClosureParams& p,
    const std::function<std::unique_ptr<Closure>(const std::string&, const ClosureParams&)>& make_row) {
  std::istringstream parts(name);
  std::string base;
  std::getline(parts, base, '+');
  std::map<std::string, std::string> donors;
  for (const auto& i : closure_ingredients()) donors[i] = base;
  for (std::string swap; std::getline(parts, swap, '+');) {
    const auto colon = swap.find(':');
    const std::string ingredient = swap.substr(0, colon);
    if (colon == std::string::npos || donors.count(ingredient) == 0) {
      std::string known;
      for (const auto& i : closure_ingredients()) known += (known.empty() ? "" : ", ") + i;
      throw InputError("closure " + name + ": '" + swap + "' is not <ingredient>:<set> with an ingredient of " + known);
    }
    donors[ingredient] = swap.substr(colon + 1);
  }
  std::map<std::string, std::unique_ptr<Closure>> sets;
  for (const auto& [ingredient, donor] : donors) sets[ingredient] = make_row(donor, p);
  return std::make_unique<CompositeClosure>(p, name, std::move(sets));
}

}  // namespace internal
}  // namespace gw::continuum
