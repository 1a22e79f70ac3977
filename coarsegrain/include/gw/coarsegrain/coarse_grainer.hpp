#pragma once
// Particle data -> continuum fields with honest error bars (docs/coarsegrain.md).
//
// One template over (resolved coordinates: Global | Z profile | XZ map) and kernel
// (Heaviside | Lucy | Gauss). CoarseGrainer<D> is a particles::Observer<D>: hand it to the engine
// (running mode) or feed it frames from an H5MD file (offline mode, h5md.hpp). It accumulates
// primary fields per sampling time (number, mass and volume density, momentum density, kinetic
// momentum and energy flux) and collisional rates between samples (stress along the branch
// vector, energy flux, dissipation), keeps them per block, and at the end forms derived fields
// (velocity, temperature, pressure, heat flux; sound speed and Mach number for a given equation
// of state) from AVERAGED primary fields, with jackknife standard errors over independent blocks
// (or independent runs).
//
// Conventions: axis D-1 is z (vertical). Stresses are positive in compression:
// sigma_ab = K_ab - rho u_a u_b + (1/(V t)) sum_collisions r_ij,a J_i,b, with r_ij = r_i - r_j
// and J_i the impulse on i. Temperature is per degree of freedom: T = m <|v - u|^2> / D.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gw/coarsegrain/kernel.hpp"
#include "gw/common/provenance.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/particles/observer.hpp"

namespace gw::analysis {
struct BlockInfo;
}

namespace gw::coarsegrain {

enum class Coordinates {
  Global,  // one cell: the whole box between z_min and z_max
  Z,       // profile in z, averaged over x (and y)
  XZ       // map in x-z, averaged over y (3D)
};
std::string to_string(Coordinates c);
/// Parses "global" | "z" | "xz"; throws gw::InputError otherwise.
Coordinates coordinates_from_string(const std::string& s);

/// Equation of state for the sound speed: returns c^2 = dp/drho at fixed T for number density n
/// and temperature T (per degree of freedom).
using SoundSpeedSquared = std::function<double(double n, double T)>;

/// A closure's equation of state, for the fields that depend on one (sound speed, Mach number).
/// It is not part of the accumulation: one coarse-grainer gives these fields for any number of
/// equations of state, each from the same averaged primaries (result(provenance, &eos)).
struct EquationOfState {
  std::string name;  // recorded in the metadata (coarse_graining.eos)
  SoundSpeedSquared sound_speed_squared;
};

/// Thesis eq. (6.7) for disks, from the equation of state (6.2) p = n T (n_c + n)/(n_c - n),
/// n_c = 2/(sqrt(3) d^2): c^2 = (T/m) (n_c^2 + 2 n n_c - n^2)/(n - n_c)^2.
SoundSpeedSquared thesis_sound_speed_squared(double d = 1.0, double m = 1.0);

/// Packing fraction of Heaviside x-z maps for particles spanning several x columns.
enum class MapVolume {
  Exact,     // exact slab measure per z row, shared between columns by quadrature (~1e-6)
  Separable  // (z-slab measure) x (x-slab measure) / ball measure: row and column sums exact, faster
};

struct Options {
  Coordinates coordinates = Coordinates::Z;
  KernelType kernel = KernelType::Heaviside;
  double bin = 1.0;     // grid spacing; for Heaviside also the kernel (bin) width
  double width = 1.0;   // Lucy: support radius c; Gauss: standard deviation (ignored for Heaviside)
  double cutoff = 3.0;  // Gauss: support radius in units of width
  double z_min = 0.0;   // grid range in z (relative to z_cm(t) when com_shift)
  double z_max = 0.0;
  // XZ maps: x range; NaN = the box at the first sample.
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
  int phase_bins = 0;     // > 0: also accumulate phase-resolved fields (bins of drive_phase)
  bool com_shift = false; // resolve z - z_cm(t) instead of z (thesis ch. 2)
  MapVolume map_volume = MapVolume::Exact;
  // Include wall collisions (j == kWall) in the collisional stress / energy flux fields
  // (distributed from the contact point to the centre), so the momentum balance closes down to
  // the wall. They are always also reported as global metadata.
  bool wall_collisions_in_fields = true;
  std::int64_t block_length = 0;  // samples per block; 0 = from the autocorrelation time
  double block_factor = 10.0;     // automatic block length = block_factor x max(1, 2 tau_int)
  std::int64_t min_blocks = 16;   // fewer automatic blocks than this: shorten blocks, flag it
};

namespace detail {
class Stream;
struct Block;
}

template <int D>
class CoarseGrainer final : public particles::Observer<D> {
 public:
  explicit CoarseGrainer(Options options);
  ~CoarseGrainer() override;
  CoarseGrainer(const CoarseGrainer&) = delete;
  CoarseGrainer& operator=(const CoarseGrainer&) = delete;
  CoarseGrainer(CoarseGrainer&&) noexcept;
  CoarseGrainer& operator=(CoarseGrainer&&) noexcept;

