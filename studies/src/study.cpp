#include "gw/studies/study.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <thread>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/progress.hpp"
#include "gw/compare/pipeline.hpp"
#include "gw/compare/plot.hpp"
#include "gw/compare/setup.hpp"
#include "gw/continuum/steady.hpp"

extern char** environ;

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
  if (c.collision.model != config::CollisionModel::constant) {
    refuse(c, "collision.model", config::to_string(c.collision.model),
           "the scaling laws are implemented for constant restitution only");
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

/// A vibrated box of thesis sec. 5.4: smooth particles, walls that do not dissipate.
sc::System vibrated_system_of(const config::Case& c, sc::Container container) {
  for (std::size_t a = 0; a < c.system.lateral_boundary.size(); ++a) {
    if (c.system.lateral_boundary[a] == config::Boundary::dissipative) {
      refuse(c, "system.lateral_boundary", config::to_string(c.system.lateral_boundary[a]),
             "the scaling laws of a vibrated box assume side walls that do not dissipate (thesis sec. 5.4): "
             "use \"elastic\" or \"periodic\"");
    }
  }
  if (c.collision.wall_restitution_floor != 1.0) {
    refuse(c, "collision.wall_restitution_floor", fmt::format("{}", c.collision.wall_restitution_floor),
           "the scaling laws of a vibrated box assume an elastic floor (thesis sec. 5.4: only particle-particle "
           "collisions dissipate)");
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

sc::System system_of(const config::Case& c, sc::Container container) {
  if (c.drive.type == config::DriveType::vibration) return vibrated_system_of(c, container);
  if (c.drive.type != config::DriveType::thermal) {
    refuse(c, "drive.type", config::to_string(c.drive.type),
           "a scaling study needs a thermal wall or a vibrated floor");
  }
  if (container != sc::Container::column) {
    refuse(c, "drive.type", config::to_string(c.drive.type),
           "a wide-box (convection) study needs a vibrated box (drive.type = \"vibration\")");
  }
  for (std::size_t a = 0; a < c.system.lateral_boundary.size(); ++a) {
    if (c.system.lateral_boundary[a] != config::Boundary::periodic) {
      refuse(c, "system.lateral_boundary", config::to_string(c.system.lateral_boundary[a]),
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
  c.system.filling_layers = static_cast<double>(s.N) / c.system.base_area();
  c.collision.restitution = s.r;
  c.collision.v_min = s.v_min;
  c.collision.tc = ref.collision.tc * ratio;  // microscopic time: mean free path ~ d over invariant speed
  if (s.drive == sc::Drive::vibration) {
    // (5.30)-(5.31); S is invariant (5.35), so the written strength stays consistent.
    c.drive.amplitude = s.A_f;
    c.drive.frequency = s.w_f;
    // z_cm at the same fraction of the drive period T ~ d^(1/2) (thesis: 0.05 T).
    c.run.sample_interval = ref.run.sample_interval * std::sqrt(ratio);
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
  return compare::grid_height(ref, continuum::solve_steady(compare::steady_params(ref, ref.continuum.closures.front())));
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
  p.reference_system = system_of(reference, options.container);
  const bool vibrated = reference.drive.type == config::DriveType::vibration;
  if (!options.strengths.empty() && !vibrated)
    throw InputError(fmt::format("case '{}': a study over S (--S) needs drive.type = \"vibration\"",
                                 reference.info.name));
  if (vibrated && !(reference.coarsegrain.z_max > 0))
    throw InputError(fmt::format("case '{}': key 'coarsegrain.z_max' must be set (> 0) for a vibrated study "
                                 "(the common grid; there is no continuum height rule for a vibrated bed)",
                                 reference.info.name));
  p.strengths = options.strengths;
  p.z_max = common_height(reference);
  p.reference.coarsegrain.z_max = p.z_max;
  std::vector<double> strengths = options.strengths;
  if (strengths.empty()) strengths.push_back(vibrated ? reference.drive.strength : 0.0);
  for (double S : strengths) {
    const config::Case ref_S = options.strengths.empty() ? p.reference : at_strength(p.reference, S);
    const auto family = sc::equivalent_systems(system_of(ref_S, options.container), ds);
    for (const auto& s : family) {
      Member m;
      m.label = options.strengths.empty() ? label_of(s.d) : strength_label(S) + "-" + label_of(s.d);
      m.system = s;
      m.vibrated = vibrated;
      m.fields = options.container == sc::Container::wide ? "xz" : "z";
      m.strength = vibrated ? ref_S.drive.strength : 0.0;
      m.resolved = case_of(ref_S, s, reference.info.name + "-" + m.label);
      m.case_file = p.dir / "cases" / (m.label + ".toml");
      m.output_dir = p.dir / "runs" / m.label;
      p.members.push_back(std::move(m));
    }
  }
  return p;
}

std::string table(const Plan& plan) {
  std::vector<sc::System> family;
  for (const auto& m : plan.members) family.push_back(m.system);
  return sc::format_table(plan.reference_system, family);
}

void write_cases(const Plan& plan) {
  fs::create_directories(plan.dir / "cases");
  for (const auto& m : plan.members) write_text_atomically(m.case_file, config::to_toml(m.resolved));
}

namespace {

/// The resolved case, plus what a vibrated member coarse-grains (it is not part of the case).
std::string marker_text(const config::Case& c, const std::string& fields) {
  std::string t = config::to_toml(c);
  if (c.drive.type == config::DriveType::vibration) t += "# member fields: " + fields + "\n";
  return t;
}

}  // namespace

fs::path done_marker(const Member& m) { return m.output_dir / "done"; }
bool member_done(const Member& m) {
  // The marker holds the resolved case it was run with: outputs of other parameters (an earlier
  // study in the same directory) do not count as done.
  std::ifstream in(done_marker(m));
  if (!in) return false;
  if (m.vibrated ? !(fs::exists(m.output_dir / "fields.h5") && fs::exists(m.output_dir / "member.json"))
                 : !fs::exists(m.output_dir / "particles.h5"))
    return false;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str() == marker_text(m.resolved, m.vibrated ? m.fields : "z");
}

void run_member(const fs::path& case_file, const fs::path& output_dir, const std::string& fields) {
  const config::Case c = config::load_case_file(case_file);
  if (c.drive.type == config::DriveType::vibration) {
    VibratedRunOptions vo;
    vo.fields = member_fields_from_string(fields, "--member-fields");
    run_vibrated_member(c, output_dir, vo);  // resumes from its checkpoint
    write_text_atomically(output_dir / "done", marker_text(c, fields));
    return;
  }
  compare::PipelineOptions o;
  o.output_dir = output_dir;
  o.program = "scaling";
  o.command_line = "scaling --member " + case_file.string() + " --member-output " + output_dir.string();
  o.check = false;
  o.progress = false;
  o.resume = true;  // a member interrupted mid-run continues from its checkpoint (same case only)
  compare::run_case(c, o);
  write_text_atomically(output_dir / "done", config::to_toml(c));
}

// ---- Worker processes ---------------------------------------------------------------------------

namespace {

pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error(fmt::format("scaling: cannot start worker '{}': {}", argv[0], std::strerror(rc)));
  return pid;
}

}  // namespace

std::size_t run_members(const Plan& plan, const RunOptions& options) {
  if (options.command.empty()) throw Error("run_members: no worker command");
  install_interrupt_handler();
  std::vector<const Member*> todo;
  for (const auto& m : plan.members) {
    if (member_done(m)) {
      log::info("scaling: {} already complete, skipped ({})", m.label, m.output_dir.string());
    } else {
      todo.push_back(&m);
    }
  }
  const std::size_t total = todo.size();
  const int jobs = std::max(1, options.jobs);
  const bool show = options.progress && Progress::terminal_wanted();
  std::map<pid_t, const Member*> running;
  std::vector<std::string> failed;
  std::size_t next = 0, finished = 0;
  bool stopping = false;
  const auto start = std::chrono::steady_clock::now();
  auto status_line = [&] {
    if (!show) return;
    std::string names;
    for (const auto& [pid, m] : running) names += (names.empty() ? "" : ", ") + m->label;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\rscaling: %zu/%zu members done, running: %s, %.0f s   ", finished, total,
                 names.empty() ? "-" : names.c_str(), s);
    std::fflush(stderr);
  };
  while (next < todo.size() || !running.empty()) {
    while (!interrupted() && next < todo.size() && static_cast<int>(running.size()) < jobs) {
      const Member& m = *todo[next++];
      fs::create_directories(m.output_dir);
      std::vector<std::string> argv = options.command;
      argv.insert(argv.end(), {"--member", m.case_file.string(), "--member-output", m.output_dir.string()});
      if (m.vibrated) argv.insert(argv.end(), {"--member-fields", m.fields});
      running[spawn(argv, m.output_dir / "log.txt")] = &m;
      log::info("scaling: started {} (N = {})", m.label, m.system.N);
    }
    if (interrupted()) {
      if (running.empty()) break;  // nothing more is started after Ctrl-C
      if (!stopping) {
        for (const auto& [pid, m] : running) kill(pid, SIGTERM);  // only our own workers
        stopping = true;
      }
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const Member* m = running[pid];
      running.erase(pid);
      ++finished;
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && member_done(*m);
      if (ok) {
        log::info("scaling: {} complete", m->label);
      } else {
        failed.push_back(fmt::format("{} (see {})", m->label, (m->output_dir / "log.txt").string()));
      }
      status_line();
      continue;
    }
    status_line();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (show) std::fprintf(stderr, "\n");
  if (interrupted()) throw Error("scaling: interrupted; completed members are kept, rerun to resume");
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += "\n  " + f;
    throw Error("scaling: members failed:" + list);
  }
  return total;
}

// ---- Analysis -------------------------------------------------------------------------------

double relative_l2(const std::vector<double>& a, const std::vector<double>& b, const std::vector<bool>& mask) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size() && i < mask.size(); ++i) {
    if (!mask[i] || !std::isfinite(a[i]) || !std::isfinite(b[i])) continue;
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return den > 0 ? std::sqrt(num / den) : std::numeric_limits<double>::quiet_NaN();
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

/// Relative L2 norm of the standard errors against the values: the statistical size of a
/// deviation between two profiles (about sqrt(2) times this for two independent runs).
double relative_error_norm(const fields::Field& f, const std::vector<bool>& mask) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < f.value.size(); ++i) {
    if (!mask[i] || f.error.empty() || !std::isfinite(f.error[i])) continue;
    num += f.error[i] * f.error[i];
    den += f.value[i] * f.value[i];
  }
  return den > 0 ? std::sqrt(num / den) : std::numeric_limits<double>::quiet_NaN();
}

void check_common_grid(const fields::Grid& a, const fields::Grid& b, const std::string& what) {
  bool same = a.z_edges.size() == b.z_edges.size();
  for (std::size_t i = 0; same && i < a.z_edges.size(); ++i)
    same = std::abs(a.z_edges[i] - b.z_edges[i]) <= 1e-9 * std::max(1.0, std::abs(b.z_edges[i]));
  if (!same) throw Error("scaling: " + what + " is not on the study's common grid");
}

struct RunInfo {
  std::uint64_t events = 0;
  double wall_seconds = 0;
};

RunInfo read_run_info(const fs::path& report_json) {
  std::ifstream in(report_json);
  if (!in) return {};
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("run")) return {};
  return {j["run"].value("events", std::uint64_t{0}), j["run"].value("wall_seconds", 0.0)};
}

std::string json_num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "n/a"; }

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

/// One table per field: z, then one column per member, then the continuum.
std::string plot_table(const std::vector<double>& z, const std::vector<std::vector<double>>& cols) {
  std::ostringstream o;
  for (std::size_t i = 0; i < z.size(); ++i) {
    o << fmt::format("{:.9g}", z[i]);
    for (const auto& c : cols) o << fmt::format(" {:.9g}", i < c.size() ? c[i] : NAN);
    o << '\n';
  }
  return o.str();
}

/// Thesis Fig. 5.3: I_d / d, k_B T_t / m and their ratio d k_B T_t / (m I_d) against d.
std::vector<fs::path> write_totals_plot(const fs::path& dir, const std::string& title,
                                        const std::vector<MemberResult>& members, double continuum_T) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  std::ostringstream t;
  t << "# d I_d/d kT_t/m d*kT_t/(m*I_d)\n";
  for (const auto& m : members)
    t << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}\n", m.d, m.total_dissipation / m.d, m.total_temperature,
                     m.d * m.total_temperature / m.total_dissipation);
  write_text_atomically(work / "totals.dat", t.str());
  std::ostringstream s;
  s << "set multiplot layout 1,3 title '" << title << " (thesis Fig. 5.3)'\nset logscale x 2\nset xlabel 'd / d_ref'\n"
    << "set title 'I_d / d'\nplot 'totals.dat' using 1:2 with linespoints pt 7 notitle\n"
    << fmt::format("set title 'k_B T_t / m'\nplot 'totals.dat' using 1:3 with linespoints pt 7 notitle, {:.9g} "
                   "with lines lc 'black' title 'continuum'\n",
                   continuum_T)
    << "set title 'd k_B T_t / (m I_d)'\nplot 'totals.dat' using 1:4 with linespoints pt 7 notitle\n"
    << "unset multiplot\n";
  return compare::run_gnuplot(dir, "totals", "1500,500", s.str());
}

