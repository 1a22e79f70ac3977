#include "gw/compare/stationarity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gw/common/error.hpp"

namespace gw::compare {

namespace {

double number(const fields::FieldSet& fs, const std::string& key) {
  const auto it = fs.metadata.find(key);
  if (it == fs.metadata.end()) return 0.0;
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
  return 0.0;
}

const fields::Field& field_of(const fields::FieldSet& fs, const std::string& name) {
  const auto* f = fs.find(name);
  if (!f) throw Error("stationarity: the particle fields have no '" + name + "'");
  return *f;
}

/// sum_ij rho_ij and sum_ij rho_ij^2 over `cells`, rho from the blocks' values of the field
/// (sample correlations over the blocks; rho_ij^2 less its first-order bias (1 - r^2)^2 / (B - 1),
/// floored at 0). Without at least 3 blocks: n and n (independent cells).
std::pair<double, double> correlation_sums(const std::vector<std::size_t>& cells,
                                           const std::vector<const fields::Field*>& blocks) {
  const double n = static_cast<double>(cells.size());
  const std::size_t B = blocks.size();
  if (B < 3) return {n, n};
  // Standardised block values u[k][b] = (x_kb - mean_k) / (sd_k sqrt(B - 1)), so r_ij = u_i . u_j.
  std::vector<std::vector<double>> u(cells.size(), std::vector<double>(B, 0.0));
  for (std::size_t k = 0; k < cells.size(); ++k) {
    double m = 0.0;
    for (std::size_t b = 0; b < B; ++b) m += blocks[b]->value[cells[k]];
    m /= static_cast<double>(B);
    double ss = 0.0;
    for (std::size_t b = 0; b < B; ++b) {
      u[k][b] = blocks[b]->value[cells[k]] - m;
      ss += u[k][b] * u[k][b];
    }
    for (double& x : u[k]) x = ss > 0 ? x / std::sqrt(ss) : 0.0;  // a constant cell correlates with nothing
  }
  double s1 = n, s2 = n;  // the diagonal
  const double bias = 1.0 / static_cast<double>(B - 1);
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (std::size_t j = i + 1; j < cells.size(); ++j) {
      double r = 0.0;
      for (std::size_t b = 0; b < B; ++b) r += u[i][b] * u[j][b];
      s1 += 2.0 * r;
      s2 += 2.0 * std::max(0.0, r * r - (1.0 - r * r) * (1.0 - r * r) * bias);
    }
  return {s1, s2};
}

StationarityTest test_region(const std::string& name, Region region, const std::vector<bool>& in,
                             const fields::Field& a, const fields::Field& b,
                             const std::vector<const fields::Field*>& blocks) {
  StationarityTest t;
  t.field = name;
  t.region = region;
  double sum = 0.0, sum2 = 0.0;
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (!in[i] || a.error.size() <= i || b.error.size() <= i) continue;
    const double s = std::hypot(a.error[i], b.error[i]);
    const double z = (a.value[i] - b.value[i]) / s;
    if (!(s > 0) || !std::isfinite(z)) continue;
    bool finite = true;
    for (const auto* f : blocks) finite = finite && i < f->value.size() && std::isfinite(f->value[i]);
    if (!finite) continue;  // a cell empty in some block has no correlation to give
    used.push_back(i);
    sum += z;
    sum2 += z * z;
  }
  t.cells = used.size();
  if (t.cells == 0) return t;
  const double n = static_cast<double>(t.cells);
  const auto [s1, s2] = correlation_sums(used, blocks);
  const double var_sum = std::max(s1, 1.0);  // at least one independent cell's worth
  t.rms_z = std::sqrt(sum2 / n);
  t.drift_z = sum / std::sqrt(var_sum);
  t.effective_cells = n * n / var_sum;
  t.rms_limit = 1.0 + 3.0 * std::sqrt(std::max(s2, n) / (2.0 * n * n));
  t.flagged = t.rms_z > t.rms_limit || std::abs(t.drift_z) > 3.0;
  return t;
}

}  // namespace

bool Stationarity::any_flagged() const {
  for (const auto& t : tests)
    if (t.flagged) return true;
  return false;
}

Stationarity stationarity(const fields::FieldSet& full, const std::pair<fields::FieldSet, fields::FieldSet>& halves,
                          const std::vector<fields::FieldSet>& blocks, const std::vector<std::string>& fields,
                          const RegionRule& rule) {
  Stationarity s;
  s.tau_int = number(full, "statistics.tau_int");
  s.blocks = static_cast<std::int64_t>(number(full, "statistics.blocks"));
  s.block_length = static_cast<std::int64_t>(number(full, "statistics.block_length"));
  s.blocks_adequate = number(full, "statistics.blocks_adequate") != 0.0;
  const RegionMask mask = classify(full.grid, field_of(full, "packing_fraction").value, rule);
  for (const auto& name : fields) {
    const auto& a = field_of(halves.first, name);
    const auto& b = field_of(halves.second, name);
    std::vector<const fields::Field*> per_block;
    for (const auto& fs : blocks) per_block.push_back(&field_of(fs, name));
    s.tests.push_back(test_region(name, Region::dense, mask.dense, a, b, per_block));
    s.tests.push_back(test_region(name, Region::dilute, mask.dilute, a, b, per_block));
  }
  return s;
}

std::string describe(const StationarityTest& t) {
  return fmt::format("{} {}: the window's halves differ by rms {:.2f} s.e. over {} cells (limit {:.2f}), drift {:+.1f} "
                     "({:.1f} effective cells)",
                     t.field, to_string(t.region), t.rms_z, t.cells, t.rms_limit, t.drift_z, t.effective_cells);
}

}  // namespace gw::compare
