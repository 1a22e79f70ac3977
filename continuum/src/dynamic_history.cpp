// The record of a fixed-duration dynamic run and its files (history.hpp, docs/continuum-dynamic.md).
#include "gw/continuum/history.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <variant>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/fields/hdf5.hpp"

namespace gw::continuum {
namespace h5 = gw::fields::h5;
namespace {

constexpr const char* kHistoryFormat = "gw-continuum-dynamic";
constexpr const char* kCheckpointFormat = "gw-continuum-dynamic-checkpoint";
constexpr std::int64_t kFormatVersion = 1;

/// The time-series columns except `steps` (an integer, stored apart), as members of HistoryRow.
struct Column {
  const char* name;
  double HistoryRow::*member;
};
const std::vector<Column>& double_columns() {
  static const std::vector<Column> columns{
      {"t", &HistoryRow::t},
      {"z_cm", &HistoryRow::centre_of_mass},
      {"total_energy", &HistoryRow::total_energy},
      {"kinetic", &HistoryRow::kinetic},
      {"internal", &HistoryRow::internal},
      {"potential", &HistoryRow::potential},
      {"wall_heat_flux", &HistoryRow::wall_heat_flux},
      {"wall_heat_in", &HistoryRow::wall_heat_in},
      {"dissipation", &HistoryRow::dissipation},
      {"dissipated", &HistoryRow::dissipated},
      {"max_mach", &HistoryRow::max_mach},
      {"free_surface", &HistoryRow::free_surface},
      {"mass_on_grid", &HistoryRow::mass_on_grid},
      {"mass_above_grid", &HistoryRow::mass_above_grid},
  };
  return columns;
}

/// Shortest text that reads back to the same double.
std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}


/// The provenance as '#' lines (the case's TOML one line each).
std::string provenance_comment(const gw::Provenance& p) {
  std::ostringstream os;
  os << "# " << p.source << " time series of " << p.case_name << ", written by " << p.program << " " << p.version
     << " (" << p.git_commit << ") at " << p.created << "\n";
  os << "# command line: " << p.command_line << "\n";
  os << "# resolved case:\n";
  std::istringstream toml(p.case_toml);
  for (std::string line; std::getline(toml, line);) os << "#   " << line << "\n";
  return os.str();
}

}  // namespace

const std::vector<std::string>& history_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const Column& c : double_columns()) v.emplace_back(c.name);
    v.insert(v.begin() + 1, "steps");
    return v;
  }();
  return names;
}

DynamicHistory::DynamicHistory(gw::fields::Grid grid) : grid_(std::move(grid)) {
  if (grid_.dimension() != 1 || grid_.nz() == 0) throw gw::Error("dynamic history: needs a 1D z grid");
}

DynamicHistory DynamicHistory::series_only() { return DynamicHistory(); }

void DynamicHistory::add(const DynamicFrame& frame) {
  if (!rows_.empty() && !(frame.sample.t > rows_.back().t))
    throw gw::Error("dynamic history: frame at t = " + exact(frame.sample.t) + " is not after the last one");
  gw::fields::FieldSet fs;
  if (has_profiles()) {
    fs = frame.profile.fields(grid_);
    if (fields_.empty())
      for (const auto& f : fs.fields) fields_.push_back({f.name, f.units, f.description, {}});
    if (fs.fields.size() != fields_.size()) throw gw::Error("dynamic history: frames with different fields");
    for (std::size_t k = 0; k < fields_.size(); ++k)
      fields_[k].value.insert(fields_[k].value.end(), fs.fields[k].value.begin(), fs.fields[k].value.end());
    z_faces_.push_back(frame.profile.z_faces);
  }

  const DynamicSample& s = frame.sample;
  HistoryRow r;
  r.t = s.t;
  r.steps = s.step;
  r.centre_of_mass = s.centre_of_mass;
  r.total_energy = s.total_energy;
  r.kinetic = s.kinetic;
  r.internal = s.internal;
  r.potential = s.potential;
  r.wall_heat_flux = frame.wall_heat_flux;
  r.wall_heat_in = s.wall_heat_in;
  r.dissipation = frame.dissipation;
  r.dissipated = s.dissipated;
  r.max_mach = s.max_mach;
  r.free_surface = frame.profile.z_faces.back();
  if (!has_profiles()) {
    rows_.push_back(r);
    return;
  }
  const auto& n = fs.at(gw::fields::names::number_density).value;
  for (std::size_t i = 0; i < grid_.nz(); ++i) r.mass_on_grid += n[i] * (grid_.z_edges[i + 1] - grid_.z_edges[i]);
  // The grid is the particle side's (it may stop below the free surface): what lies above it is
  // counted from the native cells, so that mass_on_grid + mass_above_grid = N checks both.
  const auto& zf = frame.profile.z_faces;
  const double top = grid_.z_edges.back();
  for (std::size_t j = 0; j + 1 < zf.size(); ++j)
    r.mass_above_grid += frame.profile.n[j] * std::max(0.0, zf[j + 1] - std::max(zf[j], top));
  rows_.push_back(r);
}