std::vector<fs::path> write_study_plots(const fs::path& dir, const std::string& title,
                                        const std::vector<std::string>& labels, const std::vector<double>& z,
                                        const std::vector<std::vector<double>>& phi,
                                        const std::vector<std::vector<double>>& T, const std::string& closure) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  write_text_atomically(work / "packing_fraction.dat", plot_table(z, phi));
  write_text_atomically(work / "temperature_per_mass.dat", plot_table(z, T));
  std::ostringstream s;
  s << "set multiplot layout 1,2 title '" << title << "'\nset key top right\nset xlabel 'z / d_ref'\n";
  const std::tuple<const char*, const char*, const char*> panels[] = {
      {"packing_fraction.dat", "packing fraction", "packing fraction (dimensionless)"},
      {"temperature_per_mass.dat", "k_B T / m", "k_B T / m [g d_ref]"}};
  for (const auto& [file, panel_title, ylabel] : panels) {
    s << "set title '" << panel_title << "'\nset ylabel '" << ylabel << "'\nplot ";
    for (std::size_t k = 0; k < labels.size(); ++k)
      s << fmt::format("{}'{}' using 1:{} with linespoints pt 7 ps 0.5 title '{}'", k ? ", " : "", file, 2 + k,
                       labels[k]);
    if (!closure.empty())
      s << fmt::format(", '{}' using 1:{} with lines lw 2 lc 'black' title 'continuum ({})'", file,
                       2 + labels.size(), closure);
    s << "\n";
  }
  s << "unset multiplot\n";
  return compare::run_gnuplot(dir, "profiles", "1400,600", s.str());
}

