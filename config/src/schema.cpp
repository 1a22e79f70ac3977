// The case schema (schema.hpp): every key with its default, range and condition, read and written
// from one table. docs/case-files.md is the reference for users.
#include "schema.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "gw/coarsegrain/models.hpp"
#include "gw/common/error.hpp"
#include "gw/continuum/closure.hpp"
#include "gw/particles/models.hpp"

namespace gw::config::schema {

// ---- Writer ---------------------------------------------------------------------------------

namespace {

/// Shortest round-trip decimal, always a TOML float ("1.0", not "1").
std::string fmt_float(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string fmt_string(std::string_view s) { return show_value(toml::value(std::string(s))); }

}  // namespace

void Writer::table(std::string_view name) { os_ << (os_.tellp() > 0 ? "\n[" : "[") << name << "]\n"; }
void Writer::comment(std::string_view text) { os_ << "# " << text << '\n'; }
void Writer::raw(std::string_view key, std::string_view text) { os_ << key << " = " << text << '\n'; }
void Writer::num(std::string_view key, double x) { raw(key, fmt_float(x)); }
void Writer::str(std::string_view key, std::string_view s) { raw(key, fmt_string(s)); }

void Writer::numbers(std::string_view key, const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt_float(v[i]);
  raw(key, out + "]");
}

void Writer::strings(std::string_view key, const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt_string(v[i]);
  raw(key, out + "]");
}

namespace {

using model::closed;
using model::non_negative;
using model::positive;
using model::Range;
Range open(double lo, double hi) { return {lo, hi, true, true}; }

// ---- reading one value: its default and its range -------------------------------------------

/// `range_text` replaces the range's own phrase in the message (empty: range.text()).
double number(Reader& r, const std::string& key, std::optional<double> fallback, const Range& range,
              const std::string& required_why = {}, const std::string& range_text = {}) {
  auto v = r.number(key);
  if (!v) {
    if (!fallback) r.fail_missing(key, required_why);
    return *fallback;
  }
  if (!range.contains(*v)) r.fail(key, range_text.empty() ? range.text() : range_text);
  return *v;
}

std::int64_t integer(Reader& r, const std::string& key, std::optional<std::int64_t> fallback, std::int64_t min) {
  auto v = r.integer(key);
  if (!v) {
    if (!fallback) r.fail_missing(key);
    return *fallback;
  }
  if (*v < min) r.fail(key, fmt::format("must be >= {}", min));
  return *v;
}

/// A string from a fixed set of choices, mapped to its enum value.
template <class E>
E choice(Reader& r, const std::string& key, std::optional<E> fallback, const std::vector<E>& options) {
  auto s = r.string(key);
  if (!s) {
    if (!fallback) r.fail_missing(key);
    return *fallback;
  }
  std::string names;
  for (E e : options) {
    if (*s == to_string(e)) return e;
    names += (names.empty() ? "\"" : ", \"") + std::string(to_string(e)) + "\"";
  }
  r.fail(key, "expected one of " + names);
}

/// A row name of `registry` read at its key (absent: `fallback`, or required).
template <class F>
const model::Row<F>& row_name(Reader& r, const model::Registry<F>& registry, std::optional<std::string> fallback) {
  auto s = r.string(registry.key());
  if (!s) {
    if (!fallback) r.fail_missing(registry.key());
    s = fallback;
  }
  const auto* row = registry.find(*s);
  if (!row) r.fail(registry.key(), "expected one of " + registry.names());
  return *row;
}

/// A model chosen at the registry's key, with every parameter of its row read, defaulted and
/// range-checked; parameters that only other rows of the registry have are refused.
template <class F>
ModelChoice read_model(Reader& r, const model::Registry<F>& registry, std::optional<std::string> fallback) {
  const auto& row = row_name(r, registry, fallback);
  const std::string table = registry.table();
  const std::string selected = fmt::format("{} = \"{}\"", registry.key(), row.name);
  auto in_row = [&](const std::string& key) {
    return std::any_of(row.parameters.begin(), row.parameters.end(), [&](const auto& p) { return p.key == key; });
  };
  std::set<std::string> foreign;
  for (const auto& other : registry.rows())
    for (const auto& p : other.parameters)
      if (!in_row(p.key) && foreign.insert(p.key).second)
        r.forbid(table + "." + p.key, registry.key(),
                 fmt::format("only allowed with {} = \"{}\", not {}", registry.key(), other.name, selected));
  ModelChoice m{row.name, {}};
  for (const auto& p : row.parameters) {
    const std::string key = table + "." + p.key;
    std::optional<double> fallback_value = p.default_value;
    if (!p.default_key.empty()) fallback_value = m.values.at(p.default_key);
    Range range = p.range;
    std::string range_text;
    if (!p.at_most_key.empty()) {
      const double bound = m.values.at(p.at_most_key);
      range.hi = std::min(range.hi, bound);
      range.hi_open = false;
      range_text = fmt::format("must be in [{}, {}.{} = {}]", range.lo, table, p.at_most_key, bound);
    }
    m.values[p.key] = number(r, key, fallback_value, range, "required for " + selected, range_text);
  }
  return m;
}

// ---- entry builders -------------------------------------------------------------------------

/// The key's name inside its table ("run.duration" -> "duration").
std::string leaf(const std::string& key) { return key.substr(key.find('.') + 1); }

/// When a key is allowed, from the keys read before it. Elsewhere it is refused
/// ("only allowed with <allowed>[, not <actual>]") and not written.
struct Only {
  std::function<bool(const Case&)> applies;  // empty: always allowed
  std::string selector;                      // the key that decides, e.g. "drive.type"
  std::string allowed;                       // e.g. "drive.type = \"thermal\""
  std::function<std::string(const Case&)> actual;  // the selector's setting, named in the refusal