gw::fields::FieldSet DynamicHistory::frame_fields(std::size_t i) const {
  if (i >= frames()) throw gw::Error("dynamic history: no frame " + std::to_string(i));
  if (!has_profiles()) throw gw::Error("dynamic history: a series-only history has no fields");
  gw::fields::FieldSet fs;
  fs.grid = grid_;
  const std::size_t nz = grid_.nz();
  for (const FieldHistory& f : fields_) {
    gw::fields::Field out;
    out.name = f.name;
    out.units = f.units;
    out.description = f.description;
    out.value.assign(f.value.begin() + static_cast<std::ptrdiff_t>(i * nz),
                     f.value.begin() + static_cast<std::ptrdiff_t>((i + 1) * nz));
    fs.add(std::move(out));
  }
  fs.metadata["time"] = rows_[i].t;
  return fs;
}

void DynamicHistory::write(hid_t group) const {
  const hsize_t F = frames(), nz = grid_.nz();
  if (F == 0) throw gw::Error("dynamic history: no frames to write");
  std::vector<double> t(F);
  for (std::size_t i = 0; i < F; ++i) t[i] = rows_[i].t;
  h5::write_dataset(group, "time", t, {F});
  {
    h5::Handle g = h5::create_group(group, "timeseries");
    for (const Column& c : double_columns()) {
      std::vector<double> v(F);
      for (std::size_t i = 0; i < F; ++i) v[i] = rows_[i].*(c.member);
      h5::write_dataset(g.get(), c.name, v, {F});
    }
    std::vector<std::int64_t> steps(F);
    for (std::size_t i = 0; i < F; ++i) steps[i] = rows_[i].steps;
    h5::write_dataset(g.get(), "steps", steps, {F});
  }
  if (!has_profiles()) return;  // no /grid: read() knows a series-only history by that
  {
    h5::Handle g = h5::create_group(group, "grid");
    h5::write_dataset(g.get(), "z_edges", grid_.z_edges, {nz + 1});
  }
  {
    h5::Handle g = h5::create_group(group, "fields");
    for (const FieldHistory& f : fields_) {
      h5::write_dataset(g.get(), f.name, f.value, {F, nz});
      const h5::Handle d(h5::check(H5Dopen2(g.get(), f.name.c_str(), H5P_DEFAULT), "open /fields/" + f.name), H5Dclose);
      h5::write_attribute(d.get(), "units", f.units);
      h5::write_attribute(d.get(), "description", f.description);
    }
  }
  {
    h5::Handle g = h5::create_group(group, "lagrangian");
    const hsize_t faces = z_faces_.front().size();
    std::vector<double> flat;
    for (const auto& z : z_faces_) flat.insert(flat.end(), z.begin(), z.end());
    h5::write_dataset(g.get(), "z_faces", flat, {F, faces});
  }
}