/// Writes report.json and report.md into `dir`; then, if gnuplot is there, `make_plots()` (returns
/// the images it wrote) and both files again, now naming the plots.
template <class Report, class MakePlots>
void write_report(const fs::path& dir, Report& rep, MakePlots make_plots) {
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

StudyReport analyse(const Plan& plan) {
  if (plan.members.empty()) throw Error("scaling: empty study");
  if (plan.vibrated()) throw Error("scaling: a vibrated study is analysed by analyse_vibrated");
  StudyReport rep;
  rep.name = plan.name;
  rep.reference_case = plan.reference.info.name;
  rep.closure = plan.reference.continuum.closures.front();

  std::vector<fields::FieldSet> sets;
  for (const auto& m : plan.members) {
    if (!member_done(m)) throw Error("scaling: member " + m.label + " has no complete run in " + m.output_dir.string());
    sets.push_back(fields::read((m.output_dir / "particles.h5").string()));
  }
  const fields::Grid& grid = sets.front().grid;
  for (std::size_t k = 1; k < sets.size(); ++k) check_common_grid(sets[k].grid, grid, plan.members[k].label);

  // The continuum once, for the reference, on the common grid (reference units).
  const auto sol = continuum::solve_steady(compare::steady_params(plan.reference, rep.closure));
  const fields::FieldSet cont = sol.fields(grid);
  const auto& phi_c = cont.at(fields::names::packing_fraction).value;
  const auto T_c = per_mass(cont.at(fields::names::temperature).value, plan.reference.system.mass);
  rep.continuum_total_temperature = total_temperature_per_mass(cont, plan.reference.system.mass);

  const double wall = plan.reference.check.wall_layer, min_phi = plan.reference.check.min_packing;
  const auto mask_c = bed_mask(grid, phi_c, wall, min_phi);
  // The finest member: smallest d.
  std::size_t finest = 0;
  for (std::size_t k = 1; k < plan.members.size(); ++k)
    if (plan.members[k].system.d < plan.members[finest].system.d) finest = k;
  const double m_f = plan.members[finest].resolved.system.mass;
  const auto& phi_f = sets[finest].at(fields::names::packing_fraction).value;
  const auto T_f = per_mass(sets[finest].at(fields::names::temperature).value, m_f);
  const auto mask_f = bed_mask(grid, phi_f, wall, min_phi);

  std::vector<std::vector<double>> phi_cols, T_cols;
  std::vector<std::string> labels;
  for (std::size_t k = 0; k < plan.members.size(); ++k) {
    const auto& m = plan.members[k];
    const double mass = m.resolved.system.mass;
    const auto& phi = sets[k].at(fields::names::packing_fraction).value;
    const auto T = per_mass(sets[k].at(fields::names::temperature).value, mass);
    MemberResult r;
    r.d = m.system.d;
    r.N = m.system.N;
    r.r = m.system.r;
    r.mass = mass;
    r.phi_vs_continuum = relative_l2(phi, phi_c, mask_c);
    r.T_vs_continuum = relative_l2(T, T_c, mask_c);
    r.phi_vs_finest = relative_l2(phi, phi_f, mask_f);
    r.T_vs_finest = relative_l2(T, T_f, mask_f);
    r.phi_error = relative_error_norm(sets[k].at(fields::names::packing_fraction), mask_c);
    r.total_dissipation = total_dissipation(sets[k]);
    r.total_temperature = total_temperature_per_mass(sets[k], mass);
    const RunInfo info = read_run_info(m.output_dir / "report.json");
    r.events = info.events;
    r.wall_seconds = info.wall_seconds;
    rep.members.push_back(r);
    phi_cols.push_back(phi);
    T_cols.push_back(T);
    labels.push_back(fmt::format("d = {:.6g} (N = {})", m.system.d, m.system.N));
  }
  if (rep.members.size() >= 2) {
    std::vector<double> d, dphi, dT;
    for (const auto& r : rep.members) {
      d.push_back(r.d);
      dphi.push_back(r.phi_vs_continuum);
      dT.push_back(r.T_vs_continuum);
    }
    try {
      rep.phi_convergence = analysis::fit_power_law(d, dphi);
      rep.T_convergence = analysis::fit_power_law(d, dT);
    } catch (const Error& e) {
      log::warn("scaling: no convergence fit: {}", e.what());
    }
  }
  phi_cols.push_back(phi_c);
  T_cols.push_back(T_c);

  write_report(plan.dir, rep, [&] {
    auto plots = write_study_plots(plan.dir, plan.name, labels, grid.z_centres(), phi_cols, T_cols, rep.closure);
    for (auto& p : write_totals_plot(plan.dir, plan.name, rep.members, rep.continuum_total_temperature))
      plots.push_back(std::move(p));
    return plots;
  });
  return rep;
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
                            {"packing_fraction_vs_continuum", jnum(m.phi_vs_continuum)},
                            {"temperature_vs_continuum", jnum(m.T_vs_continuum)},
                            {"packing_fraction_vs_finest", jnum(m.phi_vs_finest)},
                            {"temperature_vs_finest", jnum(m.T_vs_finest)},
                            {"packing_fraction_relative_error", jnum(m.phi_error)},
                            {"total_dissipation", jnum(m.total_dissipation)},
                            {"total_dissipation_over_d", jnum(m.total_dissipation / m.d)},
                            {"total_temperature_per_mass", jnum(m.total_temperature)},
                            {"events", m.events},
                            {"wall_seconds", m.wall_seconds}});
  }
  j["convergence"] = {{"packing_fraction", fit_json(r.phi_convergence)},
                      {"temperature", fit_json(r.T_convergence)}};
  j["continuum_total_temperature_per_mass"] = jnum(r.continuum_total_temperature);
  j["plots"] = nlohmann::json::array();
  for (const auto& p : r.plots) j["plots"].push_back(p.filename().string());
  return j.dump(2) + "\n";
}

