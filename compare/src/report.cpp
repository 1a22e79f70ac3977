#include "gw/compare/report.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include <fmt/format.h>

#include "gw/common/error.hpp"

namespace gw::compare {

namespace names = fields::names;

const std::vector<std::string>& compared_fields() {
  static const std::vector<std::string> f = {names::packing_fraction, names::temperature, names::nT,
                                             names::mach_number};
  return f;
}

Metric metric_for(const std::string& field) {
  return field == names::mach_number ? Metric::max_abs : Metric::relative_l2;
}

double metric_value(const Deviation& d, Metric m) {
  return m == Metric::max_abs ? d.max_abs : d.relative_l2;
}

std::string to_string(Metric m) { return m == Metric::max_abs ? "max_abs" : "relative_l2"; }

bool Report::has_tolerances() const {
  for (const auto& c : closures)
    if (!c.checks.empty()) return true;
  return false;
}

bool Report::passed() const { return failures().empty(); }

std::string Report::check_result() const {
  if (!has_tolerances()) return "no tolerances";
  return passed() ? "pass" : "fail";
}

std::vector<CheckResult> Report::failures() const {
  std::vector<CheckResult> out;
  for (const auto& c : closures)
    for (const auto& ck : c.checks)
      if (!ck.pass) out.push_back(ck);
  return out;
}

ClosureComparison compare_closure(const fields::FieldSet& particles, const fields::FieldSet& continuum,
                                  const std::string& closure, const RegionRule& rule,
                                  const Tolerances& tol) {
  if (particles.grid.z_edges != continuum.grid.z_edges || particles.grid.x_edges != continuum.grid.x_edges) {
    throw Error("compare: particle and continuum fields for closure '" + closure +
                "' are not on the same grid");
  }
  const RegionMask mask = classify(particles.grid, particles.at(names::packing_fraction).value, rule);
  ClosureComparison cc;
  cc.closure = closure;
  for (const auto& name : compared_fields()) {
    const auto* a = particles.find(name);
    const auto* b = continuum.find(name);
    if (!a || !b) continue;  // e.g. a closure without a sound speed; reported as absent
    for (Region reg : {Region::dense, Region::dilute, Region::bed}) {
      cc.deviations[name][reg] = deviation(*a, *b, mask, reg, 1e-12);
    }
  }
  for (const auto& [field, t] : tol) {
    for (auto [reg, bound] : {std::pair{Region::dense, t.dense}, std::pair{Region::dilute, t.dilute}}) {
      if (!bound) continue;
      CheckResult ck;
      ck.closure = closure;
      ck.field = field;
      ck.region = reg;
      ck.metric = metric_for(field);
      ck.tolerance = *bound;
      auto fit = cc.deviations.find(field);
      if (fit == cc.deviations.end()) {
        // A tolerance on a field one side does not provide is a failed check, not a silent pass.
        ck.value = INFINITY;
        ck.pass = false;
      } else {
        const Deviation& d = fit->second.at(reg);
        ck.value = metric_value(d, ck.metric);
        ck.sigma = d.rms_sigma;
        // An empty region (e.g. no dense layer at all) cannot satisfy a tolerance on it.
        ck.pass = d.cells > 0 && ck.value <= ck.tolerance;
        if (d.cells == 0) ck.value = INFINITY;
      }
      cc.checks.push_back(ck);
    }
  }
  return cc;
}

namespace {

nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json to_json(const Deviation& d) {
  return {{"cells", d.cells},           {"relative_l2", json_number(d.relative_l2)},
          {"max_relative", json_number(d.max_relative)}, {"max_abs", json_number(d.max_abs)},
          {"rms_sigma", json_number(d.rms_sigma)},       {"max_sigma", json_number(d.max_sigma)},
          {"has_errors", d.has_errors}};
}

nlohmann::json to_json(const CheckResult& c) {
  return {{"closure", c.closure},  {"field", c.field},
          {"region", to_string(c.region)}, {"metric", to_string(c.metric)},
          {"value", json_number(c.value)}, {"tolerance", c.tolerance},
          {"sigma", json_number(c.sigma)}, {"pass", c.pass}};
}

std::string fmt_num(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : "n/a"; }

/// A deviation measure of a region, or "-" when the region has no cells: an empty region has no
/// deviation, and printing its zero-initialised measures would read as perfect agreement.
std::string fmt_region(const Deviation& d, double v) { return d.cells == 0 ? "-" : fmt_num(v); }

}  // namespace

std::string to_json(const Report& r) {
  nlohmann::json j;
  j["case"] = r.case_name;
  j["provenance"] = {{"source", r.provenance.source},       {"program", r.provenance.program},
                     {"version", r.provenance.version},     {"git_commit", r.provenance.git_commit},
                     {"created", r.provenance.created},     {"seed", r.provenance.seed},
                     {"command_line", r.provenance.command_line}, {"case_toml", r.provenance.case_toml}};
  j["particle_file"] = r.particle_file;
  j["run"] = {{"equilibration", r.run.equilibration}, {"duration", r.run.duration},
              {"events", r.run.events},               {"wall_seconds", r.run.wall_seconds},
              {"samples", r.run.samples},             {"numerical_repairs", r.run.numerical_repairs}};
  j["regions"] = {{"wall_layer", r.regions.wall_layer},
                  {"dense_threshold", r.regions.dense_threshold},
                  {"min_packing", r.regions.min_packing}};
  j["closures"] = nlohmann::json::array();
  for (const auto& c : r.closures) {
    nlohmann::json jc;
    jc["closure"] = c.closure;
    jc["continuum_file"] = c.continuum_file;
    for (const auto& [field, regs] : c.deviations)
      for (const auto& [reg, d] : regs) jc["deviations"][field][to_string(reg)] = to_json(d);
    jc["checks"] = nlohmann::json::array();
    for (const auto& ck : c.checks) jc["checks"].push_back(to_json(ck));
    j["closures"].push_back(jc);
  }
  j["checked"] = r.checked;
  if (r.checked) {
    j["result"] = r.check_result();
    j["check_basis"] = std::string(config::to_string(r.basis));
    if (r.has_tolerances()) {  // no verdict without tolerances
      j["passed"] = r.passed();
      j["pass_means"] = pass_meaning(r);
    }
  }
  return j.dump(2) + "\n";
}

std::string to_markdown(const Report& r) {
  std::ostringstream o;
  o << "# Agreement report: " << r.case_name << "\n\n";
  o << fmt::format("Particles: {} simulated time units after {} of equilibration, {} events in {:.1f} s, "
                   "{} samples, {} numerical repairs.\n\n",
                   r.run.duration, r.run.equilibration, r.run.events, r.run.wall_seconds, r.run.samples,
                   r.run.numerical_repairs);
  o << "Numerical repairs are events the engine re-derived from the particles' current states and "
       "found inconsistent with their schedule by round-off: a pair met slightly overlapped (beyond 1e-10 "
       "of the contact distance) or not approaching, a wall event with the particle moving away, an "
       "outgoing wall speed of zero raised to 1e-12. Each is fixed and counted (docs/particles.md, "
       "\"Numerical repairs\"); well below one per million events they do not affect the fields.\n\n";
  o << fmt::format("Regions: cells above z = {} d; dense where the particle packing fraction >= {}, dilute "
                   "below it down to {}.\n\n",
                   r.regions.wall_layer, r.regions.dense_threshold, r.regions.min_packing);
  o << "Deviation of the particles from the continuum. `rel L2` = ||p - c|| / ||c||; `max |p-c|`; "
       "`rms sigma` = root-mean-square deviation in standard errors of the particle field (about 1 "
       "when the gap is sampling noise, much larger when it is model error).\n\n";
  if (r.checked) {
    if (!r.has_tolerances()) {
      o << "**Check: no tolerances.** The case declares no `[check.<field>]` tolerances, so nothing was "
           "checked.\n\n";
    } else if (r.passed()) {
      o << "**Check: PASS.** " << pass_meaning(r) << "\n\n";
    } else {
      o << "**Check: FAIL:** " << r.failures().size() << " check(s) outside their tolerances (marked below).\n\n";
    }
  }
  for (const auto& c : r.closures) {
    o << "## Closure `" << c.closure << "`\n\n";
    o << "| field | region | cells | rel L2 | max rel | max abs | rms sigma | max sigma |\n";
    o << "|---|---|---|---|---|---|---|---|\n";
    for (const auto& field : compared_fields()) {
      auto it = c.deviations.find(field);
      if (it == c.deviations.end()) continue;
      for (Region reg : {Region::dense, Region::dilute, Region::bed}) {
        const Deviation& d = it->second.at(reg);
        o << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", field, to_string(reg), d.cells,
                         fmt_region(d, d.relative_l2), fmt_region(d, d.max_relative), fmt_region(d, d.max_abs),
                         fmt_region(d, d.rms_sigma), fmt_region(d, d.max_sigma));
      }
    }
    if (!c.checks.empty()) {
      o << "\n| check | region | metric | value | tolerance | rms sigma | result |\n|---|---|---|---|---|---|---|\n";
      for (const auto& ck : c.checks)
        o << fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", ck.field, to_string(ck.region),
                         to_string(ck.metric), fmt_num(ck.value), fmt_num(ck.tolerance), fmt_num(ck.sigma),
                         ck.pass ? "pass" : "**FAIL**");
    }
    o << "\n";
  }
  o << "## Provenance\n\n";
  o << fmt::format("- program: {} {} (commit {})\n- created: {}\n- seed: {}\n- command: `{}`\n\n",
                   r.provenance.program, r.provenance.version, r.provenance.git_commit, r.provenance.created,
                   r.provenance.seed, r.provenance.command_line);
  o << "Resolved case:\n\n```toml\n" << r.provenance.case_toml << "\n```\n";
  return o.str();
}