DynamicHistory DynamicHistory::read(hid_t group, const std::string& where) {
  const std::vector<double> t = h5::read_doubles(group, "time", where + "/time");
  const hsize_t F = t.size();
  DynamicHistory h;
  {
    h5::Handle g = h5::open_group(group, "timeseries", where + "/timeseries");
    h.rows_.resize(F);
    for (const Column& c : double_columns()) {
      const std::vector<double> v = h5::read_double_dataset(g.get(), c.name, {F}, where + "/timeseries/" + c.name);
      for (std::size_t i = 0; i < F; ++i) h.rows_[i].*(c.member) = v[i];
    }
    const auto steps = h5::read_int_dataset(g.get(), "steps", {F}, where + "/timeseries/steps");
    for (std::size_t i = 0; i < F; ++i) h.rows_[i].steps = steps[i];
  }
  if (H5Lexists(group, "grid", H5P_DEFAULT) <= 0) return h;  // series only
  {
    h5::Handle g = h5::open_group(group, "grid", where + "/grid");
    h.grid_.z_edges = h5::read_doubles(g.get(), "z_edges", where + "/grid/z_edges");
  }
  const hsize_t nz = h.grid_.nz();
  {
    h5::Handle g = h5::open_group(group, "fields", where + "/fields");
    for (const std::string& name : h5::child_names(g.get())) {
      const std::string w = where + "/fields/" + name;
      FieldHistory f;
      f.name = name;
      f.value = h5::read_double_dataset(g.get(), name, {F, nz}, w);
      const h5::Handle d(h5::check(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), "open " + w), H5Dclose);
      f.units = h5::read_string_attribute(d.get(), "units", w);
      f.description = h5::read_string_attribute(d.get(), "description", w);
      h.fields_.push_back(std::move(f));
    }
  }
  {
    h5::Handle g = h5::open_group(group, "lagrangian", where + "/lagrangian");
    const auto shape = h5::dataset_shape(g.get(), "z_faces", where + "/lagrangian/z_faces");
    if (shape.size() != 2 || shape[0] != F) throw gw::Error(where + "/lagrangian/z_faces has shape " + h5::shape_text(shape));
    const std::vector<double> flat = h5::read_doubles(g.get(), "z_faces", where + "/lagrangian/z_faces");
    for (hsize_t i = 0; i < F; ++i)
      h.z_faces_.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i * shape[1]),
                              flat.begin() + static_cast<std::ptrdiff_t>((i + 1) * shape[1]));
  }
  return h;
}

// ============================================ files =============================================

void write_history(const DynamicHistory& history, const std::filesystem::path& h5path, const gw::Provenance& provenance,
                   const std::map<std::string, gw::fields::Attribute>& metadata) {
  h5::write_file_atomically(h5path.string(), [&](hid_t file) {
    h5::write_attribute(file, "format", std::string(kHistoryFormat));
    h5::write_attribute(file, "format_version", kFormatVersion);
    h5::write_provenance(file, provenance);
    h5::Handle md = h5::create_group(file, "metadata");
    for (const auto& [key, value] : metadata)
      std::visit([&, &k = key](const auto& v) { h5::write_attribute(md.get(), k, v); }, value);
    history.write(file);
  });
  std::filesystem::path xmf = h5path;
  xmf.replace_extension(".xmf");
  gw::write_text_atomically(xmf, history_xdmf_text(history, h5path.filename().string()));
}