std::string to_markdown(const StudyReport& r) {
  std::ostringstream o;
  o << "# Scaling study " << r.name << "\n\nReference case: `" << r.reference_case << "`, continuum closure `"
    << r.closure << "`. Reference units (d_ref, m_ref, g). Deviations: relative L2 over the bed "
    << "(above the wall layer, packing >= min_packing), k_B T / m for the temperature.\n\n";
  o << "| d | N | r | phi vs continuum | T/m vs continuum | phi vs finest | T/m vs finest | phi s.e. (rel.) | "
       "I_d / d | k_B T_t / m | events | wall s |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : r.members) {
    o << fmt::format("| {:.6g} | {} | {:.6g} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1f} |\n", m.d, m.N, m.r,
                     json_num(m.phi_vs_continuum), json_num(m.T_vs_continuum), json_num(m.phi_vs_finest),
                     json_num(m.T_vs_finest), json_num(m.phi_error), json_num(m.total_dissipation / m.d),
                     json_num(m.total_temperature), m.events, m.wall_seconds);
  }
  o << fmt::format("\nContinuum k_B T_t / m = {}.\n", json_num(r.continuum_total_temperature));
  auto fit_line = [&](const char* what, const std::optional<analysis::PowerLawFit>& f) {
    if (!f) return;
    o << fmt::format("\nConvergence of {} to the continuum: deviation = {} d^({} ± {}) ({} points).\n", what,
                     json_num(f->prefactor), json_num(f->exponent), json_num(f->exponent_error), f->points);
  };
  fit_line("the packing fraction", r.phi_convergence);
  fit_line("k_B T / m", r.T_convergence);
  if (!r.plots.empty()) o << "\n![profiles](profiles.png)\n\n![totals vs d](totals.png)\n";
  return o.str();
}


