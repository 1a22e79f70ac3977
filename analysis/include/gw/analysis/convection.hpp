#pragma once
// Convection of a vibrated bed (thesis sec. 5.4, Fig. 5.5): the convection intensity C (eq. 5.39)
// of a time-averaged x-z velocity map and the critical shaking strength S* of a C(S) curve
// (docs/analysis.md).
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "gw/fields/field_set.hpp"

namespace gw::analysis {

/// C = (1/2) max_z (max_x v_z(x, z) - min_x v_z(x, z)) of a time-averaged x-z map (v_z from the
/// averaged momentum and mass densities), over the rows z whose every cell has packing fraction
/// >= min_packing (the dilute top and empty cells have no meaningful velocity). The error is
/// (1/2) sqrt(e_max^2 + e_min^2) from the standard errors of the two cells that give C. The
/// noise floor is the C that the cells' standard errors alone give a map without rolls: over the
/// rows used, the largest e_n sigma_row, with sigma_row the rms error of the row's n cells and e_n
/// the expected maximum of n standard normals (the expected half-range of n); 0 without errors.
struct ConvectionIntensity {
  double C = 0.0, error = 0.0;
  double noise = 0.0;
  double z = 0.0;                   // centre of the row that gives C
  double x_up = 0.0, x_down = 0.0;  // centres of the cells with max and min v_z in that row
  std::size_t rows_used = 0;
};
/// Throws gw::Error if the set is not an x-z map, lacks velocity_z or packing_fraction, or no row
/// qualifies.
ConvectionIntensity convection_intensity(const fields::FieldSet& xz, double min_packing);

/// An x-z map as plain arrays, cell (ix, iz) at iz * nx + ix: what the FieldSet form reads, and
/// what an observer that bins particles itself hands over. vz_error may be empty (no noise floor).
struct XZMapView {
  std::size_t nx = 0, nz = 0;
  std::span<const double> x_centres, z_centres;  // nx and nz entries
  std::span<const double> vz, vz_error, packing;
};
/// As above, except that a map without a qualifying row gives rows_used = 0 (and C = 0) instead of
/// an error; throws gw::Error if the arrays' sizes do not match nx and nz.
ConvectionIntensity convection_intensity(const XZMapView& map, double min_packing);

/// The rolls' amplitude: the largest |b_m| over the qualifying rows (as for C) and the wall modes
/// m = 1 .. modes, with b_m = (2 / n) sum_x v_z(x, z) cos(pi m (x - x_0) / l_x) the cosine
/// coefficients of a row (m = 1: one roll, up at one wall and down at the other; m = 2: a pair,
/// wavelength l_x; the modes of a box with walls at x_0 and x_0 + l_x, thesis ch. 4: k_c l_x
/// integer or half-integer). Unlike C, which takes two cells, b_m sums the whole row, so its noise
/// falls like n^-1/2: without rolls b_m is normal with standard deviation sigma_row sqrt(2 / n)
/// (sigma_row the rms cell error), and `noise` is the largest over the rows used of the expected
/// maximum of |b_m| over the modes from that alone (0 without errors). `error` is the standard
/// error of the chosen b_m. rows_used = 0 when no row qualifies.
struct RollAmplitude {
  double amplitude = 0.0, error = 0.0, noise = 0.0;
  double z = 0.0;         // centre of the row that gives it
  std::size_t mode = 0;   // m
  std::size_t rows_used = 0;
};
/// Throws gw::Error for modes = 0, a box length l_x <= 0, or arrays that do not match nx and nz.
RollAmplitude roll_amplitude(const XZMapView& map, double min_packing, double x0, double lx, std::size_t modes);
/// The same for a coarse-grained x-z map (the grid's x range is the box); throws gw::Error as
/// convection_intensity does, also when no row qualifies.
RollAmplitude roll_amplitude(const fields::FieldSet& xz, double min_packing, std::size_t modes);

/// E[max of n independent standard normals] (0 for n = 1; 1/sqrt(pi) for n = 2), by quadrature.
double expected_normal_maximum(std::size_t n);

/// The critical shaking strength of one curve y(S) (thesis Fig. 5.5b): the first S at which the
/// piecewise-linear interpolation of y(S) (S increasing) crosses `threshold` upwards. The studies
/// use y = C* = <C>_t / (A w) and threshold 1, the thesis' onset criterion <C>_t = A w (ch. 4:
/// it coincides with the intersections of the linear branches), which does not depend on the
/// grid's range. The grid brackets the onset in [S_lo, S_hi]; the interpolated S_star has a
/// statistical error (the errors of the two bracketing points, threshold fixed) and a grid error
/// (S_hi - S_lo) / sqrt(12) (the onset anywhere in the bracket); `error` combines both in
/// quadrature. found = false if y never crosses it (S_star NaN).
struct Onset {
  double S_star = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
  double statistical_error = std::numeric_limits<double>::quiet_NaN();
  double grid_error = std::numeric_limits<double>::quiet_NaN();
  double S_lo = std::numeric_limits<double>::quiet_NaN(), S_hi = std::numeric_limits<double>::quiet_NaN();
  double threshold = 0.0;
  bool found = false;
};
/// Throws gw::Error for fewer than two points, sizes that differ, S not strictly increasing, or a
/// threshold that is not finite.
Onset critical_strength(const std::vector<double>& S, const std::vector<double>& y, const std::vector<double>& y_error,
                        double threshold);

}  // namespace gw::analysis
