#pragma once
// The record of a fixed-duration dynamic run (dynamic_run.hpp): the field history on one fixed
// Eulerian z grid, the Lagrangian face heights of every frame, and the time series of the centre
// of mass, the energies and the energy budget; with the files they are written to
// (docs/continuum-dynamic.md, "solve --dynamic"):
//
//   continuum-dynamic-<closure>.h5    /time [F], /grid/z_edges [nz+1], /fields/<name> [F][nz],
//                                     /lagrangian/z_faces [F][M+1], /timeseries/<column> [F],
//                                     /provenance, /metadata
//   continuum-dynamic-<closure>.xmf   XDMF temporal collection of the frames (ParaView animation)
//   timeseries-dynamic-<closure>.csv  one row per frame, provenance as '#' comment lines
//
// Why an Eulerian grid: the particle fields of the same case (particles.h5) are bins of
// coarsegrain.bin_width up to coarsegrain.z_max, so frames on that grid compare bin by bin and
// animate in ParaView on a fixed mesh; the Lagrangian face heights are kept beside them so the
// native cells of every frame can still be rebuilt.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <hdf5.h>

#include "gw/common/provenance.hpp"
#include "gw/continuum/dynamic_run.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::continuum {

/// One row of the time series (one per frame).
struct HistoryRow {
  double t = 0.0;
  std::int64_t steps = 0;
  double centre_of_mass = 0.0;
  double total_energy = 0.0, kinetic = 0.0, internal = 0.0, potential = 0.0;
  double wall_heat_flux = 0.0, wall_heat_in = 0.0;  // instantaneous, integrated since t = 0
  double dissipation = 0.0, dissipated = 0.0;       // instantaneous, integrated since t = 0
  double max_mach = 0.0;
  double free_surface = 0.0;  // height of the top face
  double mass_on_grid = 0.0;      // sum n dz over the Eulerian grid
  double mass_above_grid = 0.0;   // particles of the native cells above the grid's top edge
};

/// A field's values in every frame, frame-major ([frame][cell]).
struct FieldHistory {
  std::string name, units, description;
  std::vector<double> value;
};

class DynamicHistory {
 public:
  DynamicHistory() = default;
  /// Frames go onto `grid` (1D, z from the wall).
  explicit DynamicHistory(gw::fields::Grid grid);
  /// A history of the time series alone (rows(); no fields, no face heights): for runs that
  /// record many frames and need only their centre of mass and energies (lfo --continuum).
  static DynamicHistory series_only();
  bool has_profiles() const { return grid_.nz() > 0; }

  /// Appends a frame (its time must be later than the last one's).
  void add(const DynamicFrame& frame);

  const gw::fields::Grid& grid() const { return grid_; }
  std::size_t frames() const { return rows_.size(); }
  const std::vector<HistoryRow>& rows() const { return rows_; }
  const std::vector<FieldHistory>& fields() const { return fields_; }
  /// Lagrangian face heights of each frame (M + 1 each, wall first).
  const std::vector<std::vector<double>>& z_faces() const { return z_faces_; }
  /// Frame i as a FieldSet on grid() (gw::Error for a series-only history).
  gw::fields::FieldSet frame_fields(std::size_t i) const;

  /// Into / from an HDF5 group (the output file's root, or a checkpoint's /history).
  void write(hid_t group) const;
  static DynamicHistory read(hid_t group, const std::string& where);

 private:
  gw::fields::Grid grid_;
  std::vector<HistoryRow> rows_;
  std::vector<FieldHistory> fields_;
  std::vector<std::vector<double>> z_faces_;
};

/// The time-series columns in file order (CSV header, /timeseries datasets).
const std::vector<std::string>& history_columns();

/// Writes `h5` (history, provenance, metadata) and its XDMF sidecar (same stem, .xmf), each
/// atomically. Throws gw::Error naming the file on failure.
void write_history(const DynamicHistory& history, const std::filesystem::path& h5, const gw::Provenance& provenance,
                   const std::map<std::string, gw::fields::Attribute>& metadata);
/// XDMF 2 temporal collection: one uniform grid per frame (the 1D profile as a mesh one cell
/// wide, as for field files), each with its Time and its cell attributes as hyperslabs of the
/// [F][nz] datasets of the HDF5 file `h5_reference` (relative to the sidecar).
std::string history_xdmf_text(const DynamicHistory& history, const std::string& h5_reference);
/// The time series as CSV (atomically): '#' lines with the provenance, a header, one row per frame.
void write_history_csv(const DynamicHistory& history, const std::filesystem::path& csv, const gw::Provenance& provenance);

/// A checkpoint of a run: its state and its history so far, in one HDF5 file written atomically.
void save_dynamic_checkpoint(const std::filesystem::path& h5, const DynamicState& state, const DynamicHistory& history);
/// Reads such a file; gw::InputError naming it and what is wrong when it is unreadable or malformed.
void load_dynamic_checkpoint(const std::filesystem::path& h5, DynamicState& state, DynamicHistory& history);

}  // namespace gw::continuum
