#include "gw/studies/report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gw/common/atomic_file.hpp"
#include "gw/common/log.hpp"
#include "gw/common/provenance_report.hpp"
#include "gw/compare/plot.hpp"

namespace gw::studies {
namespace fs = std::filesystem;

namespace {

std::string json_num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "n/a"; }

/// "0.0312 ± 0.0021", or the value alone when it has no error.
std::string pm(double v, double e) { return std::isfinite(e) ? json_num(v) + " ± " + fmt::format("{:.2g}", e) : json_num(v); }

/// Where the errors of a report come from.
std::string error_source(std::size_t seeds, const char* single) {
  return seeds > 1 ? fmt::format("seed-to-seed standard errors of {} independent runs per system", seeds)
                   : std::string(single);
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json fit_json(const std::optional<analysis::PowerLawFit>& f) {
  if (!f) return nullptr;
  return {{"prefactor", jnum(f->prefactor)},
          {"exponent", jnum(f->exponent)},
          {"exponent_error", jnum(f->exponent_error)},
          {"prefactor_error", jnum(f->prefactor_error)},
          {"covariance", jnum(f->covariance)},  // cov(ln prefactor, exponent)
          {"points", f->points}};
}

nlohmann::json wfit_json(const std::optional<analysis::PowerLawFit>& f) {
  if (!f) return nullptr;
  auto j = fit_json(f);
  j["chi2_per_dof"] = jnum(f->chi2_per_dof);
  j["scaled_error"] = jnum(f->scaled_error);
  return j;
}

/// The errors of a thermal study's deviations.
std::string deviation_errors(std::size_t seeds) {
  return seeds > 1 ? "deviations' errors: the jackknife over the seeds"
                   : "deviations' errors: propagated to first order with the cells independent (a lower bound)";
}

const char* verdict(const Deviation& limit, double floor, bool linear) {
  if (!std::isfinite(limit.value)) return "n/a";
  if (!linear) return "not linear in d: no extrapolation";
  return is_closure_error(limit, floor) ? "closure error" : "within noise";
}

nlohmann::json deviation_json(const Deviation& d) { return {{"value", jnum(d.value)}, {"error", jnum(d.error)}}; }

nlohmann::json gaps_json(const StudyReport& r) {
  nlohmann::json j;
  j["extrapolation"] = "every cell's seed mean against d, a weighted straight line; its value at d = 0";
  j["verdict_rule"] = "closure error: the d -> 0 gap exceeds twice its error and twice the noise floor; else within "
                      "noise; none when chi2 of the cell lines exceeds its 99.9 % quantile";
  j["limit_continuum"] = "the reference's with the Dirichlet wall and no wall offset (both vanish with d)";
  j["packing_fraction_linear_in_d"] = r.phi_linear_in_d;
  j["temperature_linear_in_d"] = r.T_linear_in_d;
  j["packing_fraction_chi2_per_dof"] = jnum(r.phi_extrapolation_chi2_per_dof);
  j["temperature_chi2_per_dof"] = jnum(r.T_extrapolation_chi2_per_dof);
  j["closures"] = nlohmann::json::array();
  for (const auto& g : r.gaps) {
    nlohmann::json by_size = nlohmann::json::array();
    for (std::size_t k = 0; k < g.phi.size() && k < r.members.size(); ++k)
      by_size.push_back({{"d", r.members[k].d},
                         {"packing_fraction", deviation_json(g.phi[k])},
                         {"temperature", deviation_json(g.T[k])}});
    j["closures"].push_back(
        {{"closure", g.closure},
         {"by_size", by_size},
         {"limit",
          {{"packing_fraction", deviation_json(g.phi_limit)},
           {"packing_fraction_noise_floor", jnum(g.phi_floor)},
           {"packing_fraction_verdict", verdict(g.phi_limit, g.phi_floor, r.phi_linear_in_d)},
           {"temperature", deviation_json(g.T_limit)},
           {"temperature_noise_floor", jnum(g.T_floor)},
           {"temperature_verdict", verdict(g.T_limit, g.T_floor, r.T_linear_in_d)}}}});
  }
  return j;
}

/// The gaps' table: each closure's deviation at every size and at d -> 0, with the verdict.
void gaps_markdown(std::ostringstream& o, const StudyReport& r) {
  if (r.gaps.empty()) return;
  o << "\n## Closure error or finite number\n\nEach closure's deviation from the particles at every size (against "
       "that size's own continuum: its wall jump and offset scale with d) and from the particles' profiles "
       "extrapolated to d -> 0 (every cell's seed mean against d, a weighted straight line; its value at d = 0), "
       "against the d -> 0 continuum (Dirichlet wall, no offset). Noise floor: the deviation that the d -> 0 "
       "profile's errors alone give. Verdict: a **closure error** when the d -> 0 gap exceeds twice its error and "
       "twice the noise floor; else the gap at finite d is within noise of a finite-number effect; none when the "
       "cells are not linear in d (chi2 above its 99.9 % quantile). Remaining: the d -> 0 gap over the gap at the "
       "largest d.\n\n";
  o << "| closure | field |";
  for (const auto& m : r.members) o << fmt::format(" d = {:.6g} |", m.d);
  o << " d -> 0 | noise floor | remaining | verdict |\n|---|---|";
  for (std::size_t k = 0; k < r.members.size(); ++k) o << "---|";
  o << "---|---|---|---|\n";
  const auto largest = static_cast<std::size_t>(
      std::max_element(r.members.begin(), r.members.end(), [](const auto& a, const auto& b) { return a.d < b.d; }) -
      r.members.begin());
  for (const auto& g : r.gaps) {
    const std::tuple<const char*, const std::vector<Deviation>&, const Deviation&, double, bool> rows[] = {
        {"packing fraction", g.phi, g.phi_limit, g.phi_floor, r.phi_linear_in_d},
        {"k_B T / m", g.T, g.T_limit, g.T_floor, r.T_linear_in_d}};
    for (const auto& [field, by_size, limit, floor, linear] : rows) {
      o << fmt::format("| {} | {} |", g.closure, field);
      for (const auto& dev : by_size) o << " " << pm(dev.value, dev.error) << " |";
      const double remaining = largest < by_size.size() ? limit.value / by_size[largest].value
                                                        : std::numeric_limits<double>::quiet_NaN();
      // Not linear in d: the line's value at d = 0 (and what follows from it) in brackets, as no measurement.
      const auto shown = [linear](const std::string& v) { return linear ? v : "(" + v + ")"; };
      o << fmt::format(" {} | {} | {} | {} |\n", shown(pm(limit.value, limit.error)), json_num(floor),
                       std::isfinite(remaining) ? shown(fmt::format("{:.0f} %", 100 * remaining)) : std::string("n/a"),
                       verdict(limit, floor, linear));
    }
  }
  if (std::isfinite(r.phi_extrapolation_chi2_per_dof))
    o << fmt::format("\nThe cells' straight lines: chi2/dof = {} (packing fraction), {} (k_B T / m) over the bed; "
                     "much above 1, the profiles are not linear in d over these sizes and the d -> 0 values are "
                     "uncertain beyond their errors.\n",
                     json_num(r.phi_extrapolation_chi2_per_dof), json_num(r.T_extrapolation_chi2_per_dof));
}

template <class Report>
void write_report_files(const fs::path& dir, Report& rep, const MakePlots& make_plots) {
  write_text_atomically(dir / "report.json", to_json(rep));
  write_text_atomically(dir / "report.md", to_markdown(rep));
  if (!compare::plotting_available()) {
    log::warn("gnuplot with pngcairo/svg not found: plots skipped");
    return;
  }
  rep.plots = make_plots();
  write_text_atomically(dir / "report.json", to_json(rep));
  write_text_atomically(dir / "report.md", to_markdown(rep));
}

}  // namespace

bool is_closure_error(const Deviation& limit, double floor) {
  return std::isfinite(limit.value) && limit.value > 2.0 * limit.error && limit.value > 2.0 * floor;
}

void write_report(const fs::path& dir, StudyReport& rep, const MakePlots& make_plots) {
  write_report_files(dir, rep, make_plots);
}

void write_report(const fs::path& dir, VibratedReport& rep, const MakePlots& make_plots) {
  write_report_files(dir, rep, make_plots);
}

std::string to_json(const StudyReport& r) {
  nlohmann::json j;
  j["study"] = r.name;
  j["reference_case"] = r.reference_case;
  j["closure"] = r.closure;
  j["units"] = "reference units (d_ref, m_ref, g); deviations are relative L2 over the bed above the wall layer";
  j["members"] = nlohmann::json::array();
  for (const auto& m : r.members) {
    j["members"].push_back({{"d", m.d},
                            {"N", m.N},
                            {"r", m.r},
                            {"mass", m.mass},
                            {"seeds", m.seeds},
                            {"packing_fraction_vs_continuum", jnum(m.phi_vs_continuum)},
                            {"packing_fraction_vs_continuum_error", jnum(m.phi_vs_continuum_error)},
                            {"temperature_vs_continuum", jnum(m.T_vs_continuum)},
                            {"temperature_vs_continuum_error", jnum(m.T_vs_continuum_error)},
                            {"packing_fraction_vs_finest", jnum(m.phi_vs_finest)},
                            {"packing_fraction_vs_finest_error", jnum(m.phi_vs_finest_error)},
                            {"temperature_vs_finest", jnum(m.T_vs_finest)},
                            {"temperature_vs_finest_error", jnum(m.T_vs_finest_error)},
                            {"packing_fraction_relative_error", jnum(m.phi_error)},
                            {"total_dissipation", jnum(m.total_dissipation)},
                            {"total_dissipation_error", jnum(m.total_dissipation_error)},
                            {"total_dissipation_over_d", jnum(m.total_dissipation / m.d)},
                            {"total_temperature_per_mass", jnum(m.total_temperature)},
                            {"total_temperature_per_mass_error", jnum(m.total_temperature_error)},
                            {"events", m.events},
                            {"wall_seconds", m.wall_seconds},
                            {"tau_int_samples", m.tau_int},
                            {"blocks", m.blocks},
                            {"blocks_adequate", m.blocks_adequate},
                            {"stationary", m.stationarity_flags.empty()},
                            {"stationarity_flags", m.stationarity_flags}});
  }
  j["seeds"] = r.seeds;
  j["errors"] = error_source(r.seeds, "block errors of one run per system") + "; " + deviation_errors(r.seeds);
  j["convergence"] = {{"packing_fraction", wfit_json(r.phi_convergence)},
                      {"temperature", wfit_json(r.T_convergence)}};
  j["continuum_total_temperature_per_mass"] = jnum(r.continuum_total_temperature);
  j["gaps"] = gaps_json(r);
  j["plots"] = nlohmann::json::array();
  for (const auto& p : r.plots) j["plots"].push_back(p.filename().string());
  j["provenance"] = provenance_json(r.provenance);
  return j.dump(2) + "\n";
}

std::string to_markdown(const StudyReport& r) {
  std::ostringstream o;
  o << "# Scaling study " << r.name << "\n\nReference case: `" << r.reference_case << "`, continuum closure `"
    << r.closure << "`. Reference units (d_ref, m_ref, g). Deviations: relative L2 over the bed "
    << "(above the wall layer, packing >= min_packing), k_B T / m for the temperature. Errors: "
    << error_source(r.seeds, "the block errors of one run per system") << "; " << deviation_errors(r.seeds) << ".\n\n";
  const auto finest = std::min_element(r.members.begin(), r.members.end(),
                                       [](const auto& a, const auto& b) { return a.d < b.d; });
  if (finest != r.members.end())
    o << fmt::format("**At the finest size, d = {:.6g} (N = {}): the particles deviate from the continuum by {} in "
                     "the packing fraction and {} in the temperature (relative L2).**\n\n",
                     finest->d, finest->N, pm(finest->phi_vs_continuum, finest->phi_vs_continuum_error),
                     pm(finest->T_vs_continuum, finest->T_vs_continuum_error));
  o << "| d | N | r | seeds | phi vs continuum | T/m vs continuum | phi vs finest | T/m vs finest | phi s.e. (rel.) | "
       "I_d / d | k_B T_t / m | events | wall s |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : r.members) {
    const bool is_finest = &m == &*finest;
    o << fmt::format("| {:.6g} | {} | {:.6g} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1f} |\n", m.d, m.N,
                     m.r, m.seeds, pm(m.phi_vs_continuum, m.phi_vs_continuum_error),
                     pm(m.T_vs_continuum, m.T_vs_continuum_error),
                     is_finest ? std::string("(finest)") : pm(m.phi_vs_finest, m.phi_vs_finest_error),
                     is_finest ? std::string("(finest)") : pm(m.T_vs_finest, m.T_vs_finest_error), json_num(m.phi_error),
                     pm(m.total_dissipation / m.d, m.total_dissipation_error / m.d),
                     pm(m.total_temperature, m.total_temperature_error), m.events, m.wall_seconds);
  }
  o << fmt::format("\nContinuum k_B T_t / m = {}.\n", json_num(r.continuum_total_temperature));
  o << "\n| d | tau_int (samples) | blocks | blocks >= 10 tau_int | stationary |\n|---|---|---|---|---|\n";
  for (const auto& m : r.members)
    o << fmt::format("| {:.6g} | {:.3g} | {} | {} | {} |\n", m.d, m.tau_int, m.blocks, m.blocks_adequate ? "yes" : "**no**",
                     m.stationarity_flags.empty() ? "yes" : fmt::format("**no** ({} of its tests)", m.stationarity_flags.size()));
  for (const auto& m : r.members)
    for (const auto& f : m.stationarity_flags) o << "- **not stationary**: " << f << "\n";
  auto fit_line = [&](const char* what, const std::optional<analysis::PowerLawFit>& f) {
    if (!f) return;
    o << fmt::format("\nConvergence of {} to the continuum: deviation = {} d^({} ± {}) ({} fit of {} sizes{}).\n",
                     what, json_num(f->prefactor), json_num(f->exponent),
                     json_num(f->weighted ? f->scaled_error : f->exponent_error), f->weighted ? "weighted" : "unweighted",
                     f->points,
                     f->weighted ? fmt::format(", chi2/dof = {}; error scaled by sqrt(max(1, chi2/dof))",
                                               json_num(f->chi2_per_dof))
                                 : std::string(", the deviations have no errors"));
    // A negative exponent is no convergence: say so rather than let the word stand.
    if (f->exponent < 0)
      o << fmt::format("The exponent is negative: the deviation of {} grows as d shrinks, so the particles do not "
                       "approach the continuum over these sizes.\n",
                       what);
  };
  fit_line("the packing fraction", r.phi_convergence);
  fit_line("k_B T / m", r.T_convergence);
  gaps_markdown(o, r);
  if (!r.plots.empty()) o << "\n![profiles](profiles.png)\n\n![totals vs d](totals.png)\n";
  o << "\n" << provenance_markdown(r.provenance, "base seed", "Reference case (resolved)");
  return o.str();
}

