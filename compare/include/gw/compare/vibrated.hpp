#pragma once
// Vibrated scaling studies (thesis sec. 5.4, Figs. 5.4-5.5; docs/scaling.md "Vibrated
// studies"): the member run of a vibrated S_d (engine with z_cm every 0.05 T, coarse-grained z
// profiles or x-z maps, checkpoints), and the estimators of the reports: the LFO amplitude
// a0 = std(z_cm) and frequency w0 with block errors, a weighted power-law fit, the convection
// intensity C (eq. 5.39) of an x-z velocity map, and the critical shaking strength S*.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "gw/config/case.hpp"
#include "gw/fields/field_set.hpp"
#include "gw/analysis/lfo.hpp"

namespace gw::compare::study {

// ---- Member runs ------------------------------------------------------------------------------

/// What a vibrated member coarse-grains: z profiles (column) or x-z maps averaged over y (wide box).
enum class MemberFields { z, xz };
std::string to_string(MemberFields f);
/// Parses "z" | "xz"; throws gw::InputError naming `what` otherwise.
MemberFields member_fields_from_string(const std::string& s, const std::string& what);

struct VibratedRunOptions {
  MemberFields fields = MemberFields::z;
  std::size_t lfo_blocks = 8;  // blocks of the analysed z_cm series for the errors of a0 and w0
  /// For tests: at this simulated time (case units) save a checkpoint and stop as for Ctrl-C.
  double stop_at = std::numeric_limits<double>::quiet_NaN();
};

/// Runs one vibrated member case into `output_dir`, resuming from <output_dir>/checkpoint if it
/// holds a state of the same resolved case: the engine samples every run.sample_interval at drive
/// phase 0 (the study sets 0.05 T), the coarse-grainer runs after run.equilibration. Writes
/// fields.h5 (+ .xmf; case units), lfo.h5 (spectrum and analysed z_cm, particle units) and
/// member.json (a0, w0 with errors in case units, events, CPU seconds), then removes the
/// checkpoint. Ctrl-C / stop_at: checkpoint saved, gw::Error thrown. Every file is atomic.
void run_vibrated_member(const config::Case& c, const std::filesystem::path& output_dir,
                         const VibratedRunOptions& options);

// ---- LFO amplitude and frequency -----------------------------------------------------------------

/// a0 and w0 of one z_cm series (thesis Fig. 5.4), in the series' units.
struct LfoEstimate {
  double a0 = 0.0, a0_error = 0.0;  // std(z_cm) over the analysed series; error from blocks
  double w0 = 0.0, w0_error = 0.0;  // spectral peak (angular); error from blocks
  double I0 = 0.0;                  // relative peak intensity of the whole series
  bool w0_resolved = false;         // the peak is a local maximum, not the edge of the search range
                                    // (false: the run is too short to resolve the LFO; w0 is a bound)
  std::size_t blocks = 0, samples = 0;
};

/// Discards t < t_transient, then: a0 = population std of the whole analysed series; w0 = peak of
/// its Welch spectrum (Hann, segments of one block, 50 % overlap; lfo::find_lfo_peak below
/// omega_drive). Errors: the series is cut into `blocks` consecutive blocks, a0 and w0 are
/// estimated on each alone, and the error is the standard deviation of the block values over
/// sqrt(blocks) (blocks much longer than the LFO period are nearly independent). Throws
/// gw::InputError for fewer than 2 blocks or blocks of fewer than 16 samples.
LfoEstimate estimate_lfo(const analysis::lfo::Series& z, double t_transient, double omega_drive,
                         std::size_t blocks);

// ---- Weighted power-law fit -----------------------------------------------------------------------

/// y = a x^b by weighted least squares of log y on log x with weights 1 / (y_err / y)^2.
/// exponent_error is the formal error sqrt(1 / S_xx,w) from the given errors; chi2_per_dof is
/// the reduced chi^2 (NaN for two points); scaled_error multiplies exponent_error by
/// sqrt(max(1, chi2_per_dof)) (the error to quote when the scatter exceeds the error bars).
struct WeightedPowerLaw {
  double prefactor = 0.0, exponent = 0.0, exponent_error = 0.0;
  double chi2_per_dof = std::numeric_limits<double>::quiet_NaN();
  double scaled_error = 0.0;
  std::size_t points = 0;
};
/// Throws gw::Error for fewer than two points, non-positive x, y or y_err, or equal x.
WeightedPowerLaw fit_power_law_weighted(const std::vector<double>& x, const std::vector<double>& y,
                                        const std::vector<double>& y_error);

// ---- Convection intensity (eq. 5.39) -----------------------------------------------------------

/// C = (1/2) max_z (max_x v_z(x, z) - min_x v_z(x, z)) of a time-averaged x-z map (v_z from the
/// averaged momentum and mass densities), over the rows z whose every cell has packing fraction
/// >= min_packing (the dilute top and empty cells have no meaningful velocity). The error is
/// (1/2) sqrt(e_max^2 + e_min^2) from the standard errors of the two cells that give C.
struct ConvectionIntensity {
  double C = 0.0, error = 0.0;
  double z = 0.0;                 // centre of the row that gives C
  double x_up = 0.0, x_down = 0.0;  // centres of the cells with max and min v_z in that row
  std::size_t rows_used = 0;
};
/// Throws gw::Error if the set is not an x-z map, lacks velocity_z or packing_fraction, or no row
/// qualifies.
ConvectionIntensity convection_intensity(const fields::FieldSet& xz, double min_packing);

/// The critical shaking strength of one C(S) curve (thesis Fig. 5.5b): the first S at which the
/// piecewise-linear interpolation of C(S) (S increasing) crosses `threshold` upwards; threshold NaN
/// means halfway between the smallest and the largest C of the curve. The error propagates the
/// errors of the two bracketing C values (the threshold held fixed); found = false if C never
/// crosses it (S_star NaN).
struct Onset {
  double S_star = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
  double threshold = 0.0;
  bool found = false;
};
/// Throws gw::Error for fewer than two points, sizes that differ, or S not strictly increasing.
Onset critical_strength(const std::vector<double>& S, const std::vector<double>& C,
                        const std::vector<double>& C_error,
                        double threshold = std::numeric_limits<double>::quiet_NaN());

}  // namespace gw::compare::study
