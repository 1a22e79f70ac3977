#include "gw/studies/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gw/analysis/fit.hpp"
#include "gw/analysis/statistics.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/compare/setup.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/studies/workers.hpp"
#include "plot.hpp"

namespace gw::studies {
namespace fs = std::filesystem;

double relative_l2(const std::vector<double>& a, const std::vector<double>& b, const std::vector<bool>& mask) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size() && i < mask.size(); ++i) {
    if (!mask[i] || !std::isfinite(a[i]) || !std::isfinite(b[i])) continue;
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return den > 0 ? std::sqrt(num / den) : std::numeric_limits<double>::quiet_NaN();
}

Deviation relative_deviation(const Profile& a, const Profile& b, const std::vector<bool>& mask) {
  const auto used = [&](std::size_t i) {
    return i < mask.size() && mask[i] && std::isfinite(a.value[i]) && std::isfinite(b.value[i]);
  };
  const std::size_t n = std::min(a.value.size(), b.value.size());
  double S2 = 0, B2 = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (used(i)) {
      S2 += (a.value[i] - b.value[i]) * (a.value[i] - b.value[i]);
      B2 += b.value[i] * b.value[i];
    }
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(B2 > 0)) return {nan, nan};
  const double S = std::sqrt(S2), B = std::sqrt(B2), D = S / B;
  if (S == 0) return {0.0, 0.0};  // a profile against itself
  // D = S / B: dD/da_i = (a_i - b_i) / (S B), dD/db_i = -(a_i - b_i) / (S B) - D b_i / B^2.
  double var = 0;
  const auto err = [](const Profile& p, std::size_t i) { return i < p.error.size() ? p.error[i] : 0.0; };
  for (std::size_t i = 0; i < n; ++i) {
    if (!used(i)) continue;
    const double da = (a.value[i] - b.value[i]) / (S * B), db = -da - D * b.value[i] / B2;
    const double ea = err(a, i), eb = err(b, i);
    if (!std::isfinite(ea) || !std::isfinite(eb)) return {D, nan};
    var += da * da * ea * ea + db * db * eb * eb;
  }
  return {D, std::sqrt(var)};
}

Profile seed_mean(const std::vector<Profile>& runs) {
  if (runs.empty()) return {};
  if (runs.size() == 1) return runs.front();
  const std::size_t n = runs.front().value.size();
  Profile out;
  out.value.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.error = out.value;
  std::vector<double> x(runs.size());
  for (std::size_t i = 0; i < n; ++i) {
    bool finite = true;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      x[k] = i < runs[k].value.size() ? runs[k].value[i] : std::numeric_limits<double>::quiet_NaN();
      finite = finite && std::isfinite(x[k]);
    }
    if (!finite) continue;
    out.value[i] = analysis::mean(x);
    out.error[i] = analysis::standard_error(x);
  }
  return out;
}

namespace {

/// The jackknife variance of K leave-one-out values: (K - 1)/K sum_k (x_k - mean x)^2.
double jackknife_variance(const std::vector<double>& loo) {
  const double K = static_cast<double>(loo.size()), m = analysis::mean(loo);
  double s = 0;
  for (double x : loo) s += (x - m) * (x - m);
  return (K - 1) / K * s;
}

/// The runs without run k.
std::vector<Profile> without_run(const std::vector<Profile>& runs, std::size_t k) {
  std::vector<Profile> rest;
  for (std::size_t j = 0; j < runs.size(); ++j)
    if (j != k) rest.push_back(runs[j]);
  return rest;
}

/// The jackknife variance over `runs` of f(mean of the runs).
double jackknife_variance(const std::vector<Profile>& runs, const std::function<double(const Profile&)>& f) {
  std::vector<double> loo;
  for (std::size_t k = 0; k < runs.size(); ++k) loo.push_back(f(seed_mean(without_run(runs, k))));
  return jackknife_variance(loo);
}

Profile without_errors(Profile p) {
  p.error.clear();
  return p;
}

}  // namespace

Deviation seed_deviation(const std::vector<Profile>& a, const std::vector<Profile>& b, const std::vector<bool>& mask) {
  if (a.empty() || b.empty()) throw Error("seed_deviation: a side without runs");
  const Profile ma = seed_mean(a), mb = seed_mean(b);
  Deviation d = relative_deviation(ma, mb, mask);
  double var = 0;
  if (a.size() >= 2) {
    var += jackknife_variance(a, [&](const Profile& p) { return relative_l2(p.value, mb.value, mask); });
  } else {
    const double e = relative_deviation(ma, without_errors(mb), mask).error;
    var += e * e;
  }
  if (b.size() >= 2) {
    var += jackknife_variance(b, [&](const Profile& p) { return relative_l2(ma.value, p.value, mask); });
  } else {
    const double e = relative_deviation(without_errors(ma), mb, mask).error;
    var += e * e;
  }
  d.error = d.value == 0 ? 0.0 : std::sqrt(var);
  return d;
}