std::string to_json(const VibratedReport& r) {
  nlohmann::json j;
  j["study"] = r.name;
  j["reference_case"] = r.reference_case;
  j["container"] = r.container;
  j["units"] = "reference units (d_ref, m_ref, g): a0 [d_ref], w0 [sqrt(g/d_ref)], C [sqrt(g d_ref)]";
  j["definitions"] = {
      {"a0", "std(z_cm) after the transient within each block, averaged over the blocks; error: block standard "
             "error (docs/scaling.md)"},
      {"I0", "LFO intensity (P(w0) - P_low) / P_low, P_low the spectrum's low-frequency level (thesis sec. 2.2); "
             "0 when the peak does not rise above that level"},
      {"w0", "peak of the Welch spectrum of z_cm below the drive frequency; error: block standard error"},
      {"C", "eq. (5.39) of the time-averaged x-z map v_z, rows with packing >= min_packing in every cell"},
      {"C_star", "C / (A_f w_f): the convection intensity against the shaking velocity"},
      {"S_star", "first upward crossing of C* = 1 (C = A w, thesis ch. 4) by the linear interpolation of C*(S); "
                 "error: the bracketing points' errors and the grid bracket / sqrt(12) in quadrature"},
      {"w_star", "drive frequency at S*: sqrt(S* g d) / A_f"},
      {"C_noise", "the C of the cells' errors alone, a map without rolls: the largest over the rows of e_n times the "
                  "row's rms cell error, e_n the expected maximum of n standard normals"},
      {"above_noise", "the same crossing for C / C_noise and the threshold kOnsetNoiseMultiple (C above that many "
                      "noise floors): an onset that a long average, whose C stays below A w, still has"},
      {"roll", "the rolls' amplitude: the largest |b_m| over the rows used for C and the wall modes m = 1 .. 4, b_m = "
               "(2/n) sum_x v_z cos(pi m x / l_x); error: its standard error; roll_noise: the expected largest |b_m| "
               "of a row from the cells' errors alone. It sums whole rows, so its noise is far below C's; a long "
               "average also resolves small steady flows without rolls (the walls'), so compare it with A w"},
      {"C_window", "with check.convection_window: C of the x-z v_z map of each window of that length (every sample, "
                   "particles binned by centre), averaged over the windows; error: block standard error over the "
                   "windows' series. A window of a few periods keeps the cells' velocity noise in C"},
      {"window", "the crossing of C_window* = C_window / (A_f w_f) = 1, as S_star"}};
  j["min_packing"] = r.min_packing;
  j["seeds"] = r.seeds;
  j["errors"] = error_source(r.seeds, "block standard errors of one run per system");
  j["members"] = nlohmann::json::array();
  for (const auto& m : r.members) {
    nlohmann::json e = {{"label", m.label},
                        {"seeds", m.seeds},
                        {"d", m.d},
                        {"S", m.S},
                        {"N", m.N},
                        {"r", m.r},
                        {"mass", m.mass},
                        {"A_f", m.A_f},
                        {"w_f", m.w_f},
                        {"a0", jnum(m.a0)},
                        {"a0_error", jnum(m.a0_error)},
                        {"a0_block_error", jnum(m.a0_block_error)},
                        {"w0", jnum(m.w0)},
                        {"w0_error", jnum(m.w0_error)},
                        {"w0_seeds", m.w0_seeds},
                        {"I0", jnum(m.I0)},
                        {"w0_resolved", m.w0_resolved},
                        {"w0_not_measured", m.w0_not_measured.empty() ? nlohmann::json(nullptr)
                                                                      : nlohmann::json(m.w0_not_measured)},
                        {"a0_whole", jnum(m.a0_whole)},
                        {"drift_z", jnum(m.drift_z)},
                        {"drifting_seeds", m.drifting},
                        {"stationary", m.stationary},
                        {"events", m.events},
                        {"cpu_seconds", m.cpu_seconds},
                        {"events_per_cpu_second", m.events_per_cpu_second},
                        {"periods_per_cpu_second", m.periods_per_cpu_second}};
    if (m.has_C) {
      e["C"] = jnum(m.C);
      e["C_error"] = jnum(m.C_error);
      e["C_row_z"] = m.C_z;
      e["C_star"] = jnum(m.C_star);
      e["C_star_error"] = jnum(m.C_star_error);
      e["C_noise"] = jnum(m.C_noise);
      e["roll"] = jnum(m.roll);
      e["roll_error"] = jnum(m.roll_error);
      e["roll_noise"] = jnum(m.roll_noise);
      e["roll_row_z"] = m.roll_z;
      e["roll_mode"] = m.roll_mode;
      if (m.has_C_window) {
        e["C_window_length"] = m.C_window_length;
        e["C_window"] = jnum(m.C_window);
        e["C_window_error"] = jnum(m.C_window_error);
        e["C_window_star"] = jnum(m.C_window_star);
        e["C_window_star_error"] = jnum(m.C_window_star_error);
      }
    } else {
      e["total_temperature_per_mass"] = jnum(m.total_temperature);
      e["total_temperature_per_mass_error"] = jnum(m.total_temperature_error);
    }
    j["members"].push_back(e);
  }
  j["fits"] = {{"a0", wfit_json(r.a0_fit)}, {"w0", wfit_json(r.w0_fit)}};
  j["onsets"] = nlohmann::json::array();
  auto crossing = [](const analysis::Onset& on, double w, double w_error, const char* threshold_name,
                     double threshold) {
    return nlohmann::json{{"found", on.found},
                          {"S", jnum(on.S_star)},
                          {"S_error", jnum(on.error)},
                          {"S_bracket", {jnum(on.S_lo), jnum(on.S_hi)}},
                          {"w", jnum(w)},
                          {"w_error", jnum(w_error)},
                          {threshold_name, threshold}};
  };
  for (const auto& o : r.onsets) {
    j["onsets"].push_back({{"d", o.d},
                           {"found", o.onset.found},
                           {"S_star", jnum(o.onset.S_star)},
                           {"S_star_error", jnum(o.onset.error)},
                           {"S_star_statistical_error", jnum(o.onset.statistical_error)},
                           {"S_star_grid_error", jnum(o.onset.grid_error)},
                           {"S_bracket", {jnum(o.onset.S_lo), jnum(o.onset.S_hi)}},
                           {"w_star", jnum(o.w_star)},
                           {"w_star_error", jnum(o.w_star_error)},
                           {"threshold_C_star", jnum(o.onset.threshold)},
                           {"above_noise", crossing(o.above_noise, o.w_above_noise, o.w_above_noise_error,
                                                    "threshold_C_over_noise", kOnsetNoiseMultiple)}});
    if (o.has_window)
      j["onsets"].back()["window"] = crossing(o.window, o.w_window, o.w_window_error, "threshold_C_star", 1.0);
  }
  j["plots"] = nlohmann::json::array();
  for (const auto& p : r.plots) j["plots"].push_back(p.filename().string());
  j["provenance"] = provenance_json(r.provenance);
  return j.dump(2) + "\n";
}

