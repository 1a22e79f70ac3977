#include "gw/config/reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <sstream>

#include "gw/common/error.hpp"
#include "gw/common/log.hpp"

namespace gw::config {

namespace {

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::vector<std::string> sorted_keys(const toml::table& t) {
  std::vector<std::string> keys;
  keys.reserve(t.size());
  for (const auto& [k, v] : t) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  return keys;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// Edit distances below this make `key` a likely misspelling of another key.
std::size_t suggestion_distance(const std::string& key) { return std::max<std::size_t>(2, key.size() / 4) + 1; }

bool valid_key_part(const std::string& part) {
  return !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

/// VALUE of --set as TOML ("7", "[5.0]", "\"rough\""), else the raw text as a string.
toml::value parse_override_value(const std::string& text) {
  try {
    std::istringstream in("v = " + text + "\n");
    const auto doc = toml::parse(in, "--set");
    if (doc.is_table() && doc.as_table().size() == 1 && doc.as_table().count("v") == 1) {
      return doc.as_table().at("v");
    }
  } catch (const std::exception&) {
    // Not a TOML value: fall through to a plain string (bare words like `rough`).
  }
  return toml::value(text);
}

/// The source text of an integer value ("18446744073709551615", "-3", "0xff", "1_000"), or
/// nothing for a value not read from text. The parser saturates literals beyond the int64 range,
/// so only the text holds their value.
std::optional<std::string> integer_literal(const toml::value& v) {
  const auto loc = v.location();
  const std::string& line = loc.line_str();
  if (loc.column() < 1 || loc.column() - 1 + std::size_t{loc.region()} > line.size()) return std::nullopt;
  std::string text = line.substr(loc.column() - 1, loc.region());
  const bool looks_integer = !text.empty() && std::all_of(text.begin(), text.end(), [](char ch) {
    return std::isxdigit(static_cast<unsigned char>(ch)) || ch == '_' || ch == '+' || ch == '-' || ch == 'x' ||
           ch == 'o';
  });
  if (!looks_integer) return std::nullopt;
  return text;
}

}  // namespace

std::string show_value(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean: return v.as_boolean() ? "true" : "false";
    case toml::value_t::integer: return integer_literal(v).value_or(fmt::format("{}", v.as_integer()));
    case toml::value_t::floating: {
      // Shortest text that reads back to the same double, kept recognisable as a float.
      std::string s = fmt::format("{}", v.as_floating());
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
      return s;
    }
    case toml::value_t::string: return quote(v.as_string().str);
    case toml::value_t::array: {
      std::string out = "[";
      bool first = true;
      for (const auto& e : v.as_array()) {
        out += (first ? "" : ", ") + show_value(e);
        first = false;
      }
      return out + "]";
    }
    case toml::value_t::table: {
      std::string out = "{";
      bool first = true;
      const auto& t = v.as_table();
      for (const auto& k : sorted_keys(t)) {
        out += (first ? "" : ", ") + k + " = " + show_value(t.at(k));
        first = false;
      }
      return out + "}";
    }
    default: {
      std::ostringstream os;
      os << v;
      return os.str();
    }
  }
}

void apply_overrides(toml::value& root, const std::vector<std::string>& sets, const std::string& file,
                     std::map<std::string, std::string>& origins) {
  for (const auto& set : sets) {
    const auto eq = set.find('=');
    const std::string key = eq == std::string::npos ? set : set.substr(0, eq);
    const auto parts = split_key(key);
    if (eq == std::string::npos || !std::all_of(parts.begin(), parts.end(), valid_key_part)) {
      throw InputError(fmt::format("{}: --set '{}': expected KEY=VALUE with a dotted KEY such as "
                                   "collision.restitution=0.9",
                                   file, set));
    }
    const std::string origin = "--set " + set;
    toml::value* table = &root;
    std::string path;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      path = join(path, parts[i]);
      auto& t = table->as_table();
      auto it = t.find(parts[i]);
      if (it == t.end()) {
        it = t.emplace(parts[i], toml::table{}).first;
      } else if (!it->second.is_table()) {
        throw InputError(fmt::format("{}: key '{}' = {} (from {}): expected a table", file, path,
                                     show_value(it->second), origin));
      }
      table = &it->second;
    }
    table->as_table()[parts.back()] = parse_override_value(set.substr(eq + 1));
    origins[key] = origin;
  }
}

Reader::Reader(toml::value root, std::string file, std::map<std::string, std::string> origins)
    : root_(std::move(root)), file_(std::move(file)), origins_(std::move(origins)) {}

const toml::value* Reader::find(const std::string& key) const {
  const toml::value* v = &root_;
  std::string path;
  for (const auto& part : split_key(key)) {
    if (!v->is_table()) fail(path, "expected a table");
    const auto& t = v->as_table();
    auto it = t.find(part);
    if (it == t.end()) return nullptr;
    path = join(path, part);
    v = &it->second;
  }
  return v;
}

void Reader::mark(const std::string& key) {
  known_.insert(key);
  std::string path;
  for (const auto& part : split_key(key)) {
    path = join(path, part);
    used_.insert(path);
  }
}

bool Reader::has(const std::string& key) const { return find(key) != nullptr; }

std::string Reader::origin(const std::string& key) const {
  // An override of a whole table (--set check.temperature={dense=0.1}) covers its keys.
  std::string path;
  std::string found;
  for (const auto& part : split_key(key)) {
    path = join(path, part);
    if (auto it = origins_.find(path); it != origins_.end()) found = it->second;
  }
  return found;
}

void Reader::fail(const std::string& key, const std::string& what, const std::string& default_text) const {
  const toml::value* v = key.empty() ? &root_ : find(key);
  const std::string from = origin(key);
  const std::string shown = v                       ? " = " + show_value(*v)
                            : default_text.empty() ? std::string()
                                                   : " = " + default_text + " (default)";
  throw InputError(fmt::format("{}: key '{}'{}{}: {}", file_, key, shown,
                               from.empty() ? "" : " (from " + from + ")", what));
}

void Reader::fail_missing(const std::string& key, const std::string& what) const {
  std::string msg = fmt::format("{}: missing required key '{}'{}", file_, key, what.empty() ? "" : ": " + what);
  // A misspelling of the key is the likely cause: name it, as check_all_used would have.
  for (const auto& unknown : unread_keys())
    if (edit_distance(unknown, key) < suggestion_distance(unknown)) msg += "\n" + unknown_key_line(unknown, key);
  throw InputError(msg);
}

std::optional<double> Reader::number(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return std::nullopt;
  if (v->is_integer()) return static_cast<double>(v->as_integer());
  if (v->is_floating()) return v->as_floating();
  fail(key, "expected a number");
}

std::optional<std::int64_t> Reader::integer(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return std::nullopt;
  if (v->is_integer()) return v->as_integer();
  fail(key, "expected an integer");
}

std::optional<std::uint64_t> Reader::unsigned_integer(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return std::nullopt;
  if (!v->is_integer()) fail(key, "expected an integer");
  const auto literal = integer_literal(*v);
  if (!literal) {  // built in code, not parsed: within int64
    if (v->as_integer() < 0) fail(key, "must be >= 0");
    return static_cast<std::uint64_t>(v->as_integer());
  }
  std::string digits;
  for (char ch : *literal)
    if (ch != '_' && ch != '+') digits += ch;
  if (digits.front() == '-') {
    if (v->as_integer() != 0) fail(key, "must be >= 0");
    return 0;  // -0
  }
  int base = 10;
  if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'o' || digits[1] == 'b')) {
    base = digits[1] == 'x' ? 16 : digits[1] == 'o' ? 8 : 2;
    digits.erase(0, 2);
  }
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value, base);
  if (ec == std::errc::result_out_of_range) fail(key, "must be <= 18446744073709551615 (2^64 - 1)");
  if (ec != std::errc() || end != digits.data() + digits.size()) fail(key, "expected an integer");
  return value;
}

