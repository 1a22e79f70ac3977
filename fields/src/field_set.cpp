// In-memory field sets: grid helpers and consistency checks (no I/O here).
#include <cmath>
#include <set>
#include <string>

#include "gw/common/error.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::fields {
namespace {

std::vector<double> centres_of(const std::vector<double>& edges) {
  std::vector<double> c;
  if (edges.size() < 2) return c;
  c.reserve(edges.size() - 1);
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) c.push_back(0.5 * (edges[i] + edges[i + 1]));
  return c;
}

std::vector<double> uniform_edges(double a, double b, std::size_t n, const char* axis) {
  if (n == 0) throw Error(std::string("uniform grid: ") + axis + " needs at least one cell");
  if (!(std::isfinite(a) && std::isfinite(b) && b > a)) {
    throw Error(std::string("uniform grid: ") + axis + " range [" + std::to_string(a) + ", " +
                std::to_string(b) + "] is empty or not finite");
  }
  std::vector<double> e(n + 1);
  // a + (b - a) * i / n rather than repeated addition: no drift, and the last edge is exactly b.
  for (std::size_t i = 0; i <= n; ++i) {
    e[i] = a + (b - a) * static_cast<double>(i) / static_cast<double>(n);
  }
  e[n] = b;
  return e;
}

void check_edges(const std::vector<double>& edges, const char* axis) {
  const std::string name = std::string(axis) + "_edges";
  if (edges.size() < 2) {
    throw Error("grid: " + name + " has " + std::to_string(edges.size()) +
                " entries; need at least 2 (one cell)");
  }
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (!std::isfinite(edges[i])) {
      throw Error("grid: " + name + "[" + std::to_string(i) + "] is not finite");
    }
    if (i > 0 && !(edges[i] > edges[i - 1])) {
      throw Error("grid: " + name + " not strictly increasing at index " + std::to_string(i) +
                  " (" + std::to_string(edges[i - 1]) + " then " + std::to_string(edges[i]) + ")");
    }
  }
}

void check_sizes(const Field& f, std::size_t n) {
  const std::string where = "field '" + f.name + "': ";
  if (f.value.size() != n) {
    throw Error(where + "value has " + std::to_string(f.value.size()) + " entries, grid has " +
                std::to_string(n) + " cells");
  }
  if (!f.error.empty() && f.error.size() != n) {
    throw Error(where + "error has " + std::to_string(f.error.size()) + " entries, value has " +
                std::to_string(n));
  }
  if (!f.count.empty() && f.count.size() != n) {
    throw Error(where + "count has " + std::to_string(f.count.size()) + " entries, value has " +
                std::to_string(n));
  }
}

void check_contents(const Field& f) {
  const std::string where = "field '" + f.name + "': ";
  for (std::size_t i = 0; i < f.error.size(); ++i) {
    // NaN marks "unknown" (e.g. an empty cell); a negative standard error is a bug.
    if (f.error[i] < 0) throw Error(where + "error[" + std::to_string(i) + "] is negative");
  }
  for (std::size_t i = 0; i < f.count.size(); ++i) {
    if (f.count[i] < 0) throw Error(where + "count[" + std::to_string(i) + "] is negative");
  }
}

}  // namespace

bool is_valid_field_name(const std::string& name) {
  if (name.empty() || name.front() == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.' || c == '+';
    if (!ok) return false;
  }
  return true;
}

std::vector<double> Grid::z_centres() const { return centres_of(z_edges); }
std::vector<double> Grid::x_centres() const { return centres_of(x_edges); }

Grid Grid::uniform_1d(double z0, double z1, std::size_t n) {
  return Grid{uniform_edges(z0, z1, n, "z"), {}};
}

Grid Grid::uniform_2d(double x0, double x1, std::size_t nx, double z0, double z1,
                      std::size_t nz) {
  return Grid{uniform_edges(z0, z1, nz, "z"), uniform_edges(x0, x1, nx, "x")};
}

Field& FieldSet::add(Field f) {
  if (!is_valid_field_name(f.name)) throw Error("invalid field name '" + f.name + "'");
  if (find(f.name)) throw Error("field '" + f.name + "' already exists in the field set");
  check_sizes(f, grid.size());
  fields.push_back(std::move(f));
  return fields.back();
}

const Field* FieldSet::find(const std::string& name) const {
  for (const Field& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

Field* FieldSet::find(const std::string& name) {
  return const_cast<Field*>(static_cast<const FieldSet&>(*this).find(name));
}

const Field& FieldSet::at(const std::string& name) const {
  if (const Field* f = find(name)) return *f;
  std::string have;
  for (const Field& f : fields) {
    if (!have.empty()) have += ", ";
    have += f.name;
  }
  throw Error("no field '" + name + "' in the field set (have: " + (have.empty() ? "none" : have) +
              ")");
}

void FieldSet::validate() const {
  check_edges(grid.z_edges, "z");
  if (!grid.x_edges.empty()) check_edges(grid.x_edges, "x");
  std::set<std::string> seen;
  for (const Field& f : fields) {
    if (!is_valid_field_name(f.name)) throw Error("invalid field name '" + f.name + "'");
    if (!seen.insert(f.name).second) throw Error("field '" + f.name + "' appears twice");
    check_sizes(f, grid.size());
    check_contents(f);
  }
  for (const auto& [key, value] : metadata) {
    if (key.empty()) throw Error("metadata: empty key");
  }
}

}  // namespace gw::fields