Extrapolated extrapolate_to_zero(const std::vector<double>& d, const std::vector<Profile>& systems,
                                 const std::vector<bool>& mask) {
  if (d.size() != systems.size() || d.size() < 2) throw Error("extrapolate_to_zero: need two or more sizes");
  const std::size_t n = systems.front().value.size();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Extrapolated out;
  out.profile.value.assign(n, nan);
  out.profile.error.assign(n, nan);
  std::vector<double> y(d.size()), e(d.size());
  for (std::size_t i = 0; i < n; ++i) {
    bool usable = true;
    for (std::size_t g = 0; g < d.size() && usable; ++g) {
      const Profile& p = systems[g];
      y[g] = i < p.value.size() ? p.value[i] : nan;
      e[g] = i < p.error.size() ? p.error[i] : nan;
      usable = std::isfinite(y[g]) && std::isfinite(e[g]) && e[g] > 0;
    }
    if (!usable) continue;
    const analysis::LineFit f = analysis::fit_line(d, y, e);
    out.profile.value[i] = f.intercept;
    out.profile.error[i] = f.intercept_error;
    if (i < mask.size() && mask[i]) {
      out.chi2 += f.chi2;
      out.dof += d.size() - 2;
    }
  }
  return out;
}

Deviation extrapolated_deviation(const std::vector<double>& d, const std::vector<std::vector<Profile>>& runs,
                                 const Profile& b, const std::vector<bool>& mask) {
  if (runs.size() != d.size()) throw Error("extrapolated_deviation: need the runs of every size");
  std::vector<Profile> means;
  for (const auto& r : runs) {
    if (r.empty()) throw Error("extrapolated_deviation: a size without runs");
    means.push_back(seed_mean(r));
  }
  const Profile limit = extrapolate_to_zero(d, means, mask).profile;
  Deviation dev = relative_deviation(limit, b, mask);
  const std::size_t K = runs.front().size();
  const bool paired = K >= 2 && std::all_of(runs.begin(), runs.end(), [&](const auto& r) { return r.size() == K; });
  if (!paired || dev.value == 0) return dev;
  // Leave run k of every size out; the fit keeps the whole set's weights, so each replicate is the
  // same linear estimator of the cells.
  std::vector<double> loo;
  for (std::size_t k = 0; k < K; ++k) {
    std::vector<Profile> rest_means;
    for (std::size_t g = 0; g < runs.size(); ++g)
      rest_means.push_back({seed_mean(without_run(runs[g], k)).value, means[g].error});
    loo.push_back(relative_l2(extrapolate_to_zero(d, rest_means, mask).profile.value, b.value, mask));
  }
  dev.error = std::sqrt(jackknife_variance(loo));
  return dev;
}

std::vector<bool> bed_mask(const fields::Grid& grid, const std::vector<double>& phi, double wall_layer,
                           double min_packing) {
  const auto zc = grid.z_centres();
  std::vector<bool> m(zc.size(), false);
  for (std::size_t i = 0; i < zc.size() && i < phi.size(); ++i)
    m[i] = zc[i] >= wall_layer && std::isfinite(phi[i]) && phi[i] >= min_packing;
  return m;
}

double total_dissipation(const fields::FieldSet& fs) {
  const auto& I = fs.at(fields::names::dissipation).value;
  double s = 0;
  for (std::size_t i = 0; i < I.size(); ++i)
    if (std::isfinite(I[i])) s += I[i] * (fs.grid.z_edges[i + 1] - fs.grid.z_edges[i]);
  return s;
}

double total_temperature_per_mass(const fields::FieldSet& fs, double mass) {
  const auto& n = fs.at(fields::names::number_density).value;
  const auto& T = fs.at(fields::names::temperature).value;
  double nT = 0, nn = 0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double dz = fs.grid.z_edges[i + 1] - fs.grid.z_edges[i];
    if (!(n[i] > 0) || !std::isfinite(T[i])) continue;  // empty bins carry no kinetic energy
    nT += n[i] * T[i] * dz;
    nn += n[i] * dz;
  }
  return nn > 0 ? nT / (mass * nn) : std::numeric_limits<double>::quiet_NaN();
}