// ---- Vibrated studies ---------------------------------------------------------------------------

namespace {

nlohmann::json read_member_json(const Member& m) {
  const fs::path f = m.output_dir / "member.json";
  std::ifstream in(f);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (!in || j.is_discarded()) throw Error("scaling: cannot read " + f.string());
  return j;
}

nlohmann::json wfit_json(const std::optional<analysis::PowerLawFit>& f) {
  if (!f) return nullptr;
  auto j = fit_json(f);
  j["chi2_per_dof"] = jnum(f->chi2_per_dof);
  j["scaled_error"] = jnum(f->scaled_error);
  return j;
}

/// Thesis Fig. 5.4: a0 and w0 against d with their errors and the power-law fits.
std::vector<fs::path> write_lfo_scaling_plot(const fs::path& dir, const VibratedReport& r) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  std::ostringstream t;
  t << "# d a0 a0_error w0 w0_error (reference units)\n";
  const double S0 = r.members.front().S;
  for (const auto& m : r.members)
    if (m.S == S0) t << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", m.d, m.a0, m.a0_error, m.w0, m.w0_error);
  write_text_atomically(work / "lfo_scaling.dat", t.str());
  std::ostringstream s;
  s << "set multiplot layout 1,2 title '" << r.name << " (thesis Fig. 5.4)'\nset logscale x 2\nset xlabel 'd / d_ref'\n"
    << "set offsets graph 0.1, graph 0.1, graph 0.1, graph 0.1\n"
    << "set logscale y\nset title 'a_0 = std(z_cm) / d_ref'\nplot 'lfo_scaling.dat' using 1:2:3 with yerrorbars pt 7 "
       "title 'a_0'";
  if (r.a0_fit)
    s << fmt::format(", {:.9g}*x**({:.9g}) with lines title 'fit d^({:.3f} +- {:.3f})'", r.a0_fit->prefactor,
                     r.a0_fit->exponent, r.a0_fit->exponent, r.a0_fit->scaled_error);
  s << "\nunset logscale y\nset title 'w_0 / sqrt(g/d_ref)'\nplot 'lfo_scaling.dat' using 1:4:5 with yerrorbars pt 7 "
       "title 'w_0'";
  if (r.w0_fit)
    s << fmt::format(", {:.9g}*x**({:.9g}) with lines title 'fit d^({:.3f} +- {:.3f})'", r.w0_fit->prefactor,
                     r.w0_fit->exponent, r.w0_fit->exponent, r.w0_fit->scaled_error);
  s << "\nunset multiplot\n";
  return compare::run_gnuplot(dir, "lfo", "1400,600", s.str());
}

