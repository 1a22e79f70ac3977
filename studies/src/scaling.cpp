#include "gw/studies/scaling.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <system_error>

#include "gw/common/error.hpp"

namespace gw::studies::scaling {
namespace {

// printf-style %g with a given number of significant digits (std::format is not in GCC 12).
std::string num(double x, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string signed_num(double x, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.*e", digits - 1, x);
  return buf;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("scaling: " + what);
}

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

// The largest N the generator hands out: beyond 2^53 a double no longer holds every integer, and
// such a system could not be simulated anyway.
constexpr double max_particles = 9007199254740992.0;

// Number of particles from (5.33), before rounding.
double scaled_particle_number(const System& ref, double d) {
  return static_cast<double>(ref.N) * std::pow(ref.d / d, effective_dimension(ref));
}

void check_diameter(const System& ref, double d) {
  if (!positive_finite(d))
    throw InputError("scaling: d = " + num(d) + " is not a valid diameter (it must be positive and finite)");
  const double bound = max_diameter(ref);
  // eps_d = (d/d_ref)^2 eps_ref must not exceed 1, else r_d = sqrt(1 - eps_d) is not real.
  const double s = d / ref.d;
  if (s * s * eps(ref) > 1.0)
    throw InputError("scaling: d = " + num(d, 10) + " is too large for the reference restitution r_1 = " +
                     num(ref.r, 10) + " (d_1 = " + num(ref.d, 10) +
                     "): eps = 1 - r^2 scales as d^2 (5.24), so r_d = sqrt(1 - (d/d_1)^2 (1 - r_1^2)) "
                     "exists only for d <= d_1 (1 - r_1^2)^(-1/2) = " + num(bound, 10));
}

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\n\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\n\r");
  return std::string(s.substr(first, last - first + 1));
}

// Parses `text` as one decimal number (all of it); false if it is not one.
bool parse_number(std::string_view text, double& value) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (*begin == '+') ++begin;  // from_chars does not accept a leading '+'
  const auto [ptr, ec] = std::from_chars(begin, end, value, std::chars_format::general);
  return ec == std::errc() && ptr == end;
}

// Right-aligned columns separated by two spaces.
std::string render(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width;
  for (const auto& row : rows) {
    if (row.size() > width.size()) width.resize(row.size(), 0);
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::ostringstream out;
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      out << (c == 0 ? "" : "  ") << std::string(width[c] - row[c].size(), ' ') << row[c];
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace

std::string to_string(Drive drive) {
  switch (drive) {
    case Drive::vibration: return "vibration";
    case Drive::thermal_wall: return "thermal_wall";
  }
  return "?";
}

std::string to_string(Container container) {
  switch (container) {
    case Container::column: return "column";
    case Container::wide: return "wide";
  }
  return "?";
}

double eps(const System& s) { return (1.0 - s.r) * (1.0 + s.r); }

int effective_dimension(const System& s) {
  // The height is never scaled ([h]_d = d^0, sec. 5.3). A column scales every lateral length;
  // a wide box keeps l_x fixed and, in 3D, scales the thin depth l_y (sec. 5.4: [N]_d = d^-2).
  return s.container == Container::column ? 1 : 2;
}

double mass(const System& s) { return std::pow(s.d, s.dimension); }

double filling(const System& s) {
  const double base_in_own_units = s.dimension == 2 ? s.lx / s.d : (s.lx / s.d) * (s.ly / s.d);
  return static_cast<double>(s.N) / base_in_own_units;
}

double shaking_strength(const System& s) {
  return s.drive == Drive::vibration ? s.A_f * s.A_f * s.w_f * s.w_f / s.d : 0.0;
}

double peak_acceleration(const System& s) {
  return s.drive == Drive::vibration ? s.A_f * s.w_f * s.w_f : 0.0;
}

double max_diameter(const System& ref) {
  const double e = eps(ref);
  return e > 0.0 ? ref.d / std::sqrt(e) : std::numeric_limits<double>::infinity();
}

void validate(const System& s) {
  require(s.dimension == 2 || s.dimension == 3,
          "dimension = " + std::to_string(s.dimension) + " (must be 2 or 3)");
  require(positive_finite(s.d), "d = " + num(s.d) + " (must be positive and finite)");
  require(s.N >= 1, "N = " + std::to_string(s.N) + " (must be at least 1)");
  require(positive_finite(s.lx), "l_x = " + num(s.lx) + " (must be positive and finite)");
  if (s.dimension == 3) {
    require(positive_finite(s.ly), "l_y = " + num(s.ly) + " (must be positive and finite in 3D)");
  } else {
    require(s.ly == 0.0, "l_y = " + num(s.ly) + " given for a 2D system (a 2D box has no depth; leave it 0)");
  }
  require(std::isfinite(s.r) && s.r >= 0.0 && s.r <= 1.0, "r = " + num(s.r) + " (must be in [0, 1])");
  if (s.drive == Drive::vibration) {
    require(positive_finite(s.w_f), "w_f = " + num(s.w_f) + " (must be positive and finite for a vibrated base)");
    require(positive_finite(s.A_f), "A_f = " + num(s.A_f) + " (must be positive and finite for a vibrated base)");
  } else {
    require(positive_finite(s.T0), "T0 = " + num(s.T0) + " (must be positive and finite for a thermal wall)");
  }
  require(std::isfinite(s.v_min) && s.v_min >= 0.0, "v_min = " + num(s.v_min) + " (must be >= 0)");
}

System rescale(const System& ref, double d) {
  validate(ref);
  check_diameter(ref, d);
  const double s = d / ref.d;

  const double n_exact = scaled_particle_number(ref, d);
  const int de = effective_dimension(ref);
  const std::string n_law = "N = N_1 (d_1/d)^D_e = " + std::to_string(ref.N) + " x (" + num(ref.d, 10) +
                            "/" + num(d, 10) + ")^" + std::to_string(de) + " = " + num(n_exact, 10) +
                            " (5.33, " + to_string(ref.container) + ", D_e = " + std::to_string(de) + ")";
  if (!(n_exact <= max_particles))
    throw InputError("scaling: d = " + num(d, 10) + " needs too many particles: " + n_law);
  const auto n = static_cast<std::int64_t>(std::llround(n_exact));
  if (n < 1) throw InputError("scaling: d = " + num(d, 10) + " leaves no particle: " + n_law + " rounds to 0");

  System out = ref;
  out.notes.clear();
  out.d = d;
  out.N = n;
  out.N_exact = n_exact;
  // An integer N that came out of pow() with a last-bit error is not worth a note.
  const double rel_change = (static_cast<double>(n) - n_exact) / n_exact;
  if (std::abs(rel_change) > 1e-12) {
    out.notes.push_back("d = " + num(d, 10) + ": " + n_law + " is not an integer; rounded to the nearest, N = " +
                        std::to_string(n) + ", which changes the filling F (and the bed mass) by " +
                        signed_num(rel_change) + " relative");
  }

  // (5.24): eps -> s^2 eps. At s = 1 keep r bit for bit (sqrt(1 - eps(r)) need not return r).
  out.r = s == 1.0 ? ref.r : std::sqrt(1.0 - s * s * eps(ref));
  // Lateral sizes: the column's base follows d; the wide box keeps l_x; a 3D depth always follows d.
  if (ref.container == Container::column) out.lx = s * ref.lx;
  if (ref.dimension == 3) out.ly = s * ref.ly;
  // (5.30)-(5.31): [A_f]_d = d, [w_f]_d = d^(-1/2), so that [u^2]_d = [A_f w_f]_d^2 = d.
  out.A_f = s * ref.A_f;
  out.w_f = ref.w_f / std::sqrt(s);
  // Thermal wall: k_B T / m is invariant (5.3), and T(0) = T0 is a boundary value of T.
  out.T0 = ref.T0;
  // Sec. 5.4: r = 1 below 10^-10 sqrt(g d), a fixed multiple of the particle's own velocity unit.
  out.v_min = ref.v_min * std::sqrt(s);
  return out;
}

std::vector<System> equivalent_systems(const System& ref, const std::vector<double>& ds) {
  std::vector<System> out;
  out.reserve(ds.size());
  for (const double d : ds) out.push_back(rescale(ref, d));
  return out;
}

std::vector<double> parse_d_list(std::string_view list) {
  const std::string quoted = "d list \"" + std::string(list) + "\"";
  if (trim(list).empty()) throw InputError("scaling: " + quoted + " is empty (expected e.g. 1,1/2,1/4)");
  std::vector<double> ds;
  std::vector<std::string> tokens;
  std::size_t start = 0;
  for (int index = 1;; ++index) {
    const auto comma = list.find(',', start);
    const std::string token = trim(list.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                                      : comma - start));
    const std::string where = quoted + ", item " + std::to_string(index) + " '" + token + "'";
    if (token.empty()) throw InputError("scaling: " + quoted + ", item " + std::to_string(index) + " is empty");
    double value = 0.0;
    const auto slash = token.find('/');
    if (slash == std::string::npos) {
      if (!parse_number(token, value))
        throw InputError("scaling: " + where + " is not a number or a fraction p/q");
    } else {
      double p = 0.0, q = 0.0;
      const std::string num_text = trim(std::string_view(token).substr(0, slash));
      const std::string den_text = trim(std::string_view(token).substr(slash + 1));
      if (!parse_number(num_text, p) || !parse_number(den_text, q))
        throw InputError("scaling: " + where + " is not a fraction p/q of two numbers");
      if (q == 0.0) throw InputError("scaling: " + where + " divides by zero");
      value = p / q;
    }
    if (!positive_finite(value))
      throw InputError("scaling: " + where + " = " + num(value) + " is not a positive, finite diameter");
    for (std::size_t j = 0; j < ds.size(); ++j) {
      if (ds[j] == value)
        throw InputError("scaling: " + where + " repeats item " + std::to_string(j + 1) + " '" + tokens[j] +
                         "' (d = " + num(value, 10) + ")");
    }
    ds.push_back(value);
    tokens.push_back(token);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return ds;
}

double relative_events(const System& s, const System& ref) {
  return (static_cast<double>(s.N) / static_cast<double>(ref.N)) * (ref.d / s.d);
}

double relative_cost(const System& s, const System& ref) {
  // log2 of at least 2 so that a one-particle reference does not divide by zero.
  const auto lg = [](std::int64_t n) { return std::log2(std::max(2.0, static_cast<double>(n))); };
  return relative_events(s, ref) * lg(s.N) / lg(ref.N);
}

std::string format_table(const System& ref, const std::vector<System>& systems) {
  const bool three_d = ref.dimension == 3;
  const bool vibrated = ref.drive == Drive::vibration;
  std::vector<std::string> header = {"d", "N", "l_x"};
  if (three_d) header.emplace_back("l_y");
  for (const char* h : {"r", "1-r^2"}) header.emplace_back(h);
  if (vibrated) {
    for (const char* h : {"w_f", "A_f", "S", "Gamma"}) header.emplace_back(h);
  } else {
    for (const char* h : {"T0/m", "k_B T0"}) header.emplace_back(h);
  }
  for (const char* h : {"v_min", "F", "F d", "events", "cost"}) header.emplace_back(h);

  std::vector<std::vector<std::string>> rows = {header};
  for (const auto& s : systems) {
    std::vector<std::string> row = {num(s.d), std::to_string(s.N), num(s.lx)};
    if (three_d) row.push_back(num(s.ly));
    row.push_back(num(s.r, 10));
    row.push_back(num(eps(s), 6));
    if (vibrated) {
      for (double x : {s.w_f, s.A_f, shaking_strength(s), peak_acceleration(s)}) row.push_back(num(x));
    } else {
      row.push_back(num(s.T0));
      row.push_back(num(mass(s) * s.T0));
    }
    for (double x : {s.v_min, filling(s), filling(s) * s.d}) row.push_back(num(x));
    row.push_back(num(relative_events(s, ref), 4));
    row.push_back(num(relative_cost(s, ref), 4));
    rows.push_back(std::move(row));
  }

  std::ostringstream out;
  out << "Equivalent systems (thesis ch. 5): " << ref.dimension << "D " << to_string(ref.container)
      << ", D_e = " << effective_dimension(ref) << ", drive " << to_string(ref.drive) << ", reference d = "
      << num(ref.d) << ", largest valid d = " << num(max_diameter(ref)) << "\n";
  out << "units: lengths in d_1, time in sqrt(d_1/g), T0/m in g d_1, k_B T0 in m_1 g d_1 (m = d^D m_1);\n"
         "events and cost: expected relative to the reference for the same simulated time\n"
         "(events ~ N / d; cost ~ events log2 N)\n";
  out << render(rows);
  for (const auto& s : systems)
    for (const auto& note : s.notes) out << "note: " << note << '\n';
  return out.str();
}

}  // namespace gw::studies::scaling