std::string terminal_table(const Report& r) {
  std::ostringstream o;
  for (const auto& c : r.closures) {
    o << fmt::format("closure {}:\n  {:<17} {:>13} {:>13} {:>13} {:>13}\n", c.closure, "field",
                     "dense relL2", "dense sigma", "dilute relL2", "dilute sigma");
    for (const auto& field : compared_fields()) {
      auto it = c.deviations.find(field);
      if (it == c.deviations.end()) continue;
      const auto& dn = it->second.at(Region::dense);
      const auto& dl = it->second.at(Region::dilute);
      if (metric_for(field) == Metric::max_abs) {
        o << fmt::format("  {:<17} {:>13} {:>13} {:>13} {:>13}   (max |M|)\n", field, fmt_region(dn, dn.max_abs),
                         fmt_region(dn, dn.rms_sigma), fmt_region(dl, dl.max_abs), fmt_region(dl, dl.rms_sigma));
      } else {
        o << fmt::format("  {:<17} {:>13} {:>13} {:>13} {:>13}\n", field, fmt_region(dn, dn.relative_l2),
                         fmt_region(dn, dn.rms_sigma), fmt_region(dl, dl.relative_l2), fmt_region(dl, dl.rms_sigma));
      }
    }
  }
  if (r.checked && !r.has_tolerances()) {
    o << "check: no tolerances (the case declares no [check.<field>] tolerances; nothing was checked)\n";
  } else if (r.checked) {
    o << (r.passed() ? "check: PASS\n  " + pass_meaning(r) + "\n" : "check: FAIL\n" + failure_summary(r));
  }
  return o.str();
}