  bool allows(const Case& c) const { return !applies || applies(c); }
  std::string required_why() const { return allowed.empty() ? "" : "required for " + allowed; }
  std::string why(const Case& c) const { return "only allowed with " + allowed + (actual ? ", not " + actual(c) : ""); }
  /// Reads the key when allowed; otherwise refuses it. Returns whether it was allowed.
  bool admit(Reader& r, const Case& c, const std::string& key) const {
    if (allows(c)) return true;
    r.forbid(key, selector, why(c));
    return false;
  }
};

/// Keys added after resolved cases were written are written only when they differ from their
/// default, so those cases' resolved text stays identical (checkpoint manifests compare it).
enum class Written { always, unless_default };

/// The type of the Case member S.F.
template <auto S, auto F>
using field_t = std::remove_cvref_t<decltype((std::declval<Case&>().*S).*F)>;

/// A float with a default (absent: required) and a range that may depend on earlier keys.
template <auto S, auto F>
Entry number_key(std::string key, std::optional<double> fallback, std::function<Range(const Case&)> range_of,
                 Only only = {}, Written written = Written::always) {
  Entry e;
  e.key = key;
  e.plain_number = true;
  e.default_value = fallback;
  e.read = [=](Reader& r, Case& c) {
    if (only.admit(r, c, key)) (c.*S).*F = number(r, key, fallback, range_of(c), only.required_why());
  };
  e.write = [=](Writer& w, const Case& c) {
    const double v = (c.*S).*F;
    if (!only.allows(c) || (written == Written::unless_default && fallback && v == *fallback)) return;
    w.num(leaf(key), v);
  };
  return e;
}

template <auto S, auto F>
Entry number_key(std::string key, std::optional<double> fallback, Range range, Only only = {},
                 Written written = Written::always) {
  Entry e = number_key<S, F>(std::move(key), fallback, [range](const Case&) { return range; }, std::move(only),
                             written);
  e.range = range;
  return e;
}

/// An integer with a default and the range [min, max]; `max_text` names a large max readably.
template <auto S, auto F>
Entry integer_key(std::string key, std::int64_t fallback, std::int64_t min, std::int64_t max, std::string max_text) {
  Entry e;
  e.key = key;
  e.read = [=](Reader& r, Case& c) {
    const auto v = integer(r, key, fallback, min);
    if (v > max) r.fail(key, "must be <= " + max_text);
    (c.*S).*F = static_cast<field_t<S, F>>(v);
  };
  e.write = [=](Writer& w, const Case& c) { w.integer(leaf(key), (c.*S).*F); };
  return e;
}

/// A string with a fixed set of spellings (an enum), with a default (absent: required).
template <auto S, auto F>
Entry choice_key(std::string key, std::optional<field_t<S, F>> fallback, std::vector<field_t<S, F>> options,
                 Written written = Written::always, Only only = {}) {
  using E = field_t<S, F>;
  Entry e;
  e.key = key;
  e.read = [=](Reader& r, Case& c) {
    if (only.admit(r, c, key)) (c.*S).*F = choice<E>(r, key, fallback, options);
  };
  e.write = [=](Writer& w, const Case& c) {
    const E v = (c.*S).*F;
    if (!only.allows(c)) return;
    if (written == Written::unless_default && fallback && v == *fallback) return;
    w.str(leaf(key), to_string(v));
  };
  return e;
}

/// A row of a model registry chosen by name at the registry's key, without parameters.
template <auto S, auto F, class R>
Entry row_key(const R& registry, std::optional<std::string> fallback, Only only = {}) {
  Entry e;
  e.key = registry.key();
  e.read = [&registry, fallback, only](Reader& r, Case& c) {
    if (only.admit(r, c, registry.key())) (c.*S).*F = row_name(r, registry, fallback).name;
  };
  e.write = [&registry, only](Writer& w, const Case& c) {
    if (only.allows(c)) w.str(registry.key_in_table(), (c.*S).*F);
  };
  return e;
}

/// A model and its row's parameters (one group: a row's parameters are keys of the same table).
template <auto S, auto F, class R>
Entry model_key(const R& registry, std::string fallback) {
  Entry e;
  e.key = registry.key();
  e.read = [&registry, fallback](Reader& r, Case& c) { (c.*S).*F = read_model(r, registry, fallback); };
  e.write = [&registry](Writer& w, const Case& c) { w.model(registry, (c.*S).*F); };
  return e;
}

/// A check across keys read before it (no key of its own, nothing written).
Entry check_across(std::function<void(Reader&, Case&)> check) {
  Entry e;
  e.read = std::move(check);
  return e;
}

Entry custom(std::string key, std::function<void(Reader&, Case&)> read, std::function<void(Writer&, const Case&)> write) {
  Entry e;
  e.key = std::move(key);
  e.read = std::move(read);
  e.write = std::move(write);
  return e;
}

// ---- conditions -----------------------------------------------------------------------------

std::string drive_setting(const Case& c) { return fmt::format("drive.type = \"{}\"", to_string(c.drive.type)); }

Only with_top_wall() {
  return {[](const Case& c) { return c.system.top == Top::wall; }, "system.top", "system.top = \"wall\"", {}};
}

Only with_drive(DriveType t) {
  return {[t](const Case& c) { return c.drive.type == t; }, "drive.type",
          fmt::format("drive.type = \"{}\"", to_string(t)), drive_setting};
}

Only with_initial_file() {
  return {[](const Case& c) { return c.initial.type == InitialType::file; }, "initial.type",
          "initial.type = \"file\"", {}};
}

// ---- [case] ---------------------------------------------------------------------------------

Entry case_name() {
  return custom(
      "case.name",
      [](Reader& r, Case& c) {
        c.info.name = r.string("case.name").value_or(std::filesystem::path(r.file()).stem().string());
        if (c.info.name.empty()) r.fail("case.name", "must not be empty");
        // The name is the output subdirectory: a path ("../x", "a/b") would write outside --output.
        if (!is_plain_file_name(c.info.name))
          r.fail("case.name",
                 "must be a plain file name (no '/' or '\\', not '.' or '..'): it names the output directory",
                 fmt::format("\"{}\"", c.info.name));
      },
      [](Writer& w, const Case& c) { w.str("name", c.info.name); });
}

// ---- [system] -------------------------------------------------------------------------------

std::size_t lateral_count(const Case& c) { return static_cast<std::size_t>(c.system.dimension - 1); }

Entry dimension() {
  return custom(
      "system.dimension",
      [](Reader& r, Case& c) {
        const auto dim = r.integer("system.dimension");
        if (!dim) r.fail_missing("system.dimension");
        if (*dim != 2 && *dim != 3) r.fail("system.dimension", "must be 2 or 3");
        c.system.dimension = static_cast<int>(*dim);
      },
      [](Writer& w, const Case& c) { w.integer("dimension", c.system.dimension); });
}

Entry lateral_size() {
  return custom(
      "system.lateral_size",
      [](Reader& r, Case& c) {
        const std::string shape = c.system.dimension == 2 ? "[l_x]" : "[l_x, l_y]";
        auto size = r.numbers("system.lateral_size");
        if (!size) r.fail_missing("system.lateral_size", "expected " + shape);
        if (size->size() != lateral_count(c))
          r.fail("system.lateral_size", fmt::format("expected {} entries {} for dimension {}", lateral_count(c),
                                                    shape, c.system.dimension));
        for (double l : *size)
          if (!positive().contains(l)) r.fail("system.lateral_size", "entries must be > 0");
        c.system.lateral_size = *size;
      },
      [](Writer& w, const Case& c) { w.numbers("lateral_size", c.system.lateral_size); });
}

Entry lateral_boundary() {
  return custom(
      "system.lateral_boundary",
      [](Reader& r, Case& c) {
        auto boundaries = r.strings("system.lateral_boundary");
        if (!boundaries) {
          c.system.lateral_boundary.assign(lateral_count(c), "periodic");
          return;
        }
        if (boundaries->size() != lateral_count(c))
          r.fail("system.lateral_boundary",
                 fmt::format("expected {} entries for dimension {}", lateral_count(c), c.system.dimension));
        const auto& walls = particles::wall_laws();
        for (const auto& b : *boundaries)
          if (!walls.find(b)) r.fail(walls.key(), fmt::format("\"{}\" is not one of {}", b, walls.names()));
        c.system.lateral_boundary = *boundaries;
      },
      [](Writer& w, const Case& c) { w.strings("lateral_boundary", c.system.lateral_boundary); });
}

/// n_particles and filling_layers: at least one; if both (a resolved case), they must agree.
/// F counts monolayers of the particles' own size, F = N d^(D-1) / base area (scaling::System's
/// F, thesis sec. 6.2), so N = round(F x layer sites) with layer sites = base area / d^(D-1).
/// Both are written.
Entry particle_count() {
  return custom(
      "system.n_particles",
      [](Reader& r, Case& c) {
        System& s = c.system;
        const auto n = r.integer("system.n_particles");
        const auto f = r.number("system.filling_layers");
        const double sites = s.base_area() / std::pow(s.diameter, s.dimension - 1);
        if (!n && !f)
          r.fail_missing("system.n_particles", "give exactly one of system.n_particles and system.filling_layers");
        if (n && *n < 1) r.fail("system.n_particles", "must be >= 1");
        if (n && *n > 100'000'000) r.fail("system.n_particles", "more than 1e8 particles is not a sensible run");
        if (f && !positive().contains(*f)) r.fail("system.filling_layers", "must be > 0");
        if (f) {
          const double from_f = std::round(*f * sites);
          if (from_f > 1e8) r.fail("system.filling_layers", fmt::format("gives N = {:g} > 1e8 particles", from_f));
          if (from_f < 1)
            r.fail("system.filling_layers",
                   fmt::format("gives N = round(F * base area / d^(D-1) = {}) = 0 particles", *f * sites));
          if (n && static_cast<double>(*n) != from_f)
            r.fail("system.filling_layers",
                   fmt::format("inconsistent with system.n_particles = {}: round(F * base area / d^(D-1)) = {:g}; "
                               "give only one of them",
                               *n, from_f));
          s.n_particles = static_cast<std::int64_t>(from_f);
        } else {
          s.n_particles = *n;
        }
        s.filling_layers = static_cast<double>(s.n_particles) / sites;
      },
      [](Writer& w, const Case& c) {
        w.integer("n_particles", c.system.n_particles);
        w.num("filling_layers", c.system.filling_layers);
      });
}

/// Sizes at least one diameter, and a closed box that holds N particles below close packing.
Entry system_fits() {
  return check_across([](Reader& r, Case& c) {
    const System& s = c.system;
    for (double l : s.lateral_size)
      if (l < s.diameter) r.fail("system.lateral_size", "entries must be at least system.diameter");
    if (s.top != Top::wall) return;
    if (s.height < s.diameter) r.fail("system.height", "must be at least system.diameter");
    const double phi = static_cast<double>(s.n_particles) * s.particle_volume() / (s.base_area() * s.height);
    if (phi >= close_packing(s.dimension)) {
      const std::string key = r.has("system.n_particles") ? "system.n_particles" : "system.filling_layers";
      r.fail(key, fmt::format("N = {} particles fill {:.4g} of the closed box (base {} x height {}), at or "
                              "above close packing {}",
                              s.n_particles, phi, s.base_area(), s.height, close_packing(s.dimension)));
    }
  });
}

// ---- [collision] ----------------------------------------------------------------------------

/// Older case files name the whole law in one key; say how to write it instead of "unknown key".
Entry no_collision_model() {
  return check_across([](Reader& r, Case&) {
    if (r.has("collision.model"))
      r.fail("collision.model",
             "not a key: the pair law is a normal law composed with a tangential law, give collision.normal "
             "(\"constant\", \"velocity-dependent\") and collision.tangential (\"smooth\", \"walton\"); "
             "model = \"rough\" is normal = \"constant\" with tangential = \"walton\"");
  });
}

// ---- [drive] --------------------------------------------------------------------------------

/// Vibration: exactly two of amplitude, frequency, strength (S = A^2 w^2 / (g d)); the third is
/// derived. All three are accepted if consistent (a resolved case), and all three are written.
void read_vibration(Reader& r, Case& c) {
  Drive& d = c.drive;
  const auto a = r.number("drive.amplitude");
  const auto w = r.number("drive.frequency");
  const auto st = r.number("drive.strength");
  if (a && !positive().contains(*a)) r.fail("drive.amplitude", "must be > 0");
  if (w && !positive().contains(*w)) r.fail("drive.frequency", "must be > 0");
  if (st && !positive().contains(*st)) r.fail("drive.strength", "must be > 0");
  const int given = (a ? 1 : 0) + (w ? 1 : 0) + (st ? 1 : 0);
  if (given < 2)
    r.fail_missing(!a ? "drive.amplitude" : "drive.frequency",
                   "give exactly two of drive.amplitude, drive.frequency and drive.strength");
  const double gd = c.system.gravity * c.system.diameter;
  if (a && w) {
    d.amplitude = *a;
    d.frequency = *w;
    d.strength = *a * *a * *w * *w / gd;
    if (st && std::abs(*st - d.strength) > 1e-9 * d.strength)
      r.fail("drive.strength", fmt::format("inconsistent with drive.amplitude and drive.frequency "
                                           "(A^2 w^2 / (g d) = {}); give only two of the three",
                                           d.strength));
    if (st) d.strength = *st;  // keep the written value so a resolved case reloads bit for bit
  } else if (a) {
    d.amplitude = *a;
    d.strength = *st;
    d.frequency = std::sqrt(*st * gd) / *a;
  } else {
    d.frequency = *w;
    d.strength = *st;
    d.amplitude = std::sqrt(*st * gd) / *w;
  }
}

Entry vibration() {
  return custom(
      "drive.amplitude",
      [](Reader& r, Case& c) {
        if (c.drive.type == DriveType::vibration) return read_vibration(r, c);
        for (const char* k : {"drive.amplitude", "drive.frequency", "drive.strength"})
          r.forbid(k, "drive.type", with_drive(DriveType::vibration).why(c));
      },
      [](Writer& w, const Case& c) {
        if (c.drive.type != DriveType::vibration) return;
        w.num("amplitude", c.drive.amplitude);
        w.num("frequency", c.drive.frequency);
        w.num("strength", c.drive.strength);
      });
}

// ---- [initial] ------------------------------------------------------------------------------

/// Relative to the case file's directory (for a --set value too); written as an absolute path.
Entry initial_file() {
  return custom(
      "initial.file",
      [](Reader& r, Case& c) {
        if (!with_initial_file().admit(r, c, "initial.file")) return;
        auto f = r.string("initial.file");
        if (!f) r.fail_missing("initial.file", with_initial_file().required_why());
        if (f->empty()) r.fail("initial.file", "must not be empty");
        std::filesystem::path p(*f);
        if (p.is_relative()) p = std::filesystem::absolute(r.file()).parent_path() / p;
        c.initial.file = p.lexically_normal().string();
      },
      [](Writer& w, const Case& c) {
        if (c.initial.type == InitialType::file) w.str("file", c.initial.file);
      });
}

/// The initial lattice bed must fit below the lid.
Entry lattice_fits() {
  return check_across([](Reader& r, Case& c) {
    const System& s = c.system;
    if (c.initial.type != InitialType::lattice || s.top != Top::wall) return;
    const double bed = static_cast<double>(s.n_particles) * s.particle_volume() / (s.base_area() * c.initial.packing);
    if (bed > s.height)
      r.fail("initial.packing",
             fmt::format("a lattice bed of {} particles at this packing is {:.4g} high, above system.height = {}",
                         s.n_particles, bed, s.height),
             fmt::format("{}", c.initial.packing));
  });
}

// ---- [run] ----------------------------------------------------------------------------------

Entry samples_fit() {
  return check_across([](Reader& r, Case& c) {
    if (c.run.sample_interval > c.run.duration)
      r.fail(r.has("run.sample_interval") ? "run.sample_interval" : "run.duration",
             fmt::format("run.sample_interval = {} must not exceed run.duration = {}", c.run.sample_interval,
                         c.run.duration));
  });
}

/// run.sample_phase (fraction of the drive period): only with a vibration drive, and then the
/// sample interval must be k T or T / k (k = 1, 2, ...; to 1e-6 relative), so that the phase
/// recurs at every sample or at every k-th one. The engine uses that multiple of T exactly.
void read_sample_phase(Reader& r, Case& c) {
  const std::string key = "run.sample_phase";
  if (!with_drive(DriveType::vibration).admit(r, c, key) || !r.has(key)) return;
  Run& run = c.run;
  run.sample_phase = *r.number(key);
  if (!Range{0, 1, false, true}.contains(run.sample_phase))
    r.fail(key, "must be in [0, 1) (a fraction of the drive period)");
  const double period = 2 * std::numbers::pi / c.drive.frequency;
  const double q = run.sample_interval / period;
  const double k = q >= 1 ? std::round(q) : std::round(1 / q);
  const double snapped = q >= 1 ? k * period : period / k;
  if (!(std::abs(run.sample_interval - snapped) <= 1e-6 * snapped))
    r.fail(r.has("run.sample_interval") ? "run.sample_interval" : key,
           fmt::format("with run.sample_phase, run.sample_interval = {} must be a multiple k T or a fraction T / k "
                       "(k = 1, 2, ...) of the drive period T = 2 pi / drive.frequency = {:.12g} (to 1e-6), so that "
                       "the samples stay at the phase; it is {:.6g} T",
                       run.sample_interval, period, q));
}

Entry sample_phase() {
  return custom("run.sample_phase", read_sample_phase, [](Writer& w, const Case& c) {
    if (c.run.sample_phase >= 0) w.num("sample_phase", c.run.sample_phase);
  });
}

Entry seed() {
  return custom(
      "run.seed", [](Reader& r, Case& c) { c.run.seed = r.unsigned_integer("run.seed").value_or(1); },
      [](Writer& w, const Case& c) { w.unsigned_integer("seed", c.run.seed); });
}

Entry trajectory_units() {
  return custom(
      "run.trajectory_units",
      [](Reader& r, Case& c) {
        c.run.trajectory_units = r.string("run.trajectory_units").value_or("reduced");
        if (c.run.trajectory_units != "reduced" && c.run.trajectory_units != "none")
          r.fail("run.trajectory_units", "expected one of \"reduced\", \"none\"");
      },
      [](Writer& w, const Case& c) {
        // Written::unless_default (see there).
        if (c.run.trajectory_units != "reduced") w.str("trajectory_units", c.run.trajectory_units);
      });
}

// ---- [coarsegrain] --------------------------------------------------------------------------

/// coarsegrain.phase_bins: only with a vibration drive. The bins must be filled alike by the
/// samples, so a phase-resolved run samples stroboscopically (run.sample_phase) every T / K with K a
/// multiple of the bins: every bin then holds K / phase_bins phases at the same offsets, and the
/// continuum is averaged at exactly those phases. A sample on a bin edge would be assigned by
/// round-off, so the sample phase must not put one there (its midpoints: sample_phase = 1 / (2 K)).
/// Without sample_phase the samples sit at phases j * sample_interval / T, which for an interval of
/// T / K put them on the edges, and for any other interval fill the bins unevenly.
void read_phase_bins(Reader& r, Case& c) {
  const std::string key = "coarsegrain.phase_bins";
  if (!with_drive(DriveType::vibration).admit(r, c, key) || !r.has(key)) return;
  const std::int64_t bins = integer(r, key, 0, 0);
  if (bins > 1000) r.fail(key, "must be <= 1000");
  c.coarsegrain.phase_bins = static_cast<int>(bins);
  if (bins == 0) return;
  const Run& run = c.run;
  const double period = 2 * std::numbers::pi / c.drive.frequency;
  if (run.sample_phase < 0)
    r.fail(key, fmt::format("phase bins need stroboscopic samples spread evenly over the drive period: set "
                            "run.sample_phase and run.sample_interval = T / K with K a multiple of {} (T = 2 pi / "
                            "drive.frequency = {:.12g}; e.g. K = {}: run.sample_interval = {:.17g}, "
                            "run.sample_phase = {:.17g}, the midpoints of the K phases)",
                            bins, period, 4 * bins, period / static_cast<double>(4 * bins),
                            1.0 / static_cast<double>(8 * bins)));
  const double q = run.sample_interval / period;  // read_sample_phase made it k or 1 / k
  const auto K = static_cast<std::int64_t>(std::llround(1 / q));
  if (q >= 1 || K % bins != 0)
    r.fail(key, fmt::format("run.sample_interval = {} is {} of the drive period: the samples fall on {} phase(s) "
                            "per period, which must be a multiple of the {} phase bins so that every bin holds "
                            "the same number (run.sample_interval = T / K with K = {}, {}, ...)",
                            run.sample_interval, q >= 1 ? fmt::format("{:.6g} times", q) : fmt::format("1/{}", K),
                            q >= 1 ? std::int64_t{1} : K, bins, bins, 2 * bins));
  const double offset = run.sample_phase * static_cast<double>(K);
  if (std::abs(offset - std::round(offset)) < 1e-6)
    r.fail(key, fmt::format("run.sample_phase = {} puts samples on the edges of the phase bins (each sample's bin "
                            "would be decided by round-off); use a phase between two edges, e.g. the midpoints "
                            "run.sample_phase = {:.6g}",
                            run.sample_phase, 0.5 / static_cast<double>(K)));
}

Entry phase_bins() {
  return custom("coarsegrain.phase_bins", read_phase_bins, [](Writer& w, const Case& c) {
    // Written::unless_default: resolved cases without phase bins keep their text.
    if (c.coarsegrain.phase_bins > 0) w.integer("phase_bins", c.coarsegrain.phase_bins);
  });
}

// ---- [continuum] ----------------------------------------------------------------------------

Entry closures() {
  return custom(
      "continuum.closures",
      [](Reader& r, Case& c) {
        auto& list = c.continuum.closures;
        const auto& rows = continuum::closure_registry();
        if (auto given = r.strings("continuum.closures")) {
          if (given->empty()) r.fail("continuum.closures", "must name at least one closure");
          list = *given;
        }
        // ["all"]: every registered set with a form in this dimension, in registry order.
        if (list.size() == 1 && list.front() == "all") {
          list.clear();
          for (const auto& k : rows)
            if (std::find(k.dimensions.begin(), k.dimensions.end(), c.system.dimension) != k.dimensions.end())
              list.push_back(k.name);
        }
        std::string names;
        for (const auto& k : rows) names += (names.empty() ? "\"" : ", \"") + k.name + "\"";
        for (std::size_t i = 0; i < list.size(); ++i) {
          const auto& name = list[i];
          const auto info = std::find_if(rows.begin(), rows.end(), [&](const auto& k) { return k.name == name; });
          if (info == rows.end())
            r.fail("continuum.closures", fmt::format("unknown closure \"{}\" (known: {})", name, names));
          if (std::find(info->dimensions.begin(), info->dimensions.end(), c.system.dimension) == info->dimensions.end())
            r.fail("continuum.closures", fmt::format("closure \"{}\" has no {}D form (system.dimension = {})", name,
                                                     c.system.dimension, c.system.dimension));
          for (std::size_t j = 0; j < i; ++j)
            if (list[j] == name) r.fail("continuum.closures", fmt::format("closure \"{}\" listed twice", name));
        }
      },
      [](Writer& w, const Case& c) { w.strings("closures", c.continuum.closures); });
}

/// Defaults to the particles' restitution; a different value is a deliberately different model
/// (sensitivity studies, and the test that proves the agreement check can fail). Written only
/// when it differs: absent, it follows collision.restitution, so a resolved case re-run with
/// --set collision.restitution=... keeps particles and continuum consistent.
Entry continuum_restitution() {
  return custom(
      "continuum.restitution",
      [](Reader& r, Case& c) {
        c.continuum.restitution = number(r, "continuum.restitution", c.collision.restitution, closed(0, 1));
      },
      [](Writer& w, const Case& c) {
        if (c.continuum.restitution != c.collision.restitution) w.num("restitution", c.continuum.restitution);
      });
}

// ---- [check] --------------------------------------------------------------------------------

Range packing_below_close_packing(const Case& c) { return open(0, close_packing(c.system.dimension)); }

Entry tolerances() {
  return custom(
      "check.<field>",
      [](Reader& r, Case& c) {
        for (auto field : check_fields()) {
          const std::string base = "check." + std::string(field);
          r.table_keys(base);  // marks the table; an unknown sub-key is reported by check_all_used
          Tolerance t;
          for (auto [name, slot] : {std::pair{".dense", &t.dense}, std::pair{".dilute", &t.dilute}}) {
            if (auto v = r.number(base + name)) {
              if (!non_negative().contains(*v)) r.fail(base + name, "must be >= 0");
              *slot = *v;
            }
          }
          if (t.dense || t.dilute) c.check.fields[std::string(field)] = t;
        }
      },
      [](Writer& w, const Case& c) {
        for (const auto& [field, tol] : c.check.fields) {
          if (!tol.dense && !tol.dilute) continue;
          w.table("check." + field);
          if (tol.dense) w.num("dense", *tol.dense);
          if (tol.dilute) w.num("dilute", *tol.dilute);
        }
      });
}

std::vector<Table> make_tables() {
  using C = Case;
  const auto& normal = particles::normal_laws();
  const auto& tangential = particles::tangential_laws();
  return {
      {"case",
       {case_name(),
        custom(
            "case.description",
            [](Reader& r, Case& c) { c.info.description = r.string("case.description").value_or(""); },
            [](Writer& w, const Case& c) { w.str("description", c.info.description); }),
        custom(
            "case.check", [](Reader& r, Case& c) { c.info.check = r.boolean("case.check").value_or(false); },
            [](Writer& w, const Case& c) { w.boolean("check", c.info.check); })}},
      {"system",
       {dimension(), lateral_size(), lateral_boundary(),
        number_key<&C::system, &System::wall_restitution>("system.wall_restitution", 1.0, closed(0, 1)),
        choice_key<&C::system, &System::top>("system.top", Top::open, {Top::open, Top::wall}),
        number_key<&C::system, &System::height>("system.height", std::nullopt, positive(), with_top_wall()),
        // The diameter before the particle count: F counts layers of the particles' own size.
        number_key<&C::system, &System::diameter>("system.diameter", 1.0, positive()), particle_count(),
        number_key<&C::system, &System::mass>("system.mass", 1.0, positive()),
        number_key<&C::system, &System::gravity>("system.gravity", 1.0, positive()), system_fits()}},
      {"collision",
       {no_collision_model(),
        number_key<&C::collision, &Collision::restitution>("collision.restitution", std::nullopt, closed(0, 1)),
        model_key<&C::collision, &Collision::normal>(normal, "constant"),
        model_key<&C::collision, &Collision::tangential>(tangential, "smooth"),
        number_key<&C::collision, &Collision::tc>("collision.tc", 0.0, non_negative()),
        number_key<&C::collision, &Collision::v_min>("collision.v_min", 0.0, non_negative()),
        // Written only when on: resolved cases of runs without it stay as they were.
        custom(
            "collision.wall_tc",
            [](Reader& r, Case& c) { c.collision.wall_tc = r.boolean("collision.wall_tc").value_or(false); },
            [](Writer& w, const Case& c) {
              if (c.collision.wall_tc) w.boolean("wall_tc", true);
            }),
        number_key<&C::collision, &Collision::wall_restitution_floor>("collision.wall_restitution_floor", 1.0,
                                                                       closed(0, 1)),
        number_key<&C::collision, &Collision::wall_restitution_lid>("collision.wall_restitution_lid", 1.0,
                                                                     closed(0, 1), with_top_wall(),
                                                                     Written::unless_default)}},
      {"drive",
       {choice_key<&C::drive, &Drive::type>("drive.type", std::nullopt,
                                            {DriveType::thermal, DriveType::vibration, DriveType::none}),
        number_key<&C::drive, &Drive::temperature>("drive.temperature", std::nullopt, positive(),
                                                   with_drive(DriveType::thermal)),
        row_key<&C::drive, &Drive::shape>(particles::drive_shapes(), std::nullopt, with_drive(DriveType::vibration)),
        vibration()}},
      {"initial",
       {choice_key<&C::initial, &Initial::type>("initial.type", InitialType::lattice,
                                                {InitialType::lattice, InitialType::file}),
        number_key<&C::initial, &Initial::packing>("initial.packing", 0.3, packing_below_close_packing),
        number_key<&C::initial, &Initial::temperature>("initial.temperature", 1.0, positive()), initial_file(),
        lattice_fits()}},
      {"run",
       {number_key<&C::run, &Run::equilibration>("run.equilibration", 1000.0, non_negative()),
        number_key<&C::run, &Run::duration>("run.duration", std::nullopt, positive()),
        number_key<&C::run, &Run::long_duration>("run.long_duration", 1e5, positive()),
        number_key<&C::run, &Run::sample_interval>("run.sample_interval", 1.0, positive()), samples_fit(),
        sample_phase(), seed(),
        number_key<&C::run, &Run::checkpoint_interval>("run.checkpoint_interval", 300.0, non_negative()),
        number_key<&C::run, &Run::trajectory_interval>("run.trajectory_interval", 0.0, non_negative()),
        trajectory_units()}},
      {"coarsegrain",
       {row_key<&C::coarsegrain, &Coarsegrain::kernel>(coarsegrain::kernels(), "heaviside"),
        number_key<&C::coarsegrain, &Coarsegrain::width>("coarsegrain.width", 1.0, positive()),
        number_key<&C::coarsegrain, &Coarsegrain::bin_width>("coarsegrain.bin_width", 1.0, positive()),
        number_key<&C::coarsegrain, &Coarsegrain::z_max>("coarsegrain.z_max", 0.0, non_negative()),
        integer_key<&C::coarsegrain, &Coarsegrain::blocks>("coarsegrain.blocks", 0, 0, 1'000'000, "1000000"),
        phase_bins()}},
      {"continuum",
       {closures(),
        // The steady solver's own limit (continuum/src/steady.cpp): refused here, with the key's
        // name, instead of after the case was accepted.
        integer_key<&C::continuum, &Continuum::cells>("continuum.cells", 1000, 10, 10'000'000, "1e7"),
        number_key<&C::continuum, &Continuum::prandtl>("continuum.prandtl", 1.0, positive()),
        continuum_restitution(),
        choice_key<&C::continuum, &Continuum::wall>("continuum.wall", ContinuumWall::dirichlet,
                                                    {ContinuumWall::dirichlet, ContinuumWall::temperature_jump},
                                                    Written::unless_default, with_drive(DriveType::thermal)),
        choice_key<&C::continuum, &Continuum::wall_offset>("continuum.wall_offset", WallOffset::wall,
                                                           {WallOffset::wall, WallOffset::centres},
                                                           Written::unless_default),
        choice_key<&C::continuum, &Continuum::floor>("continuum.floor", ContinuumFloor::collisions,
                                                     {ContinuumFloor::saw_tooth, ContinuumFloor::collisions},
                                                     Written::unless_default, with_drive(DriveType::vibration)),
        choice_key<&C::continuum, &Continuum::rough_pairs>(
            "continuum.rough_pairs", RoughPairs::effective_restitution,
            {RoughPairs::effective_restitution, RoughPairs::normal_only}, Written::unless_default)}},
      {"check",
       {number_key<&C::check, &Check::wall_layer>("check.wall_layer", 1.0, non_negative()),
        number_key<&C::check, &Check::dense_threshold>("check.dense_threshold", 0.3, packing_below_close_packing),
        number_key<&C::check, &Check::min_packing>(
            "check.min_packing", 0.01, [](const Case& c) { return closed(0, close_packing(c.system.dimension)); }),
        number_key<&C::check, &Check::convection_window>("check.convection_window", 0.0, non_negative(),
                                                         with_drive(DriveType::vibration), Written::unless_default),
        check_across([](Reader& r, Case& c) {
          if (c.check.min_packing > c.check.dense_threshold)
            r.fail("check.min_packing", "must not exceed check.dense_threshold");
        }),
        choice_key<&C::check, &Check::basis>("check.basis", CheckBasis::measured_gap,
                                             {CheckBasis::measured_gap, CheckBasis::agreement},
                                             Written::unless_default),
        tolerances()}},
  };
}

}  // namespace

const std::vector<Table>& tables() {
  static const std::vector<Table> t = make_tables();
  return t;
}

}  // namespace gw::config::schema