/// Thesis Fig. 5.5: <C> against S for every d, and S* against d.
std::vector<fs::path> write_convection_plot(const fs::path& dir, const VibratedReport& r) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  std::vector<double> ds;
  for (const auto& m : r.members)
    if (std::find(ds.begin(), ds.end(), m.d) == ds.end()) ds.push_back(m.d);
  std::ostringstream t;
  for (double d : ds) {
    t << "# d = " << d << ": S C C_error\n";
    for (const auto& m : r.members)
      if (m.d == d && m.has_C) t << fmt::format("{:.9g} {:.9g} {:.9g}\n", m.S, m.C, m.C_error);
    t << "\n\n";
  }
  write_text_atomically(work / "convection.dat", t.str());
  std::ostringstream o;
  o << "# d S_star error\n";
  for (const auto& on : r.onsets)
    if (on.onset.found) o << fmt::format("{:.9g} {:.9g} {:.9g}\n", on.d, on.onset.S_star, on.onset.error);
  write_text_atomically(work / "onset.dat", o.str());
  std::ostringstream s;
  s << "set multiplot layout 1,2 title '" << r.name << " (thesis Fig. 5.5)'\nset xlabel 'S'\n"
    << "set offsets graph 0.05, graph 0.05, graph 0.1, graph 0.1\n"
    << "set title '<C> / sqrt(g d_ref)'\nset key top left\nplot ";
  for (std::size_t k = 0; k < ds.size(); ++k)
    s << fmt::format("{}'convection.dat' index {} using 1:2:3 with yerrorlines pt 7 title 'd = {:.4g}'", k ? ", " : "",
                     k, ds[k]);
  s << "\nset title 'S*'\nset xlabel 'd / d_ref'\nset logscale x 2\n";
  bool any = false;
  for (const auto& on : r.onsets) any = any || on.onset.found;
  s << (any ? "plot 'onset.dat' using 1:2:3 with yerrorbars pt 7 title 'S* (C crosses the threshold)'\n"
            : "set label 1 'no onset found' at graph 0.3, graph 0.5\nplot [0.1:1] NaN notitle\n");
  s << "unset multiplot\n";
  return compare::run_gnuplot(dir, "convection", "1400,600", s.str());
}

}  // namespace

