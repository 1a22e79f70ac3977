#include "gw/analysis/ensemble.hpp"

#include <cmath>
#include <string>

#include <gsl/gsl_cdf.h>

#include "gw/analysis/statistics.hpp"
#include "gw/common/error.hpp"

namespace gw::analysis {

namespace {

/// Student's t quantile with R - 1 degrees of freedom at the two-sided Gaussian probability of
/// `sigmas` standard deviations.
double t_bound(std::size_t runs, double sigmas) {
  return student_t_quantile(gsl_cdf_ugaussian_Q(sigmas), static_cast<double>(runs - 1));
}

/// The pooled ratio over `cells` from the runs with use[r] set.
double pooled_ratio(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& s,
                    const std::vector<std::size_t>& cells, const std::vector<bool>& use) {
  double scatter = 0.0, reported = 0.0;
  for (std::size_t c : cells) {
    double n = 0.0, sum = 0.0, sum2 = 0.0, err2 = 0.0;
    for (std::size_t r = 0; r < x.size(); ++r) {
      if (!use[r]) continue;
      n += 1.0;
      sum += x[r][c];
      err2 += s[r][c] * s[r][c];
    }
    const double m = sum / n;
    for (std::size_t r = 0; r < x.size(); ++r)
      if (use[r]) sum2 += (x[r][c] - m) * (x[r][c] - m);
    scatter += sum2 / (n - 1.0);
    reported += err2 / n;
  }
  return std::sqrt(scatter / reported);
}

}  // namespace

bool EnsembleCheck::consistent(double sigmas) const {
  return std::abs(std::log(ratio)) <= t_bound(runs, sigmas) * log_error;
}
double EnsembleCheck::lower(double sigmas) const { return std::exp(-t_bound(runs, sigmas) * log_error); }
double EnsembleCheck::upper(double sigmas) const { return std::exp(t_bound(runs, sigmas) * log_error); }

EnsembleCheck check_ensemble_errors(const std::vector<std::vector<double>>& values,
                                    const std::vector<std::vector<double>>& errors) {
  const std::size_t R = values.size();
  if (R < 3) throw Error("ensemble error check: needs at least 3 runs, got " + std::to_string(R));
  if (errors.size() != R) throw Error("ensemble error check: values and errors have different numbers of runs");
  const std::size_t C = values.front().size();
  for (std::size_t r = 0; r < R; ++r)
    if (values[r].size() != C || errors[r].size() != C)
      throw Error("ensemble error check: run " + std::to_string(r) + " has another number of cells");
  std::vector<std::size_t> cells;
  for (std::size_t c = 0; c < C; ++c) {
    bool ok = true;
    for (std::size_t r = 0; r < R; ++r)
      ok = ok && std::isfinite(values[r][c]) && std::isfinite(errors[r][c]) && errors[r][c] > 0.0;
    if (ok) cells.push_back(c);
  }
  if (cells.empty()) throw Error("ensemble error check: no cell has a value and an error in every run");

  EnsembleCheck out;
  out.runs = R;
  out.cells = cells.size();
  std::vector<bool> use(R, true);
  out.ratio = pooled_ratio(values, errors, cells, use);
  // Delete-one-run jackknife of ln(ratio).
  Jackknife jk(1);
  for (std::size_t r = 0; r < R; ++r) {
    use[r] = false;
    const double loo = std::log(pooled_ratio(values, errors, cells, use));
    jk.add({&loo, 1});
    use[r] = true;
  }
  out.log_error = jk.errors().front();
  const double v = out.log_error * out.log_error;
  out.effective_cells = v > 0.0 ? 1.0 / (2.0 * static_cast<double>(R - 1) * v) : 0.0;
  return out;
}

}  // namespace gw::analysis
