#pragma once
// The convection intensity of short windows (docs/scaling.md, "The averaging window of C"): C
// (thesis eq. 4.1, gw::analysis::convection_intensity) of the x-z v_z map of each window of K
// consecutive samples, averaged over the windows. The member's fields.h5 gives C of the one map
// averaged over the whole run; a window of a few drive periods keeps the cells' velocity noise in
// C, and the thesis does not say over how long its maps are averaged, so a study reports both.
#include <cstdint>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "gw/particles/observer.hpp"

namespace gw::studies {

/// A series of C as JSON, each value times `scale`, null for NaN.
nlohmann::json series_json(const std::vector<double>& C, double scale);

/// <C> over windows and its block error (gw::analysis::block_average over the windows' series),
/// in particle units.
struct WindowedC {
  double C = 0.0, error = 0.0;
  std::int64_t windows = 0;  // windows with a row filled to min_packing in every cell
  std::int64_t skipped = 0;  // windows without one (no C)
};

/// Bins every sample's particles by centre into x-z cells (bin x bin, the whole depth in y, x over
/// the box, z from z_min to z_max in the lab frame) and sums their mass, volume and momentum p_z; at
/// the end of each window of `samples_per_window` samples takes C of the window's map (v_z = p_z /
/// mass, as the coarse-grainer's; packing fraction their volume over the window's cell volume) over
/// the rows whose every cell has packing >= min_packing, and starts the next window. The grid is
/// fixed by the first sample's box.
template <int D>
class ConvectionWindows final : public particles::Observer<D> {
 public:
  struct Options {
    std::int64_t samples_per_window = 1;
    double bin = 1.0, z_min = 0.0, z_max = 0.0;
    double min_packing = 0.0;
  };
  /// Throws gw::InputError for a window of fewer than one sample, bin <= 0 or z_max <= z_min.
  explicit ConvectionWindows(const Options& o);

  void on_sample(const particles::Snapshot<D>& s) override;

  /// The windows so far (a window still open is not counted).
  WindowedC result() const;
  const Options& options() const { return o_; }
  /// C of every closed window in order (NaN: no qualifying row); window k spans samples
  /// [k K, (k + 1) K) after the first.
  const std::vector<double>& series() const { return C_; }

  /// Writes everything needed to continue (grid, the open window's sums, the closed windows' C)
  /// atomically to `path`; load_state continues exactly where it stopped.
  void save_state(const std::filesystem::path& path) const;
  /// Throws gw::Error for a file that is not such a state, or one saved with other options.
  static ConvectionWindows load_state(const std::filesystem::path& path, const Options& o);

 private:
  Options o_;
  std::size_t nx_ = 0, nz_ = 0;  // 0 until the first sample fixes the grid
  double x0_ = 0.0, dx_ = 1.0, cell_volume_ = 0.0;
  std::int64_t in_window_ = 0;   // samples summed into the open window
  std::vector<double> mass_, volume_, pz_;
  std::vector<double> C_;        // one per closed window; NaN without a qualifying row

  void set_grid(const particles::BoxView<D>& box);
  void close_window();
};

}  // namespace gw::studies