namespace {

std::vector<double> per_mass(std::vector<double> T, double m) {
  for (double& t : T) t /= m;
  return T;
}

/// The norm of a's errors against b's values, over the mask where both are finite: the relative
/// L2 deviation from b that a's noise alone gives (about sqrt(2) times error_norm_against(a, a)
/// for two independent runs like a).
double error_norm_against(const Profile& a, const Profile& b, const std::vector<bool>& mask) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.error.size() && i < b.value.size() && i < mask.size(); ++i) {
    if (!mask[i] || !std::isfinite(a.error[i]) || !std::isfinite(b.value[i])) continue;
    num += a.error[i] * a.error[i];
    den += b.value[i] * b.value[i];
  }
  return den > 0 ? std::sqrt(num / den) : std::numeric_limits<double>::quiet_NaN();
}

void check_common_grid(const fields::Grid& a, const fields::Grid& b, const std::string& what) {
  bool same = a.z_edges.size() == b.z_edges.size();
  for (std::size_t i = 0; same && i < a.z_edges.size(); ++i)
    same = std::abs(a.z_edges[i] - b.z_edges[i]) <= 1e-9 * std::max(1.0, std::abs(b.z_edges[i]));
  if (!same) throw Error("scaling: " + what + " is not on the study's common grid");
}

/// What a thermal member's own report says of its run: cost, and its window's statistics.
struct RunInfo {
  std::uint64_t events = 0;
  double wall_seconds = 0;
  double tau_int = 0;     // samples
  std::int64_t blocks = 0;
  bool blocks_adequate = true;
  std::vector<std::string> flagged;  // the stationarity tests that failed, described
};

RunInfo read_run_info(const fs::path& report_json) {
  std::ifstream in(report_json);
  if (!in) return {};
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("run")) return {};
  RunInfo info;
  info.events = j["run"].value("events", std::uint64_t{0});
  info.wall_seconds = j["run"].value("wall_seconds", 0.0);
  if (const auto s = j.find("stationarity"); s != j.end() && s->is_object()) {
    info.tau_int = s->value("tau_int_samples", 0.0);
    info.blocks = s->value("blocks", std::int64_t{0});
    info.blocks_adequate = s->value("blocks_adequate", true);
    for (const auto& t : s->value("tests", nlohmann::json::array()))
      if (t.value("flagged", false))
        info.flagged.push_back(fmt::format("{} {}: halves rms {:.2f} s.e. (limit {:.2f}), drift {:+.1f}",
                                           t.value("field", ""), t.value("region", ""), t.value("rms_z", 0.0),
                                           t.value("rms_limit", 0.0), t.value("drift_z", 0.0)));
  }
  return info;
}

nlohmann::json read_member_json(const Member& m) {
  const fs::path f = m.output_dir / "member.json";
  std::ifstream in(f);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (!in || j.is_discarded()) throw Error("scaling: cannot read " + f.string());
  return j;
}

}  // namespace