  void on_sample(const particles::Snapshot<D>& s) override;
  void on_collision(const particles::CollisionRecord<D>& c) override;
  bool wants_collisions() const override { return true; }

  /// Adds the data of an independent run (same options, same grid). After a merge the error
  /// bars come from the spread between runs (one block per run), count = number of runs.
  void merge(const CoarseGrainer& other);

  /// Fields averaged over all samples; with `eos` also sound_speed and mach_number from it,
  /// formed like every derived field from the averaged primaries, with jackknife errors.
  /// Throws gw::Error if there are no samples.
  fields::FieldSet result(const Provenance& provenance = {}, const EquationOfState* eos = nullptr) const;
  /// The same fields from the first and from the second half of the averaging window (the first
  /// and last half of the blocks, each with jackknife errors over its own blocks), for
  /// stationarity tests: a stationary run gives halves that differ by their errors. Empty with
  /// fewer than 4 blocks; gw::Error if there are no samples.
  std::optional<std::pair<fields::FieldSet, fields::FieldSet>> half_results(
      const Provenance& provenance = {}, const EquationOfState* eos = nullptr) const;
  /// The fields of each block alone, in time order (no errors): the block-to-block fluctuations
  /// that the jackknife errors come from, for correlations between cells. Empty with fewer than
  /// 2 blocks; gw::Error if there are no samples.
  std::vector<fields::FieldSet> block_results(const Provenance& provenance = {},
                                              const EquationOfState* eos = nullptr) const;
  /// Phase-resolved fields, one set per drive-phase bin (empty if phase_bins == 0).
  std::vector<fields::FieldSet> phase_results(const Provenance& provenance = {},
                                              const EquationOfState* eos = nullptr) const;

  /// Writes everything accumulated so far (micro-blocks, the block being filled, the global
  /// series, merged runs, collision sums pending since the last sample, times, the box the grid
  /// was built from, and the options) to an HDF5 file, atomically. Same binary/platform only.
  void save_state(const std::filesystem::path& path) const;
  /// Continues from save_state: accumulating the remaining samples and collisions gives a
  /// result() identical bit for bit to an uninterrupted accumulation. Every stored option must
  /// equal `options`, else gw::InputError names the first difference. The next sample must come
  /// from the same box (else InputError).
  static CoarseGrainer load_state(const std::filesystem::path& path, Options options);

  std::int64_t samples() const;
  const Options& options() const { return opt_; }
  /// The grid (valid after the first sample).
  fields::Grid grid() const;

 private:
  struct Geometry;
  void initialise(const particles::Snapshot<D>& s);
  void deposit_collision(const particles::CollisionRecord<D>& c, std::vector<double>& col,
                         std::vector<double>& wall);
  fields::FieldSet finish(const detail::Stream& st, const Provenance& p, const EquationOfState* eos) const;
  fields::FieldSet finish(const std::vector<detail::Block>& blocks, const analysis::BlockInfo& info,
                          const Provenance& p, const EquationOfState* eos) const;

  Options opt_;
  std::unique_ptr<Geometry> geo_;
  std::unique_ptr<detail::Stream> all_;
  std::vector<std::unique_ptr<detail::Stream>> phase_;
  bool have_sample_ = false;
  double t_prev_ = 0.0;
  double t_first_ = 0.0;
  double z_shift_ = 0.0;
  int phase_of_pending_ = 0;
  std::vector<double> kin_, col_, wall_;  // per-sample scratch and pending collision sums
  std::vector<double> diameter_;          // from the last sample (contact points)
  particles::BoxView<D> first_box_{};     // box of the first sample (re-creates the geometry)
  bool check_box_ = false;                // after load_state: the next sample must have that box
  std::vector<CellWeight> wz_, wx_, wv_;  // weight scratch
};

extern template class CoarseGrainer<2>;
extern template class CoarseGrainer<3>;

}  // namespace gw::coarsegrain