std::optional<bool> Reader::boolean(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return std::nullopt;
  if (v->is_boolean()) return v->as_boolean();
  fail(key, "expected true or false");
}

std::optional<std::string> Reader::string(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return std::nullopt;
  if (v->is_string()) return v->as_string().str;
  fail(key, "expected a string");
}

std::optional<std::vector<double>> Reader::numbers(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return std::nullopt;
  if (!v->is_array()) fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const auto& e : v->as_array()) {
    if (e.is_integer()) {
      out.push_back(static_cast<double>(e.as_integer()));
    } else if (e.is_floating()) {
      out.push_back(e.as_floating());
    } else {
      fail(key, "expected an array of numbers");
    }
  }
  return out;
}

std::optional<std::vector<std::string>> Reader::strings(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return std::nullopt;
  if (!v->is_array()) fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& e : v->as_array()) {
    if (!e.is_string()) fail(key, "expected an array of strings");
    out.push_back(e.as_string().str);
  }
  return out;
}

std::vector<std::string> Reader::table_keys(const std::string& key) {
  mark(key);
  const auto* v = find(key);
  if (!v) return {};
  if (!v->is_table()) fail(key, "expected a table");
  return sorted_keys(v->as_table());
}

void Reader::forbid(const std::string& key, const std::string& selector, const std::string& why) {
  mark(key);
  if (!has(key)) return;
  if (!origin(selector).empty() && origin(key).empty()) {
    log::info("{}: ignoring key '{}' = {}: {} ({})", file_, key, show_value(*find(key)), why,
              origin(selector));
    return;
  }
  fail(key, why);
}

std::vector<std::string> Reader::unread_keys() const {
  std::vector<std::string> unknown;
  // Depth-first over the document; an unread table is reported as one key, not per entry.
  auto walk = [&](auto&& self, const toml::value& v, const std::string& prefix) -> void {
    const auto& t = v.as_table();
    for (const auto& k : sorted_keys(t)) {
      const std::string full = join(prefix, k);
      if (used_.count(full) == 0) {
        unknown.push_back(full);
      } else if (t.at(k).is_table()) {
        self(self, t.at(k), full);
      }
    }
  };
  if (root_.is_table()) walk(walk, root_, "");
  return unknown;
}

std::string Reader::unknown_key_line(const std::string& key, const std::string& suggestion) const {
  std::string from = origin(key);
  for (const auto& [k, o] : origins_) {  // --set nonsense.key=1 created the unknown table
    if (from.empty() && k.rfind(key + ".", 0) == 0) from = o;
  }
  std::string notes = from.empty() ? "" : "from " + from;
  if (!suggestion.empty()) notes += (notes.empty() ? "did you mean '" : "; did you mean '") + suggestion + "'?";
  return fmt::format("{}: unknown key '{}' = {}{}", file_, key, show_value(*find(key)),
                     notes.empty() ? "" : " (" + notes + ")");
}

void Reader::check_all_used() const {
  std::string msg;
  for (const auto& key : unread_keys()) {
    std::string hint;
    std::size_t best = suggestion_distance(key);
    for (const auto& candidate : known_) {
      const auto d = edit_distance(key, candidate);
      if (d < best) {
        best = d;
        hint = candidate;
      }
    }
    msg += (msg.empty() ? "" : "\n") + unknown_key_line(key, hint);
  }
  if (!msg.empty()) throw InputError(msg);
}

}  // namespace gw::config