namespace {

Provenance study_provenance(const Plan& plan) {
  Provenance p = make_provenance("study", "scaling");
  p.case_name = plan.reference.info.name;
  p.case_toml = config::to_toml(plan.reference);
  p.seed = plan.reference.run.seed;
  p.command_line = plan.command_line;
  return p;
}

/// The members of each system: consecutive runs of one group, [begin, end) into plan.members.
std::vector<std::pair<std::size_t, std::size_t>> groups_of(const Plan& plan) {
  std::vector<std::pair<std::size_t, std::size_t>> g;
  for (std::size_t k = 0; k < plan.members.size(); ++k)
    if (g.empty() || plan.members[k].group != plan.members[g.back().first].group)
      g.push_back({k, k + 1});
    else
      g.back().second = k + 1;
  return g;
}

void require_done(const Member& m) {
  if (!member_done(m)) throw Error("scaling: member " + m.label + " has no complete run in " + m.output_dir.string());
}

Profile profile_of(const fields::Field& f, double scale) {
  Profile p{f.value, f.error};
  for (double& v : p.value) v *= scale;
  for (double& e : p.error) e *= scale;
  return p;
}

/// Mean and error of one number over the seeds: the seed-to-seed standard error, or `single`
/// (the run's own error; none, NaN, by default) for one seed.
std::pair<double, double> over_seeds(const std::vector<double>& x,
                                     double single = std::numeric_limits<double>::quiet_NaN()) {
  if (x.size() == 1) return {x.front(), single};
  return {analysis::mean(x), analysis::standard_error(x)};
}

/// The top of the highest cell in `mask`: study profiles are drawn up to there, as far as the
/// deviations reach (the nearly empty top carries no information). 0 when no cell is in it.
double bed_top(const fields::Grid& grid, const std::vector<bool>& mask) {
  double top = 0;
  for (std::size_t i = 0; i < mask.size() && i + 1 < grid.z_edges.size(); ++i)
    if (mask[i]) top = grid.z_edges[i + 1];
  return top;
}

/// One system of a thermal study: its seeds' profiles averaged, in k_B T / m for the temperature.
struct SystemProfiles {
  Profile phi, T;                        // the seeds' means
  std::vector<Profile> phi_runs, T_runs;  // each seed's own
  std::vector<double> total_dissipation, total_temperature;
};

SystemProfiles system_profiles(const std::vector<fields::FieldSet>& runs, double mass) {
  SystemProfiles sp;
  for (const auto& fs : runs) {
    sp.phi_runs.push_back(profile_of(fs.at(fields::names::packing_fraction), 1.0));
    sp.T_runs.push_back(profile_of(fs.at(fields::names::temperature), 1.0 / mass));
    sp.total_dissipation.push_back(total_dissipation(fs));
    sp.total_temperature.push_back(total_temperature_per_mass(fs, mass));
  }
  sp.phi = seed_mean(sp.phi_runs);
  sp.T = seed_mean(sp.T_runs);
  return sp;
}

/// A weighted power-law fit of the deviations over d; unweighted when some deviation has no
/// usable error (the fit then has no chi^2).
std::optional<analysis::PowerLawFit> convergence_fit(const std::vector<double>& d, const std::vector<double>& y,
                                                     const std::vector<double>& e) {
  if (d.size() < 2) return std::nullopt;
  const bool weighted = std::all_of(e.begin(), e.end(), [](double v) { return std::isfinite(v) && v > 0; });
  try {
    return weighted ? analysis::fit_power_law(d, y, e) : analysis::fit_power_law(d, y);
  } catch (const Error& ex) {
    log::warn("scaling: no convergence fit: {}", ex.what());
    return std::nullopt;
  }
}

/// One closure's continuum on the study's grid (reference units, with the wall offset) and its bed.
struct ContinuumProfiles {
  std::string closure;
  Profile phi, T;  // T: k_B T / m
  std::vector<bool> mask;
  double total_temperature = 0.0;
};

ContinuumProfiles continuum_profiles(const config::Case& reference, const std::string& closure,
                                     const fields::Grid& grid, double wall_layer, double min_packing) {
  const auto sol = continuum::solve_steady(compare::steady_params(reference, closure));
  const fields::FieldSet cont = compare::continuum_fields(reference, sol, grid);
  ContinuumProfiles c;
  c.closure = closure;
  c.phi = {cont.at(fields::names::packing_fraction).value, {}};
  c.T = {per_mass(cont.at(fields::names::temperature).value, reference.system.mass), {}};
  c.mask = bed_mask(grid, c.phi.value, wall_layer, min_packing);
  c.total_temperature = total_temperature_per_mass(cont, reference.system.mass);
  return c;
}

/// The case whose continuum the particles approach as d -> 0 at a fixed hydrodynamic state: the
/// reference with the Dirichlet wall and no wall offset, since the temperature jump (~ the mean
/// free path ~ d) and the offset (d/2) vanish with d.
config::Case limit_case(config::Case c) {
  c.continuum.wall = config::ContinuumWall::dirichlet;
  c.continuum.wall_offset = config::WallOffset::wall;
  return c;
}

/// A closure's gap at every size against that size's own continuum (own[g]: with its own jump
/// and offset; runs[g]: the runs of size d[g]) and, with two or more sizes (the d -> 0 profiles
/// given), the d -> 0 profiles' gap against the limit continuum.
ClosureGap closure_gap(const std::vector<ContinuumProfiles>& own, const ContinuumProfiles& limit,
                       const std::vector<double>& d, const std::vector<std::vector<Profile>>& phi_runs,
                       const std::vector<std::vector<Profile>>& T_runs, const std::optional<Extrapolated>& phi0,
                       const std::optional<Extrapolated>& T0) {
  ClosureGap g;
  g.closure = limit.closure;
  for (std::size_t k = 0; k < d.size(); ++k) {
    g.phi.push_back(seed_deviation(phi_runs[k], {own[k].phi}, own[k].mask));
    g.T.push_back(seed_deviation(T_runs[k], {own[k].T}, own[k].mask));
  }
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  g.phi_limit = g.T_limit = {nan, nan};
  g.phi_floor = g.T_floor = nan;
  if (!phi0 || !T0) return g;
  g.phi_limit = extrapolated_deviation(d, phi_runs, limit.phi, limit.mask);
  g.T_limit = extrapolated_deviation(d, T_runs, limit.T, limit.mask);
  g.phi_floor = error_norm_against(phi0->profile, limit.phi, limit.mask);
  g.T_floor = error_norm_against(T0->profile, limit.T, limit.mask);
  return g;
}

/// Whether straight lines in d describe the cells: chi^2 of the cell fits below its 99.9 %
/// quantile (always with two sizes, where the lines are exact).
bool linear_in_d(const Extrapolated& e) {
  return e.dof == 0 || analysis::chi2_upper_tail(e.chi2, static_cast<double>(e.dof)) > 1e-3;
}

}  // namespace

