#include "gw/studies/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/compare/setup.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/steady.hpp"

namespace gw::studies {
namespace fs = std::filesystem;
namespace sc = scaling;

namespace {

[[noreturn]] void refuse(const config::Case& c, const std::string& key, std::string_view value,
                         const std::string& why) {
  throw InputError(fmt::format("case '{}': key '{}' = \"{}\": {}", c.info.name, key, value, why));
}

std::string label_of(double d) { return fmt::format("d-{:.6g}", d); }

}  // namespace

// ---- Case <-> scaling::System --------------------------------------------------------------

namespace {

void require_constant_open(const config::Case& c) {
  if (c.system.top != config::Top::open) {
    refuse(c, "system.top", config::to_string(c.system.top), "a scaling study needs an open top");
  }
  if (c.collision.normal.name != "constant") {
    refuse(c, "collision.normal", c.collision.normal.name, "the scaling laws are implemented for constant restitution only");
  }
  if (c.collision.tangential.name != "smooth") {
    refuse(c, "collision.tangential", c.collision.tangential.name, "the scaling laws are implemented for smooth particles only");
  }
}

sc::System common_system(const config::Case& c) {
  sc::System s;
  s.dimension = c.system.dimension;
  s.d = c.system.diameter;
  s.N = c.system.n_particles;
  s.lx = c.system.lateral_size.at(0);
  s.ly = c.system.dimension == 3 ? c.system.lateral_size.at(1) : 0.0;
  s.r = c.collision.restitution;
  s.v_min = c.collision.v_min;
  s.N_exact = static_cast<double>(s.N);
  return s;
}

/// A vibrated box of thesis sec. 5.4: smooth particles, walls that do not dissipate (unless every
/// member keeps the reference's size, where no scaling law applies).
sc::System vibrated_system_of(const config::Case& c, sc::Container container, bool reference_size_only) {
  for (std::size_t a = 0; a < c.system.lateral_boundary.size() && !reference_size_only; ++a) {
    if (c.system.lateral_boundary[a] == "dissipative") {
      refuse(c, "system.lateral_boundary", c.system.lateral_boundary[a],
             "the scaling laws of a vibrated box assume side walls that do not dissipate (thesis sec. 5.4): "
             "use \"elastic\" or \"periodic\", or study the reference's size only (--d 1)");
    }
  }
  if (c.collision.wall_restitution_floor != 1.0 && !reference_size_only) {
    refuse(c, "collision.wall_restitution_floor", fmt::format("{}", c.collision.wall_restitution_floor),
           "the scaling laws of a vibrated box assume an elastic floor (thesis sec. 5.4: only particle-particle "
           "collisions dissipate); or study the reference's size only (--d 1)");
  }
  require_constant_open(c);
  sc::System s = common_system(c);
  s.container = container;
  s.drive = sc::Drive::vibration;
  s.A_f = c.drive.amplitude;
  s.w_f = c.drive.frequency;
  sc::validate(s);
  return s;
}

}  // namespace

sc::System system_of(const config::Case& c, sc::Container container, bool reference_size_only) {
  if (c.drive.type == config::DriveType::vibration) return vibrated_system_of(c, container, reference_size_only);
  if (c.drive.type != config::DriveType::thermal) {
    refuse(c, "drive.type", config::to_string(c.drive.type),
           "a scaling study needs a thermal wall or a vibrated floor");
  }
  if (container != sc::Container::column) {
    refuse(c, "drive.type", config::to_string(c.drive.type),
           "a wide-box (convection) study needs a vibrated box (drive.type = \"vibration\")");
  }
  for (std::size_t a = 0; a < c.system.lateral_boundary.size(); ++a) {
    if (c.system.lateral_boundary[a] != "periodic") {
      refuse(c, "system.lateral_boundary", c.system.lateral_boundary[a],
             "the thermal-wall column of a scaling study has periodic lateral boundaries (scaling::Container::column)");
    }
  }
  require_constant_open(c);
  sc::System s = common_system(c);
  s.container = sc::Container::column;
  s.drive = sc::Drive::thermal_wall;
  s.T0 = c.drive.temperature / c.system.mass;  // k_B T0 / m, the invariant
  sc::validate(s);
  return s;
}

double member_mass(const config::Case& reference, double d) {
  const double s = d / reference.system.diameter;
  return reference.system.mass * std::pow(s, reference.system.dimension);
}

config::Case case_of(const config::Case& ref, const sc::System& s, const std::string& name) {
  config::Case c = ref;
  const double ratio = s.d / ref.system.diameter;
  const double m = member_mass(ref, s.d);
  c.info.name = name;
  c.info.description = fmt::format("{} scaled to d = {:.6g} (scaling study member, docs/scaling.md)",
                                   ref.info.name, s.d);
  c.info.check = false;
  c.system.diameter = s.d;
  c.system.mass = m;
  c.system.lateral_size = s.dimension == 2 ? std::vector<double>{s.lx} : std::vector<double>{s.lx, s.ly};
  c.system.n_particles = s.N;
  c.system.filling_layers = static_cast<double>(s.N) * std::pow(c.system.diameter, c.system.dimension - 1) /
                            c.system.base_area();  // F of the table: monolayers of diameter d
  c.collision.restitution = s.r;
  c.collision.v_min = s.v_min;
  c.collision.tc = ref.collision.tc * ratio;  // microscopic time: mean free path ~ d over invariant speed
  if (s.drive == sc::Drive::vibration) {
    // (5.30)-(5.31); S is invariant (5.35), so the written strength stays consistent.
    c.drive.amplitude = s.A_f;
    c.drive.frequency = s.w_f;
    // z_cm at the same fraction of the drive period T ~ d^(1/2) (thesis: 0.05 T).
    c.run.sample_interval = ref.run.sample_interval * std::sqrt(ratio);
    c.check.convection_window = ref.check.convection_window * std::sqrt(ratio);  // the same periods
  } else {
    c.drive.temperature = m * s.T0;  // k_B T0 = m (k_B T0 / m)
  }
  c.initial.temperature = ref.initial.temperature * m / ref.system.mass;
  // The continuum model's restitution follows the same eps law (5.24).
  const double eps_c = (1.0 - ref.continuum.restitution) * (1.0 + ref.continuum.restitution) * ratio * ratio;
  if (eps_c > 1.0) {
    throw InputError(fmt::format("case '{}': continuum.restitution = {} has no equivalent at d = {} "
                                 "(1 - r^2 would exceed 1)",
                                 ref.info.name, ref.continuum.restitution, s.d));
  }
  c.continuum.restitution = std::sqrt(1.0 - eps_c);
  // Resolve through the parser so the member is exactly what its file will load as.
  return config::parse_case(config::to_toml(c), name + ".toml");
}

// ---- The plan -----------------------------------------------------------------------------

namespace {

/// compare's grid height of the reference (its z_max, else from its first closure's steady state).
double common_height(const config::Case& ref) {
  if (ref.coarsegrain.z_max > 0) return ref.coarsegrain.z_max;
  const auto sol = continuum::solve_steady(compare::steady_params(ref, ref.continuum.closures.front()));
  return compare::grid_height(ref, sol);
}

/// The reference at shaking strength S: amplitude kept, w = sqrt(S g d) / A, the sample interval the same
/// fraction of the drive period (resolved by the parser).
config::Case at_strength(const config::Case& ref, double S) {
  config::Case c = ref;
  c.drive.strength = S;
  c.drive.frequency = std::sqrt(S * ref.system.gravity * ref.system.diameter) / ref.drive.amplitude;
  c.run.sample_interval = ref.run.sample_interval * ref.drive.frequency / c.drive.frequency;  // same fraction of T
  return config::parse_case(config::to_toml(c), ref.info.name + ".toml");
}

std::string strength_label(double S) { return fmt::format("S-{:.6g}", S); }

}  // namespace

sc::Container choose_container(const config::Case& reference, const std::vector<double>& strengths,
                               const std::string& choice) {
  const auto& l = reference.system.lateral_size;
  const bool looks_wide = l.size() == 2 && l[0] >= 4 * l[1];
  if (choice == "wide" || (choice == "auto" && (!strengths.empty() || looks_wide))) return sc::Container::wide;
  if (choice != "column" && choice != "auto")
    throw InputError("--container '" + choice + "': expected column, wide or auto");
  return sc::Container::column;
}

std::string study_name(const config::Case& reference, const std::string& given) {
  const std::string name = given.empty() ? reference.info.name + "-scaling" : given;
  if (!config::is_plain_file_name(name))  // it names a directory under --output
    throw InputError("--study '" + name + "' must be a plain file name (no '/' or '\\', not '.' or '..')");
  return name;
}

std::vector<double> parse_strength_list(std::string_view list, const std::string& what) {
  std::vector<double> out;
  std::size_t pos = 0;
  const std::string text(list);
  while (true) {
    const std::size_t comma = text.find(',', pos);
    std::string tok = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    tok.erase(0, tok.find_first_not_of(" \t"));
    tok.erase(tok.find_last_not_of(" \t") + 1);
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (tok.empty() || used != tok.size())
      throw InputError(fmt::format("{} '{}': '{}' is not a number", what, text, tok));
    if (!(v > 0) || !std::isfinite(v))
      throw InputError(fmt::format("{} '{}': {} must be a positive shaking strength", what, text, tok));
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw InputError(fmt::format("{} '{}': {} is repeated", what, text, tok));
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

Plan make_plan(const config::Case& reference, const std::vector<double>& ds, const fs::path& output,
               const std::string& name, const PlanOptions& options) {
  Plan p;
  p.name = name;
  p.dir = output / name;
  p.reference = reference;
  p.container = options.container;
  const bool reference_size_only =
      std::all_of(ds.begin(), ds.end(), [&](double d) { return d == reference.system.diameter; });
  p.reference_system = system_of(reference, options.container, reference_size_only);
  const bool vibrated = reference.drive.type == config::DriveType::vibration;
  if (!options.strengths.empty() && !vibrated)
    throw InputError(fmt::format("case '{}': a study over S (--S) needs drive.type = \"vibration\"",
                                 reference.info.name));
  if (vibrated && !(reference.coarsegrain.z_max > 0))
    throw InputError(fmt::format("case '{}': key 'coarsegrain.z_max' must be set (> 0) for a vibrated study "
                                 "(the common grid; there is no continuum height rule for a vibrated bed)",
                                 reference.info.name));
  if (reference.check.convection_window > 0 && options.container != sc::Container::wide)
    throw InputError(fmt::format("case '{}': key 'check.convection_window' = {}: windows of C need the x-z maps "
                                 "of a wide container (--container wide or --S)",
                                 reference.info.name, reference.check.convection_window));
  p.strengths = options.strengths;
  if (options.seeds < 1) throw InputError("--seeds 0: a study needs at least one run per system");
  if (reference.run.seed > std::numeric_limits<std::uint64_t>::max() - (options.seeds - 1))
    throw InputError(fmt::format("--seeds {}: the seeds run.seed + k = {} + k overflow", options.seeds,
                                 reference.run.seed));
  p.seeds = options.seeds;
  p.z_max = common_height(reference);
  p.reference.coarsegrain.z_max = p.z_max;
  std::vector<double> strengths = options.strengths;
  if (strengths.empty()) strengths.push_back(vibrated ? reference.drive.strength : 0.0);
  for (double S : strengths) {
    const config::Case ref_S = options.strengths.empty() ? p.reference : at_strength(p.reference, S);
    const auto family = sc::equivalent_systems(system_of(ref_S, options.container, reference_size_only), ds);
    for (const auto& s : family) {
      for (std::size_t k = 0; k < options.seeds; ++k) {
        Member m;
        m.group = options.strengths.empty() ? label_of(s.d) : strength_label(S) + "-" + label_of(s.d);
        config::Case ref_k = ref_S;
        ref_k.run.seed += k;
        // One run per system keeps the plain name (and the outputs of studies made before seeds).
        m.label = options.seeds == 1 ? m.group : fmt::format("{}-seed-{}", m.group, ref_k.run.seed);
        m.system = s;
        m.vibrated = vibrated;
        m.fields = options.container == sc::Container::wide ? "xz" : "z";
        m.strength = vibrated ? ref_S.drive.strength : 0.0;
        m.resolved = case_of(ref_k, s, reference.info.name + "-" + m.label);
        m.case_file = p.dir / "cases" / (m.label + ".toml");
        m.output_dir = p.dir / "runs" / m.label;
        p.members.push_back(std::move(m));
      }
    }
  }
  return p;
}

std::string table(const Plan& plan) {
  std::vector<sc::System> family;
  for (std::size_t k = 0; k < plan.members.size(); k += plan.seeds) family.push_back(plan.members[k].system);
  std::string t = sc::format_table(plan.reference_system, family);
  if (plan.seeds > 1)
    t += fmt::format("every system runs {} times, seeds {} .. {}; errors are the seed-to-seed standard errors\n",
                     plan.seeds, plan.reference.run.seed, plan.reference.run.seed + plan.seeds - 1);
  return t;
}

void write_cases(const Plan& plan) {
  fs::create_directories(plan.dir / "cases");
  for (const auto& m : plan.members) write_text_atomically(m.case_file, config::to_toml(m.resolved));
}

}  // namespace gw::studies
