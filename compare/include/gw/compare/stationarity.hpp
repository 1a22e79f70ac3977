#pragma once
// Is the averaging window stationary, and are the errors honest over it? The coarse-grainer's
// fields from the first and the second half of the window (CoarseGrainer::half_results) must
// differ by their own errors: per cell z = (a - b) / sqrt(err_a^2 + err_b^2) ~ N(0, 1). Per field
// and region the report gives the rms of z (about 1; above 1 the halves differ by more than the
// errors allow: a drift, or errors that are too small) and the sum of z over sqrt(var(sum z)) (a
// drift of the whole region in one direction; about N(0, 1)).
//
// The cells of a region are not independent: the bed breathes as a whole, so neighbouring cells
// fluctuate together. var(sum z) = sum_ij rho_ij and var(mean z^2) = 2 sum_ij rho_ij^2 / n^2 take
// the cells' correlations rho_ij from the block-to-block fluctuations of the field
// (CoarseGrainer::block_results); without blocks the cells are taken as independent (rho = 1).
#include <string>
#include <utility>
#include <vector>

#include "gw/compare/deviation.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::compare {

struct StationarityTest {
  std::string field;
  Region region = Region::dense;
  std::size_t cells = 0;   // cells of the region with finite values and errors in both halves
  double rms_z = 0.0;      // sqrt(mean z^2)
  double drift_z = 0.0;    // sum z / sqrt(sum_ij rho_ij): first half above the second if > 0
  double effective_cells = 0.0;  // cells^2 / sum_ij rho_ij: independent cells the drift test has
  double rms_limit = 0.0;  // flag when rms_z exceeds this: 1 + 3 sqrt(sum_ij rho_ij^2 / (2 cells^2)) (3 sigma)
  bool flagged = false;    // rms_z > rms_limit or |drift_z| > 3
};

/// The window's statistics and the tests of the fields in `fields`, regions dense and dilute
/// (classified by the full window's packing fraction).
struct Stationarity {
  double tau_int = 0.0;           // integrated autocorrelation time (samples) of the block rule
  std::int64_t blocks = 0, block_length = 0;
  bool blocks_adequate = true;    // false when the blocks had to be shorter than 10 tau_int
  std::vector<StationarityTest> tests;
  bool any_flagged() const;
};

/// `full` is the whole window's field set (metadata statistics.*), `halves` the two halves,
/// `blocks` the fields of each block (for the cells' correlations; empty: independent cells).
Stationarity stationarity(const fields::FieldSet& full, const std::pair<fields::FieldSet, fields::FieldSet>& halves,
                          const std::vector<fields::FieldSet>& blocks, const std::vector<std::string>& fields,
                          const RegionRule& rule);

/// "temperature dense: halves differ by rms 2.31 s.e. (limit 1.49), drift +3.2" for a flagged test.
std::string describe(const StationarityTest& t);

}  // namespace gw::compare