StudyReport analyse(const Plan& plan) {
  if (plan.members.empty()) throw Error("scaling: empty study");
  if (plan.vibrated()) throw Error("scaling: a vibrated study is analysed by analyse_vibrated");
  StudyReport rep;
  rep.name = plan.name;
  rep.reference_case = plan.reference.info.name;
  rep.closure = plan.reference.continuum.closures.front();
  rep.seeds = plan.seeds;
  rep.provenance = study_provenance(plan);

  const auto groups = groups_of(plan);
  std::optional<fields::Grid> grid;
  std::vector<SystemProfiles> systems;
  for (const auto& [b, e] : groups) {
    std::vector<fields::FieldSet> runs;
    for (std::size_t k = b; k < e; ++k) {
      require_done(plan.members[k]);
      runs.push_back(fields::read((plan.members[k].output_dir / "particles.h5").string()));
      if (grid)
        check_common_grid(runs.back().grid, *grid, plan.members[k].label);
      else
        grid = runs.back().grid;
    }
    systems.push_back(system_profiles(runs, plan.members[b].resolved.system.mass));
  }

  // The continuum once per closure, for the reference, on the common grid (reference units).
  const double wall = plan.reference.check.wall_layer, min_phi = plan.reference.check.min_packing;
  std::vector<ContinuumProfiles> conts;
  for (const auto& closure : plan.reference.continuum.closures)
    conts.push_back(continuum_profiles(plan.reference, closure, *grid, wall, min_phi));
  const auto& mask_c = conts.front().mask;  // the first closure's bed: members' noise level and the plot
  rep.continuum_total_temperature = conts.front().total_temperature;
  // The finest system: smallest d.
  std::size_t finest = 0;
  for (std::size_t g = 1; g < groups.size(); ++g)
    if (plan.members[groups[g].first].system.d < plan.members[groups[finest].first].system.d) finest = g;
  const SystemProfiles& f = systems[finest];
  const auto mask_f = bed_mask(*grid, f.phi.value, wall, min_phi);

  // Every closure's gap at each size and at d -> 0 (through the d -> 0 profiles, if >= 2 sizes).
  std::vector<double> d;
  std::vector<std::vector<Profile>> phi_runs, T_runs;
  std::vector<Profile> phi_means, T_means;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    d.push_back(plan.members[groups[g].first].system.d);
    phi_runs.push_back(systems[g].phi_runs);
    T_runs.push_back(systems[g].T_runs);
    phi_means.push_back(systems[g].phi);
    T_means.push_back(systems[g].T);
  }
  std::optional<Extrapolated> phi0, T0;
  if (d.size() >= 2) {
    phi0 = extrapolate_to_zero(d, phi_means, mask_c);
    T0 = extrapolate_to_zero(d, T_means, mask_c);
    const auto per_dof = [](const Extrapolated& e) {
      return e.dof > 0 ? e.chi2 / static_cast<double>(e.dof) : std::numeric_limits<double>::quiet_NaN();
    };
    rep.phi_extrapolation_chi2_per_dof = per_dof(*phi0);
    rep.T_extrapolation_chi2_per_dof = per_dof(*T0);
    rep.phi_linear_in_d = linear_in_d(*phi0);
    rep.T_linear_in_d = linear_in_d(*T0);
  }
  const config::Case limit = limit_case(plan.reference);
  const bool reference_is_limit = limit == plan.reference;  // Dirichlet, no offset: conts serve
  for (std::size_t k = 0; k < conts.size(); ++k) {
    const std::string& closure = conts[k].closure;
    std::vector<ContinuumProfiles> own;
    for (const auto& [b, e] : groups)
      own.push_back(continuum_profiles(plan.members[b].resolved, closure, *grid, wall, min_phi));
    const ContinuumProfiles at_limit =
        reference_is_limit ? conts[k] : continuum_profiles(limit, closure, *grid, wall, min_phi);
    rep.gaps.push_back(closure_gap(own, at_limit, d, phi_runs, T_runs, phi0, T0));
  }

  std::vector<std::string> labels;
  std::vector<double> dphi, dphi_e, dT, dT_e;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& m = plan.members[groups[g].first];
    const SystemProfiles& sp = systems[g];
    MemberResult r;
    r.d = m.system.d;
    r.N = m.system.N;
    r.r = m.system.r;
    r.mass = m.resolved.system.mass;
    r.seeds = groups[g].second - groups[g].first;
    const Deviation pc = rep.gaps.front().phi[g], tc = rep.gaps.front().T[g];
    const Deviation pf = g == finest ? Deviation{} : seed_deviation(sp.phi_runs, f.phi_runs, mask_f);
    const Deviation tf = g == finest ? Deviation{} : seed_deviation(sp.T_runs, f.T_runs, mask_f);
    std::tie(r.phi_vs_continuum, r.phi_vs_continuum_error) = std::pair{pc.value, pc.error};
    std::tie(r.T_vs_continuum, r.T_vs_continuum_error) = std::pair{tc.value, tc.error};
    std::tie(r.phi_vs_finest, r.phi_vs_finest_error) = std::pair{pf.value, pf.error};
    std::tie(r.T_vs_finest, r.T_vs_finest_error) = std::pair{tf.value, tf.error};
    r.phi_error = error_norm_against(sp.phi, sp.phi, mask_c);  // the statistical size of a deviation
    std::tie(r.total_dissipation, r.total_dissipation_error) = over_seeds(sp.total_dissipation);
    std::tie(r.total_temperature, r.total_temperature_error) = over_seeds(sp.total_temperature);
    for (std::size_t k = groups[g].first; k < groups[g].second; ++k) {
      const RunInfo info = read_run_info(plan.members[k].output_dir / "report.json");
      r.events += info.events;
      r.wall_seconds += info.wall_seconds;
      r.tau_int = std::max(r.tau_int, info.tau_int);
      r.blocks = k == groups[g].first ? info.blocks : std::min(r.blocks, info.blocks);
      r.blocks_adequate = r.blocks_adequate && info.blocks_adequate;
      for (const auto& test : info.flagged) {
        r.stationarity_flags.push_back(plan.members[k].label + ": " + test);
        log::warn("scaling: {}: not stationary: {}", plan.members[k].label, test);
      }
    }
    rep.members.push_back(r);
    dphi.push_back(r.phi_vs_continuum);
    dphi_e.push_back(r.phi_vs_continuum_error);
    dT.push_back(r.T_vs_continuum);
    dT_e.push_back(r.T_vs_continuum_error);
    labels.push_back(fmt::format("d = {:.6g} (N = {})", m.system.d, m.system.N));
  }
  rep.phi_convergence = convergence_fit(d, dphi, dphi_e);
  rep.T_convergence = convergence_fit(d, dT, dT_e);

  // The plot: every system, the d -> 0 profiles, then every closure's continuum.
  std::vector<Profile> phi_cols = phi_means, T_cols = T_means;
  if (phi0) {
    phi_cols.push_back(phi0->profile);
    T_cols.push_back(T0->profile);
    labels.push_back("d -> 0 (extrapolated)");
  }
  std::vector<std::string> closure_names;
  for (const auto& c : conts) {
    phi_cols.push_back(c.phi);
    T_cols.push_back(c.T);
    closure_names.push_back(c.closure);
  }

  write_report(plan.dir, rep, [&] {
    StudyPlot sp{plan.name, labels, grid->z_centres(), bed_top(*grid, mask_c), phi_cols, T_cols, closure_names};
    auto plots = write_study_plots(plan.dir, sp);
    for (auto& p : write_totals_plot(plan.dir, plan.name, rep.members, rep.continuum_total_temperature))
      plots.push_back(std::move(p));
    return plots;
  });
  return rep;
}