std::string check_verdict(const Report& r) {
  if (!r.has_tolerances()) return "no tolerances";
  if (!r.passed()) return "FAIL";
  return r.basis == config::CheckBasis::agreement ? "PASS (agreement)" : "PASS (within today's measured gap)";
}

std::string pass_meaning(const Report& r) {
  double sigma = -1.0;
  for (const auto& c : r.closures)
    for (const auto& ck : c.checks)
      if (std::isfinite(ck.sigma)) sigma = std::max(sigma, ck.sigma);
  // The tolerances of a case are set one of two ways (its [check] basis, from docs/agreement.md);
  // a pass claims only what they were set for.
  if (r.basis == config::CheckBasis::agreement) {
    std::string s = "PASS means the particles and the continuum agree: every deviation is within a tolerance set "
                    "for agreement";
    if (sigma >= 0) s += fmt::format(" (largest rms deviation {} standard errors; about 1 is sampling noise)", fmt_num(sigma));
    return s + ".";
  }
  std::string s = "PASS means every deviation is within today's measured gap plus a margin: a regression guard "
                  "that fails if the gap widens, not agreement";
  if (sigma >= 0) s += fmt::format(" (the particles and the continuum differ by up to {} standard errors rms)", fmt_num(sigma));
  return s + ".";
}

std::string failure_summary(const Report& r) {
  std::string out;
  for (const auto& f : r.failures())
    out += fmt::format("  {} [{}] {} {}: {} = {} > tolerance {} ({} standard errors rms)\n", r.case_name,
                       f.closure, f.field, to_string(f.region), to_string(f.metric), fmt_num(f.value),
                       fmt_num(f.tolerance), fmt_num(f.sigma));
  return out;
}

}  // namespace gw::compare