VibratedReport analyse_vibrated(const Plan& plan) {
  if (plan.members.empty()) throw Error("scaling: empty study");
  if (!plan.vibrated()) throw Error("analyse_vibrated: not a vibrated study");
  VibratedReport rep;
  rep.name = plan.name;
  rep.reference_case = plan.reference.info.name;
  rep.container = sc::to_string(plan.container);
  rep.min_packing = plan.reference.check.min_packing;
  std::vector<std::vector<double>> phi_cols, T_cols;
  std::vector<std::string> labels;
  std::vector<double> z;
  std::optional<fields::Grid> z_grid;
  for (const auto& m : plan.members) {
    if (!member_done(m)) throw Error("scaling: member " + m.label + " has no complete run in " + m.output_dir.string());
    const auto j = read_member_json(m);
    VibratedMemberResult r;
    r.label = m.label;
    r.d = m.system.d;
    r.S = m.strength;
    r.N = m.system.N;
    r.r = m.system.r;
    r.mass = m.resolved.system.mass;
    r.A_f = m.system.A_f;
    r.w_f = m.system.w_f;
    r.a0 = j.at("a0").get<double>();
    r.a0_error = j.at("a0_error").get<double>();
    r.w0 = j.at("w0").get<double>();
    r.w0_error = j.at("w0_error").get<double>();
    r.I0 = j.at("I0").get<double>();
    r.w0_resolved = j.value("w0_resolved", true);
    r.events = j.at("events").get<std::uint64_t>();
    r.cpu_seconds = j.at("cpu_seconds").get<double>();
    r.events_per_cpu_second = j.at("events_per_cpu_second").get<double>();
    const double periods = (m.resolved.run.equilibration + m.resolved.run.duration) * r.w_f / (2 * std::numbers::pi);
    r.periods_per_cpu_second = r.cpu_seconds > 0 ? periods / r.cpu_seconds : 0.0;
    const auto f = fields::read((m.output_dir / "fields.h5").string());
    if (f.grid.dimension() == 2) {
      const auto ci = analysis::convection_intensity(f, rep.min_packing);
      r.has_C = true;
      r.C = ci.C;
      r.C_error = ci.error;
      r.C_z = ci.z;
    } else {
      if (z_grid) {
        check_common_grid(f.grid, *z_grid, m.label);
      } else {
        z_grid = f.grid;
      }
      r.total_temperature = total_temperature_per_mass(f, r.mass);
      phi_cols.push_back(f.at(fields::names::packing_fraction).value);
      T_cols.push_back(per_mass(f.at(fields::names::temperature).value, r.mass));
      labels.push_back(fmt::format("d = {:.6g} (N = {})", r.d, r.N));
      z = f.grid.z_centres();
    }
    rep.members.push_back(r);
  }
  // Fig. 5.4 fits over d at the first strength.
  {
    std::vector<double> d, a, ae, w, we;
    for (const auto& r : rep.members) {
      if (r.S != rep.members.front().S) continue;
      d.push_back(r.d);
      a.push_back(r.a0);
      ae.push_back(r.a0_error);
      w.push_back(r.w0);
      we.push_back(r.w0_error);
    }
    if (d.size() >= 2) {
      try {
        rep.a0_fit = analysis::fit_power_law(d, a, ae);
        rep.w0_fit = analysis::fit_power_law(d, w, we);
      } catch (const Error& e) {
        log::warn("scaling: no a0/w0 fit: {}", e.what());
      }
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
    std::vector<double> S, C, Ce;
    for (const auto& [sv, r] : pts) {
      S.push_back(sv);
      C.push_back(r->C);
      Ce.push_back(r->C_error);
    }
    rep.onsets.push_back({d, analysis::critical_strength(S, C, Ce)});
  }
  write_report(plan.dir, rep, [&] {
    auto plots = write_lfo_scaling_plot(plan.dir, rep);
    if (!labels.empty())
      for (auto& p : write_study_plots(plan.dir, plan.name, labels, z, phi_cols, T_cols, ""))
        plots.push_back(std::move(p));
    if (!ds.empty())
      for (auto& p : write_convection_plot(plan.dir, rep)) plots.push_back(std::move(p));
    return plots;
  });
  return rep;
}

std::string to_json(const VibratedReport& r) {
  nlohmann::json j;
  j["study"] = r.name;
  j["reference_case"] = r.reference_case;
  j["container"] = r.container;
  j["units"] = "reference units (d_ref, m_ref, g): a0 [d_ref], w0 [sqrt(g/d_ref)], C [sqrt(g d_ref)]";
  j["definitions"] = {
      {"a0", "std(z_cm) after the transient; error: block standard error (docs/scaling.md)"},
      {"w0", "peak of the Welch spectrum of z_cm below the drive frequency; error: block standard error"},
      {"C", "eq. (5.39) of the time-averaged x-z map v_z, rows with packing >= min_packing in every cell"},
      {"S_star", "first upward crossing of the midpoint between min and max C(S), linear interpolation"}};
  j["min_packing"] = r.min_packing;
  j["members"] = nlohmann::json::array();
  for (const auto& m : r.members) {
    nlohmann::json e = {{"label", m.label},
                        {"d", m.d},
                        {"S", m.S},
                        {"N", m.N},
                        {"r", m.r},
                        {"mass", m.mass},
                        {"A_f", m.A_f},
                        {"w_f", m.w_f},
                        {"a0", jnum(m.a0)},
                        {"a0_error", jnum(m.a0_error)},
                        {"w0", jnum(m.w0)},
                        {"w0_error", jnum(m.w0_error)},
                        {"I0", jnum(m.I0)},
                        {"w0_resolved", m.w0_resolved},
                        {"events", m.events},
                        {"cpu_seconds", m.cpu_seconds},
                        {"events_per_cpu_second", m.events_per_cpu_second},
                        {"periods_per_cpu_second", m.periods_per_cpu_second}};
    if (m.has_C) {
      e["C"] = jnum(m.C);
      e["C_error"] = jnum(m.C_error);
      e["C_row_z"] = m.C_z;
    } else {
      e["total_temperature_per_mass"] = jnum(m.total_temperature);
    }
    j["members"].push_back(e);
  }
  j["fits"] = {{"a0", wfit_json(r.a0_fit)}, {"w0", wfit_json(r.w0_fit)}};
  j["onsets"] = nlohmann::json::array();
  for (const auto& o : r.onsets)
    j["onsets"].push_back({{"d", o.d},
                           {"found", o.onset.found},
                           {"S_star", jnum(o.onset.S_star)},
                           {"S_star_error", jnum(o.onset.error)},
                           {"threshold_C", jnum(o.onset.threshold)}});
  j["plots"] = nlohmann::json::array();
  for (const auto& p : r.plots) j["plots"].push_back(p.filename().string());
  return j.dump(2) + "\n";
}

std::string to_markdown(const VibratedReport& r) {
  std::ostringstream o;
  o << "# Vibrated scaling study " << r.name << "\n\nReference case: `" << r.reference_case << "`, container `"
    << r.container << "`. Reference units (d_ref, m_ref, g). a0 = std(z_cm), w0 = LFO spectral peak, both with "
    << "block standard errors; C = eq. (5.39) of the time-averaged x-z v_z map (rows with packing >= "
    << r.min_packing << "). Definitions: docs/scaling.md, \"Vibrated studies\". \"(edge)\": the spectral peak sits on "
    << "the edge of the search range (run too short to resolve the LFO; w0 is not measured).\n\n";
  o << "| member | d | S | N | r | w_f | a0 | w0 | I0 | C | k_B T_t / m | events | CPU s | events / CPU s | "
       "periods / CPU s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : r.members) {
    o << fmt::format("| {} | {:.6g} | {:.6g} | {} | {:.6g} | {:.6g} | {} ± {} | {} ± {} | {} | {} | {} | {} | {:.1f} | "
                     "{:.3g} | {:.3g} |\n",
                     m.label, m.d, m.S, m.N, m.r, m.w_f, json_num(m.a0), json_num(m.a0_error),
                     json_num(m.w0) + (m.w0_resolved ? "" : " (edge)"), json_num(m.w0_error), json_num(m.I0),
                     m.has_C ? json_num(m.C) + " ± " + json_num(m.C_error) : std::string("-"),
                     m.has_C ? std::string("-") : json_num(m.total_temperature), m.events, m.cpu_seconds,
                     m.events_per_cpu_second, m.periods_per_cpu_second);
  }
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
    o << "\n| d | S* | threshold C |\n|---|---|---|\n";
    for (const auto& on : r.onsets)
      o << fmt::format("| {:.6g} | {} | {} |\n", on.d,
                       on.onset.found ? json_num(on.onset.S_star) + " ± " + json_num(on.onset.error)
                                      : std::string("not crossed"),
                       json_num(on.onset.threshold));
  }
  for (const auto& p : r.plots)
    if (p.extension() == ".png") o << "\n![" << p.stem().string() << "](" << p.filename().string() << ")\n";
  return o.str();
}

}  // namespace gw::studies