VibratedReport analyse_vibrated(const Plan& plan) {
  if (plan.members.empty()) throw Error("scaling: empty study");
  if (!plan.vibrated()) throw Error("analyse_vibrated: not a vibrated study");
  VibratedReport rep;
  rep.name = plan.name;
  rep.reference_case = plan.reference.info.name;
  rep.container = scaling::to_string(plan.container);
  rep.min_packing = plan.reference.check.min_packing;
  rep.seeds = plan.seeds;
  rep.provenance = study_provenance(plan);
  std::vector<Profile> phi_cols, T_cols;
  std::vector<std::string> labels;
  std::optional<fields::Grid> z_grid;
  std::vector<bool> z_mask;
  for (const auto& [b, e] : groups_of(plan)) {
    const Member& first = plan.members[b];
    VibratedMemberResult r;
    r.label = first.group;
    r.seeds = e - b;
    r.d = first.system.d;
    r.S = first.strength;
    r.N = first.system.N;
    r.r = first.system.r;
    r.mass = first.resolved.system.mass;
    r.A_f = first.system.A_f;
    r.w_f = first.system.w_f;
    std::vector<double> a0, a0_e, a0_whole, w0, w0_e, w0_edge, w0_edge_e, I0, C, C_e, C_noise, Cw, Cw_e, B, B_e,
        B_noise, Tt;
    std::vector<Profile> phi, T;
    double periods = 0;
    r.drifting = 0;
    for (std::size_t k = b; k < e; ++k) {
      const Member& m = plan.members[k];
      require_done(m);
      const auto j = read_member_json(m);
      a0.push_back(j.at("a0").get<double>());
      a0_e.push_back(j.at("a0_error").get<double>());
      a0_whole.push_back(j.value("a0_whole", a0.back()));
      if (const auto why = j.find("w0_not_measured"); why != j.end()) {
        r.w0_not_measured = m.label + ": " + why->get<std::string>();
        ++r.w0_unmeasured;
      } else {
        I0.push_back(j.at("I0").get<double>());
        w0_edge.push_back(j.at("w0").get<double>());
        w0_edge_e.push_back(j.at("w0_error").get<double>());
        if (j.value("w0_resolved", true)) {
          w0.push_back(w0_edge.back());
          w0_e.push_back(w0_edge_e.back());
        }
      }
      const double drift = j.value("drift_z", 0.0);
      if (std::abs(drift) > std::abs(r.drift_z)) r.drift_z = drift;
      if (!j.value("stationary", true)) {
        ++r.drifting;
        log::warn("scaling: {}: z_cm drifts (the halves' means {:.1f} standard errors apart): a0 is the blocks' own "
                  "std ({:.4g}; the whole series' is {:.4g})",
                  m.label, drift, a0.back(), a0_whole.back());
      }
      r.events += j.at("events").get<std::uint64_t>();
      r.cpu_seconds += j.at("cpu_seconds").get<double>();
      periods += (m.resolved.run.equilibration + m.resolved.run.duration) * r.w_f / (2 * std::numbers::pi);
      const auto f = fields::read((m.output_dir / "fields.h5").string());
      if (f.grid.dimension() == 2) {
        const auto ci = analysis::convection_intensity(f, rep.min_packing);
        r.has_C = true;
        C.push_back(ci.C);
        C_e.push_back(ci.error);
        C_noise.push_back(ci.noise);
        r.C_z = ci.z;
        const auto ra = analysis::roll_amplitude(f, rep.min_packing, kRollModes);
        B.push_back(ra.amplitude);
        B_e.push_back(ra.error);
        B_noise.push_back(ra.noise);
        r.roll_z = ra.z;
        r.roll_mode = ra.mode;
        if (const auto w = j.find("convection_window"); w != j.end() && w->at("C").is_number()) {
          r.C_window_length = w->at("window").get<double>();
          Cw.push_back(w->at("C").get<double>());
          Cw_e.push_back(w->at("C_error").is_number() ? w->at("C_error").get<double>() : 0.0);
        }
      } else {
        if (z_grid)
          check_common_grid(f.grid, *z_grid, m.label);
        else
          z_grid = f.grid;
        Tt.push_back(total_temperature_per_mass(f, r.mass));
        phi.push_back(profile_of(f.at(fields::names::packing_fraction), 1.0));
        T.push_back(profile_of(f.at(fields::names::temperature), 1.0 / r.mass));
      }
    }
    std::tie(r.a0, r.a0_error) = over_seeds(a0, a0_e.front());
    double block2 = 0;
    for (double x : a0_e) block2 += x * x;
    r.a0_block_error = std::sqrt(block2) / static_cast<double>(a0_e.size());
    r.a0_whole = analysis::mean(a0_whole);
    r.w0_seeds = w0.size();
    r.w0_resolved = !w0.empty();
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    r.I0 = I0.empty() ? nan : analysis::mean(I0);
    // Every seed's peak on the edge: the edge value is a bound, shown as such and never fitted.
    if (r.w0_resolved)
      std::tie(r.w0, r.w0_error) = over_seeds(w0, w0_e.front());
    else if (!w0_edge.empty())
      std::tie(r.w0, r.w0_error) = over_seeds(w0_edge, w0_edge_e.front());
    else
      r.w0 = r.w0_error = nan;  // no seed measured it
    r.stationary = r.drifting == 0;
    if (r.has_C) {
      std::tie(r.C, r.C_error) = over_seeds(C, C_e.front());
      r.C_star = r.C / (r.A_f * r.w_f);  // against the shaking velocity: 1 at the thesis' onset
      r.C_star_error = r.C_error / (r.A_f * r.w_f);
      r.C_noise = analysis::mean(C_noise);
      std::tie(r.roll, r.roll_error) = over_seeds(B, B_e.front());
      r.roll_noise = analysis::mean(B_noise);
      // Every seed must have its windows, or the seed mean would mix in fewer seeds silently.
      if (!Cw.empty() && Cw.size() == C.size()) {
        r.has_C_window = true;
        std::tie(r.C_window, r.C_window_error) = over_seeds(Cw, Cw_e.front());
        r.C_window_star = r.C_window / (r.A_f * r.w_f);
        r.C_window_star_error = r.C_window_error / (r.A_f * r.w_f);
      }
    }
    if (!Tt.empty()) {
      std::tie(r.total_temperature, r.total_temperature_error) = over_seeds(Tt);
      phi_cols.push_back(seed_mean(phi));
      T_cols.push_back(seed_mean(T));
      labels.push_back(fmt::format("d = {:.6g} (N = {})", r.d, r.N));
      if (z_mask.empty()) z_mask = bed_mask(*z_grid, phi_cols.back().value, 0.0, rep.min_packing);
    }
    r.events_per_cpu_second = r.cpu_seconds > 0 ? static_cast<double>(r.events) / r.cpu_seconds : 0.0;
    r.periods_per_cpu_second = r.cpu_seconds > 0 ? periods / r.cpu_seconds : 0.0;
    rep.members.push_back(r);
  }
  // Fig. 5.4 fits over d at the first strength.
  {
    // A w0 on the edge of the search range is a bound, not a measurement: it enters neither the
    // fit nor the plot.
    std::vector<double> da, a, ae, dw, w, we;
    for (const auto& r : rep.members) {
      if (r.S != rep.members.front().S) continue;
      da.push_back(r.d);
      a.push_back(r.a0);
      ae.push_back(r.a0_error);
      if (!r.w0_resolved) continue;
      dw.push_back(r.d);
      w.push_back(r.w0);
      we.push_back(r.w0_error);
    }
    try {
      if (da.size() >= 2) rep.a0_fit = analysis::fit_power_law(da, a, ae);
      if (dw.size() >= 2) rep.w0_fit = analysis::fit_power_law(dw, w, we);
    } catch (const Error& e) {
      log::warn("scaling: no a0/w0 fit: {}", e.what());
    }
  }
  // Fig. 5.5b: S* for every d with at least two strengths.
  std::vector<double> ds;
  for (const auto& r : rep.members)
    if (r.has_C && std::find(ds.begin(), ds.end(), r.d) == ds.end()) ds.push_back(r.d);
  for (double d : ds) {
    std::vector<std::pair<double, const VibratedMemberResult*>> pts;
    for (const auto& r : rep.members)
      if (r.has_C && r.d == d) pts.push_back({r.S, &r});
    if (pts.size() < 2) continue;
    std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<double> S, Cs, Cse, Cn, Cne, Cw, Cwe;
    bool noise_known = true, windows = true;
    for (const auto& [sv, r] : pts) {
      windows = windows && r->has_C_window;
      Cw.push_back(r->C_window_star);
      Cwe.push_back(r->C_window_star_error);
      S.push_back(sv);
      Cs.push_back(r->C_star);
      Cse.push_back(r->C_star_error);
      noise_known = noise_known && r->C_noise > 0;
      Cn.push_back(r->C_noise > 0 ? r->C / r->C_noise : 0.0);
      Cne.push_back(r->C_noise > 0 ? r->C_error / r->C_noise : 0.0);
    }
    OnsetResult on;
    on.d = d;
    on.onset = analysis::critical_strength(S, Cs, Cse, 1.0);
    if (noise_known) on.above_noise = analysis::critical_strength(S, Cn, Cne, kOnsetNoiseMultiple);
    on.has_window = windows;
    if (windows) on.window = analysis::critical_strength(S, Cw, Cwe, 1.0);
    // w = sqrt(S g d) / A at this size's amplitude.
    const double A = pts.front().second->A_f, g = plan.reference.system.gravity;
    auto w_of = [&](const analysis::Onset& o, double& w, double& w_error) {
      if (!o.found) return;
      w = std::sqrt(o.S_star * g * d) / A;
      w_error = w * o.error / (2 * o.S_star);
    };
    w_of(on.onset, on.w_star, on.w_star_error);
    w_of(on.above_noise, on.w_above_noise, on.w_above_noise_error);
    w_of(on.window, on.w_window, on.w_window_error);
    rep.onsets.push_back(on);
  }
  write_report(plan.dir, rep, [&] {
    auto plots = write_lfo_scaling_plot(plan.dir, rep);
    if (!labels.empty()) {
      StudyPlot sp{plan.name, labels, z_grid->z_centres(), bed_top(*z_grid, z_mask), phi_cols, T_cols, {}};
      for (auto& p : write_study_plots(plan.dir, sp)) plots.push_back(std::move(p));
    }
    if (!ds.empty())
      for (auto& p : write_convection_plot(plan.dir, rep)) plots.push_back(std::move(p));
    return plots;
  });
  return rep;
}

std::string analyse_to_markdown(const Plan& plan) {
  return plan.vibrated() ? to_markdown(analyse_vibrated(plan)) : to_markdown(analyse(plan));
}

}  // namespace gw::studies