std::string to_markdown(const VibratedReport& r) {
  std::ostringstream o;
  o << "# Vibrated scaling study " << r.name << "\n\nReference case: `" << r.reference_case << "`, container `"
    << r.container << "`. Reference units (d_ref, m_ref, g). a0 = std(z_cm) within blocks of the series, averaged "
    << "(a settling bed's drift of the mean does not enter it), w0 = LFO spectral peak, both with block standard "
    << "errors; I0 = (P(w0) - P_low) / P_low with P_low the spectrum's low-frequency level (thesis sec. 2.2): 0 "
    << "when the peak does not rise above that level, as when it sits on the lowest bins; C = eq. (5.39) of the time-averaged x-z "
    << "v_z map (rows with packing >= " << r.min_packing << "). Definitions: docs/scaling.md, \"Vibrated studies\". "
    << "\"(edge)\": the spectral peak sits on the edge of the search range (run too short to resolve the LFO; w0 is "
    << "not measured and enters neither fit nor plot). \"(drift)\": the two halves of the z_cm series differ in "
    << "their mean by more than 3 standard errors (the bed was still settling). Errors: "
    << error_source(r.seeds, "block standard errors of one run per system")
    << (r.seeds > 1 ? "; \"a0 block s.e.\" is what the seeds' own block errors give for their mean, for comparison; "
                      "\"(edge k)\" / \"(drift k)\": k of the seeds"
                    : "")
    << ".\n\n";
  o << "| member | seeds | d | S | N | r | w_f | a0 | a0 block s.e. | w0 | I0 | C | k_B T_t / m | events | CPU s | "
       "events / CPU s | periods / CPU s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : r.members) {
    const auto of_seeds = [&](const char* what, std::size_t k) {
      if (k == 0) return std::string();
      return r.seeds > 1 ? fmt::format(" ({} {})", what, k) : fmt::format(" ({})", what);
    };
    o << fmt::format("| {} | {} | {:.6g} | {:.6g} | {} | {:.6g} | {:.6g} | {}{} | {} | {}{} | {} | {} | {} | {} | "
                     "{:.1f} | {:.3g} | {:.3g} |\n",
                     m.label, m.seeds, m.d, m.S, m.N, m.r, m.w_f, pm(m.a0, m.a0_error), of_seeds("drift", m.drifting),
                     json_num(m.a0_block_error),
                     m.w0_unmeasured == m.seeds ? std::string("not measured") : pm(m.w0, m.w0_error),
                     of_seeds("edge", m.seeds - m.w0_seeds - m.w0_unmeasured) +
                         (m.w0_unmeasured > 0 && m.w0_unmeasured < m.seeds ? of_seeds("not measured", m.w0_unmeasured) : ""),
                     json_num(m.I0),
                     m.has_C ? pm(m.C, m.C_error) + fmt::format(" (C* {:.3g}); rolls ", m.C_star) +
                                   pm(m.roll, m.roll_error) +
                                   fmt::format(" (m = {}, {:.3g} noise floors)", m.roll_mode,
                                               m.roll_noise > 0 ? m.roll / m.roll_noise : 0.0) +
                                   (m.has_C_window ? fmt::format("; window {:.3g}: {} (C* {:.3g})", m.C_window_length,
                                                                 pm(m.C_window, m.C_window_error), m.C_window_star)
                                                   : std::string())
                             : std::string("-"),
                     m.has_C ? std::string("-") : pm(m.total_temperature, m.total_temperature_error), m.events, m.cpu_seconds,
                     m.events_per_cpu_second, m.periods_per_cpu_second);
  }
  for (const auto& m : r.members)
    if (!m.w0_not_measured.empty()) o << "\n- w0 not measured: " << m.w0_not_measured << "\n";
  auto fit_line = [&](const char* what, const std::optional<analysis::PowerLawFit>& f) {
    if (!f) return;
    o << fmt::format("\n{} = {} d^({} ± {}) (weighted fit of {} sizes, chi2/dof = {}; error scaled by "
                     "sqrt(max(1, chi2/dof)): ± {}).\n",
                     what, json_num(f->prefactor), json_num(f->exponent), json_num(f->exponent_error), f->points,
                     json_num(f->chi2_per_dof), json_num(f->scaled_error));
  };
  fit_line("a0", r.a0_fit);
  fit_line("w0", r.w0_fit);
  if (!r.onsets.empty()) {
    o << fmt::format(
        "\nOnset of convection, interpolated in the grid bracket (errors: the bracketing points' errors and the "
        "bracket / sqrt(12)): S* where C* = C / (A w) crosses 1 (<C>_t = A w, thesis ch. 4), and S where C rises "
        "above {:g} times its noise floor C_noise (the C of the cells' errors alone; a long average can hold "
        "rolls whose C stays below A w).\n\n"
        "| d | S* (C* = 1) | bracket | w* = sqrt(S* g d) / A | S (C = {:g} C_noise) | bracket | w |\n"
        "|---|---|---|---|---|---|---|\n",
        kOnsetNoiseMultiple, kOnsetNoiseMultiple);
    auto cells = [&](const analysis::Onset& on, double w, double w_error, const char* none) {
      return on.found ? fmt::format("{} (stat. {:.2g}, grid {:.2g}) | [{:.6g}, {:.6g}] | {}", pm(on.S_star, on.error),
                                    on.statistical_error, on.grid_error, on.S_lo, on.S_hi, pm(w, w_error))
                      : fmt::format("{} | - | -", none);
    };
    for (const auto& on : r.onsets)
      o << fmt::format("| {:.6g} | {} | {} |\n", on.d,
                       cells(on.onset, on.w_star, on.w_star_error, "C* stays below 1 (no onset on this grid)"),
                       cells(on.above_noise, on.w_above_noise, on.w_above_noise_error, "not on this grid"));
    const auto windowed = std::find_if(r.members.begin(), r.members.end(), [](const auto& m) { return m.has_C_window; });
    if (std::any_of(r.onsets.begin(), r.onsets.end(), [](const auto& on) { return on.has_window; })) {
      o << fmt::format("\nWith C averaged over windows of {:.3g} time units (check.convection_window; a short window "
                       "keeps the cells' velocity noise in C): S where the windows' C* crosses 1.\n\n"
                       "| d | S (C_window* = 1) | bracket | w |\n|---|---|---|---|\n",
                       windowed->C_window_length);
      for (const auto& on : r.onsets)
        if (on.has_window)
          o << fmt::format("| {:.6g} | {} |\n", on.d,
                           cells(on.window, on.w_window, on.w_window_error, "C_window* does not cross 1 on this grid"));
    }
  }
  for (const auto& p : r.plots)
    if (p.extension() == ".png") o << "\n![" << p.stem().string() << "](" << p.filename().string() << ")\n";
  o << "\n" << provenance_markdown(r.provenance, "base seed", "Reference case (resolved)");
  return o.str();
}

}  // namespace gw::studies