std::string history_xdmf_text(const DynamicHistory& history, const std::string& h5) {
  const std::size_t F = history.frames(), nz = history.grid().nz();
  const std::string file = fields::xml_escape(h5);
  std::ostringstream out;
  out << "<?xml version=\"1.0\" ?>\n"
      << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"2.0\">\n"
      << "  <Domain>\n"
      << "    <Grid Name=\"continuum-dynamic\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t i = 0; i < F; ++i) {
    out << "      <Grid Name=\"frame " << i << "\" GridType=\"Uniform\">\n"
        << "        <Time Value=\"" << exact(history.rows()[i].t) << "\"/>\n"
        // As for field files: z is the mesh's slow ("Y") axis; a profile is one cell of unit width.
        << "        <Topology TopologyType=\"2DRectMesh\" Dimensions=\"" << nz + 1 << " 2\"/>\n"
        << "        <Geometry GeometryType=\"VXVY\">\n"
        << "          <DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 1</DataItem>\n"
        << "          <DataItem Dimensions=\"" << nz + 1 << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
        << file << ":/grid/z_edges</DataItem>\n"
        << "        </Geometry>\n";
    for (const FieldHistory& f : history.fields()) {
      // Row i of the [F][nz] dataset: start (i, 0), stride (1, 1), count (1, nz). The slab's own
      // Dimensions are the cell count alone: ParaView's XDMF 2 reader fails on "1 nz".
      out << "        <Attribute Name=\"" << fields::xml_escape(f.name) << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
          << "          <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << nz << "\" Type=\"HyperSlab\">\n"
          << "            <DataItem Dimensions=\"3 2\" NumberType=\"Int\" Format=\"XML\">" << i << " 0 1 1 1 " << nz
          << "</DataItem>\n"
          << "            <DataItem Dimensions=\"" << F << " " << nz
          << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":/fields/" << fields::xml_escape(f.name)
          << "</DataItem>\n"
          << "          </DataItem>\n"
          << "        </Attribute>\n";
    }
    out << "      </Grid>\n";
  }
  out << "    </Grid>\n"
      << "  </Domain>\n"
      << "</Xdmf>\n";
  return out.str();
}

void write_history_csv(const DynamicHistory& history, const std::filesystem::path& csv, const gw::Provenance& provenance) {
  std::ostringstream os;
  os << provenance_comment(provenance);
  const auto& names = history_columns();
  for (std::size_t k = 0; k < names.size(); ++k) os << (k ? "," : "") << names[k];
  os << "\n";
  for (const HistoryRow& r : history.rows()) {
    bool first = true;
    for (const Column& c : double_columns()) {
      if (!first) os << ",";
      os << exact(r.*(c.member));
      if (first) os << "," << r.steps;  // steps follows t
      first = false;
    }
    os << "\n";
  }
  gw::write_text_atomically(csv, os.str());
}

// ========================================= checkpoints ==========================================

void save_dynamic_checkpoint(const std::filesystem::path& path, const DynamicState& state, const DynamicHistory& history) {
  h5::write_file_atomically(path.string(), [&](hid_t file) {
    h5::write_attribute(file, "format", std::string(kCheckpointFormat));
    h5::write_attribute(file, "format_version", kFormatVersion);
    h5::Handle s = h5::create_group(file, "state");
    h5::write_attribute(s.get(), "t", state.t);
    h5::write_attribute(s.get(), "steps", static_cast<std::int64_t>(state.steps));
    h5::write_dataset(s.get(), "y", state.y, {state.y.size()});
    h5::Handle g = h5::create_group(file, "history");
    history.write(g.get());
  });
}

void load_dynamic_checkpoint(const std::filesystem::path& path, DynamicState& state, DynamicHistory& history) {
  const std::string p = path.string();
  h5::as_input_error("dynamic checkpoint " + p + ": ", [&] {
    const h5::SilenceErrors quiet;
    const h5::Handle file = h5::open_file_readonly(p);
    const std::string format = h5::read_string_attribute(file.get(), "format", "/");
    if (format != kCheckpointFormat) throw gw::InputError("dynamic checkpoint " + p + " is a '" + format + "' file");
    const h5::Handle s = h5::open_group(file.get(), "state", "/state");
    const gw::fields::Attribute t = h5::read_metadata_attribute(s.get(), "t", "/state");
    if (!std::holds_alternative<double>(t)) throw gw::InputError("dynamic checkpoint " + p + ": /state t is not a number");
    state.t = std::get<double>(t);
    state.steps = h5::read_int_attribute(s.get(), "steps", "/state");
    state.y = h5::read_doubles(s.get(), "y", "/state/y");
    const h5::Handle g = h5::open_group(file.get(), "history", "/history");
    history = DynamicHistory::read(g.get(), "/history");
  });
}

}  // namespace gw::continuum
