#pragma once
// The agreement report: per closure set, per field and region, how far the particle fields are
// from the continuum solution, in absolute terms and in standard errors; and the automated check
// against the case's tolerances.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gw/common/provenance.hpp"
#include "gw/compare/a_priori.hpp"
#include "gw/compare/ablation.hpp"
#include "gw/compare/deviation.hpp"
#include "gw/compare/error_check.hpp"
#include "gw/compare/phase.hpp"
#include "gw/compare/stationarity.hpp"
#include "gw/config/case.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::compare {

/// Fields the report compares, in report order.
const std::vector<std::string>& compared_fields();
/// Fields whose stationarity over the averaging window the report tests.
const std::vector<std::string>& stationarity_fields();

/// The quantity a tolerance bounds: relative L2 for fields with a non-vanishing reference, the
/// maximum absolute value for the Mach number (the steady continuum state is static, M = 0).
enum class Metric { relative_l2, max_abs };
Metric metric_for(const std::string& field);
double metric_value(const Deviation& d, Metric m);
std::string to_string(Metric m);

struct Tolerance {
  std::optional<double> dense, dilute;
};
using Tolerances = std::map<std::string, Tolerance>;  // by field name

struct CheckResult {
  std::string closure, field;
  Region region = Region::bed;
  Metric metric = Metric::relative_l2;
  double value = 0, tolerance = 0;
  double sigma = 0;  // rms deviation in standard errors over the region
  bool pass = false;
};

struct ClosureComparison {
  std::string closure;
  std::string continuum_file;
  std::map<std::string, std::map<Region, Deviation>> deviations;  // field -> region -> deviation
  std::vector<CheckResult> checks;
  std::optional<APriori> a_priori;  // the closure tested on the particle fields (a_priori.hpp)
};

struct RunSummary {
  double equilibration = 0, duration = 0;  // simulated time
  std::uint64_t events = 0;
  double wall_seconds = 0;
  std::size_t samples = 0;
  std::uint64_t numerical_repairs = 0;
  std::size_t runs = 1;  // independent runs merged (compare --runs R); events and wall time are their sums
};

struct Report {
  std::string case_name;
  Provenance provenance;
  std::string particle_file;
  RunSummary run;
  RegionRule regions;
  std::vector<ClosureComparison> closures;
  std::optional<Stationarity> stationarity;  // the particles' averaging window (absent: < 4 blocks)
  std::optional<Ablation> ablation;          // with two or more closure sets (ablation.hpp)
  std::vector<ErrorCheck> error_checks;      // ensembles of 3 or more runs (error_check.hpp)
  std::optional<PhaseResolved> phase;        // coarsegrain.phase_bins > 0 (phase.hpp)
  /// Every bed-region error check is consistent (true without checks).
  bool errors_consistent() const;
  bool checked = false;  // tolerances were evaluated
  config::CheckBasis basis = config::CheckBasis::measured_gap;  // what the case's tolerances stand for

  /// The case declares at least one tolerance (a check without any proves nothing).
  bool has_tolerances() const;
  /// No evaluated tolerance was exceeded (also true when there were none: see has_tolerances).
  bool passed() const;
  /// "pass", "fail" or "no tolerances".
  std::string check_result() const;
  std::vector<CheckResult> failures() const;
};

/// Compares `particles` with one continuum field set on the same grid and evaluates `tol`.
ClosureComparison compare_closure(const fields::FieldSet& particles, const fields::FieldSet& continuum,
                                  const std::string& closure, const RegionRule& rule,
                                  const Tolerances& tol);

std::string to_json(const Report& r);
std::string to_markdown(const Report& r);
/// Short table for the terminal.
std::string terminal_table(const Report& r);
/// "PASS (within today's measured gap)", "PASS (agreement)", "FAIL" or "no tolerances": the
/// verdict with what a pass means for this case.
std::string check_verdict(const Report& r);
/// One sentence saying what a PASS means for this case: within today's measured gap (a
/// regression guard) or agreement, with the largest rms deviation in standard errors.
std::string pass_meaning(const Report& r);
/// Lines describing each failed check (field, region, value, tolerance, sigma).
std::string failure_summary(const Report& r);

}  // namespace gw::compare
