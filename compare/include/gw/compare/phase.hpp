#pragma once
// Phase-resolved comparison of a vibrated case (coarsegrain.phase_bins > 0): the particles' fields
// averaged in bins of the drive phase against the time-dependent continuum with the moving floor,
// run from the period-averaged steady state to its periodic state and averaged over the same bins,
// at the same phases, on the same grid (docs/agreement.md, "Phase-resolved, column-vibrated").
//
// Phase: the fraction w t / (2 pi) mod 1 of the drive period, 0 at t = 0 for the engine
// (particles::vibration::FloorMotion) and for the continuum's floor (continuum::FloorDrive) alike.
// Bin b holds the phases [b, b + 1) / bins.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "gw/compare/deviation.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/dynamic.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::compare {

/// The drive phases (fractions of the period, ascending in [0, 1)) at which a phase-resolved case
/// samples: run.sample_phase + j / K for the K samples of a period (the config made K a multiple
/// of the bins and kept the phases off the bin edges). Throws gw::Error for a case without bins.
struct PhaseSampling {
  int bins = 0;
  std::vector<double> phases;
};
PhaseSampling phase_sampling(const config::Case& c);

/// Averages of continuum profiles over drive-phase bins, formed like the particles' phase fields:
/// the primaries are averaged over the frames of a bin (n, momentum n u, energy density
/// n T + m n u^2 / D, with D the dimension; packing fraction, linear in n), and the derived fields
/// from those averages: u = <n u> / <n>, T = (<n T> + m <n u^2> / D - m <n u>^2 / (D <n>)) / <n> (the
/// particles' temperature is the spread about the bin's mean velocity, so the velocity's change
/// across the bin counts as temperature on both sides), nT = <n> T. Where no frame of a bin has
/// mass, T is the frames' mean temperature and u = 0.
class PhaseAverager {
 public:
  PhaseAverager(int bins, fields::Grid grid, int dimension, double mass);
  /// Adds one profile (fields number_density, packing_fraction, temperature, velocity_z on the
  /// grid) at drive phase `phase` (a fraction of the period in [0, 1)).
  void add(double phase, const fields::FieldSet& profile);
  std::int64_t frames(int bin) const { return frames_.at(static_cast<std::size_t>(bin)); }
  /// One field set per bin (number_density, packing_fraction, temperature, nT, velocity_z), with
  /// metadata phase.{bin, lo, hi} (radians, as the coarse-grainer's) and frames. Throws gw::Error
  /// if a bin has no frame.
  std::vector<fields::FieldSet> results() const;

 private:
  struct Sums {
    std::vector<double> n, phi, nu, energy, T;
  };
  int bins_;
  fields::Grid grid_;
  int dimension_;
  double mass_;
  std::vector<Sums> sums_;
  std::vector<std::int64_t> frames_;
};

/// How the continuum's periodic state is reached and judged. After `warmup_periods`, the phase
/// averages are taken over blocks of `block_periods` periods; the state is periodic when a block's
/// averages differ from the previous block's by less than `tolerance` (the largest relative L2
/// change over the bins of n and T on the cells with n > 0), and then the last block is reported.
/// At most `max_periods` in all; an unconverged run is reported as such, not refused.
struct PhaseContinuumOptions {
  int cells = 100;
  double rtol = 1e-6;
  int warmup_periods = 100;
  int block_periods = 25;
  int max_periods = 400;
  double tolerance = 2e-3;
  /// The lowest face rides on the floor (dynamic_params): the continuum then sits in the
  /// particles' lab frame. false: the gas ends at the floor's rest level.
  bool resolved_floor = true;
};

/// The options compare uses for a case: the defaults above on min(continuum.cells, 100) cells (the
/// steady solve's 1000 cells would cost ten times more per period and the grid has ~30 bins).
PhaseContinuumOptions phase_continuum_options(const config::Case& c);

/// The continuum's phase averages for one closure.
struct PhaseContinuum {
  std::string closure;
  std::vector<fields::FieldSet> bins;   // the last block's averages, on the particles' grid
  std::vector<double> block_change;     // change of each block against the one before
  bool converged = false;
  int periods = 0;                      // periods run in all
  int averaged_periods = 0;             // periods of the reported block
  double tolerance = 0.0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double budget_residual = 0.0;         // (E(t) - E(0)) - (heat in - dissipated), relative to the heat in
};

/// Runs the moving-floor continuum of `c` for `closure` (dynamic_params(c, closure, o.cells)) and
/// averages its profiles on `grid` (the particles' frame: continuum_phase_fields) at the phases of
/// phase_sampling(c), as PhaseContinuumOptions says. Throws gw::Error if CVODE fails or Ctrl-C
/// interrupts it (the continuum keeps no checkpoint).
PhaseContinuum run_phase_continuum(const config::Case& c, const std::string& closure, const fields::Grid& grid,
                                   const PhaseContinuumOptions& o);

/// One phase bin of one closure: the deviations of the particles' bin from the continuum's (the
/// time-averaged comparison's fields and regions, the regions from this bin's particle packing),
/// and the two profiles for the report and the plot.
struct PhaseBinComparison {
  int bin = 0;
  double lo = 0.0, hi = 0.0;     // phase fractions of the bin's edges
  std::int64_t samples = 0;      // particle samples in the bin
  std::map<std::string, std::map<Region, Deviation>> deviations;  // field -> region -> deviation
  std::vector<double> z;         // cell centres
  std::vector<double> particle_packing, particle_packing_error, continuum_packing;
  std::vector<double> particle_temperature, particle_temperature_error, continuum_temperature;
};

/// The phase-resolved comparison of one closure, with how the continuum's periodic state was reached.
struct PhaseClosureComparison {
  std::string closure;
  PhaseContinuumOptions options;
  PhaseContinuum continuum;      // its bins' fields are dropped once compared
  std::vector<PhaseBinComparison> bins;
};

struct PhaseResolved {
  int bins = 0;
  std::vector<double> sample_phases;  // phase fractions of the samples (both sides)
  std::vector<PhaseClosureComparison> closures;
};

/// Fields of the phase-resolved comparison, in report order.
const std::vector<std::string>& phase_fields();

/// Compares the particles' phase bins (coarsegrain phase_results in case units, one per bin) with
/// the continuum's; the result keeps `continuum` without its bin fields (the profiles it needs are
/// copied into the bins). Throws gw::Error if the bins or grids differ.
PhaseClosureComparison compare_phases(const std::vector<fields::FieldSet>& particles, PhaseContinuum continuum,
                                      const PhaseContinuumOptions& options, const RegionRule& rule);

/// The largest relative L2 change, over the bins and over n and T (cells where the newer n > 0),
/// from `before` to `after` (same bins, same grid).
double phase_change(const std::vector<fields::FieldSet>& before, const std::vector<fields::FieldSet>& after);

}  // namespace gw::compare
