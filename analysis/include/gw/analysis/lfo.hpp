#pragma once
// Low-frequency oscillations (LFOs) of a vibrated granular column: spectral analysis of the
// centre-of-mass series z_cm(t) and the two model frequencies of thesis sec. 2.3-2.4.
// Pure analysis of sampled data; it knows nothing about the engine. Definitions, conventions and
// the choices made where the thesis is vague are in docs/lfo.md.
//
// Units: whatever the series uses (the workbench: d = m = g = 1, time in sqrt(d/g)). Frequencies
// are ANGULAR, omega = 2 pi f, like the drive frequency omega_f of the thesis.
#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gw/common/provenance.hpp"

namespace gw::analysis::lfo {

/// A uniformly sampled series: value[i] is the sample at time t0 + i * dt.
struct Series {
  double t0 = 0.0;
  double dt = 0.0;
  std::vector<double> value;
  double time(std::size_t i) const { return t0 + static_cast<double>(i) * dt; }
};

/// The samples with time >= t_transient (the thesis discards the first 1000 T).
Series discard_transient(const Series& s, double t_transient);

/// Every `stride`-th sample starting at `offset`: a series sampled every 0.05 T (stride 20)
/// becomes a stroboscopic one (one sample per period at a fixed drive phase).
Series stroboscopic(const Series& s, std::size_t stride, std::size_t offset = 0);

/// Population standard deviation (1/n) of the samples: A_0 of one run, thesis sec. 2.2.
double standard_deviation(const std::vector<double>& x);

// ---------------------------------------------------------------------------------------------
// Power spectrum
// ---------------------------------------------------------------------------------------------

enum class Window { rectangular, hann };
std::string to_string(Window w);

/// Window values for a segment of length n. Hann is the periodic (DFT-even) form
/// w_j = (1 - cos(2 pi j / n)) / 2, whose leakage of a bin-centred sine is exactly 3 bins.
std::vector<double> window_values(Window w, std::size_t n);

struct SpectrumOptions {
  Window window = Window::hann;
  /// Welch segment length in samples; 0 = each run is one segment (a plain periodogram).
  std::size_t segment_length = 0;
  /// Overlap of consecutive Welch segments as a fraction of the segment length, in [0, 1).
  double overlap = 0.5;
};

/// One-sided power spectral density of the segments, averaged over runs and segments.
/// Each segment x is mean-removed, multiplied by the window and divided by sqrt(U), U = mean of
/// the squared window ("power normalisation"); with y that normalised segment,
///   sum_k psd[k] * domega == (1/L) sum_j y_j^2     (Parseval, exact; DC and Nyquist included),
/// and for a stationary process psd(omega) estimates the one-sided spectral density per unit
/// angular frequency, whose integral over [0, pi/dt] is the variance.
struct Spectrum {
  std::vector<double> omega;      // bin k: omega_k = k * domega, k = 0 .. L/2
  std::vector<double> psd;        // mean over runs and segments
  std::vector<double> psd_error;  // standard error of psd (see docs/lfo.md); 0 with one segment
  double domega = 0.0;            // 2 pi / (L dt)
  double dt = 0.0;
  std::size_t segment_length = 0;
  std::size_t runs = 0;
  std::size_t segments_per_run = 0;
  Window window = Window::hann;
};

/// Spectrum of independent runs of equal length and equal dt (throws gw::InputError otherwise).
Spectrum power_spectrum(const std::vector<Series>& runs, const SpectrumOptions& opt = {});

/// sum of psd[k] * domega over the bins with omega_lo <= omega_k <= omega_hi.
double band_power(const Spectrum& s, double omega_lo, double omega_hi);

// ---------------------------------------------------------------------------------------------
// LFO peak, I_0
// ---------------------------------------------------------------------------------------------

struct PeakOptions {
  double omega_drive = 0.0;  // drive angular frequency omega_f (required, > 0)
  /// Search range [search_min, search_max]; search_max <= 0 means omega_drive (the LFO is
  /// sought below the drive frequency, as in the thesis). DC (k = 0) is never searched.
  double search_min = 0.0;
  double search_max = 0.0;
  /// Bins with |omega - j omega_drive / subharmonic| <= halfwidth are excluded for all j >= 1,
  /// halfwidth = max(harmonic_halfwidth * omega_drive, harmonic_min_bins * domega).
  /// subharmonic = 2 also removes period-doubling lines at odd multiples of omega_drive / 2.
  double harmonic_halfwidth = 0.05;
  double harmonic_min_bins = 8.0;
  int subharmonic = 1;
  /// Low-frequency asymptote for I_0: mean psd over the bins 0 < omega_k <= fraction * omega_0
  /// (at least bin 1).
  double low_band_fraction = 0.25;
};

struct Peak {
  double omega = 0.0;   // refined peak position omega_0
  double power = 0.0;   // refined peak psd value
  std::size_t bin = 0;  // bin of the largest searched psd value
  double offset = 0.0;  // refinement, in bins: omega = (bin + offset) * domega, |offset| <= 1/2
  bool local_maximum = false;  // false: the maximum sits on the edge of the search range
  std::size_t searched_bins = 0;
};

/// Largest psd value over the searched bins, refined by a parabola through the logarithms of the
/// three bins around it (exact for a Gaussian peak). Throws gw::InputError if nothing is searched.
Peak find_lfo_peak(const Spectrum& s, const PeakOptions& opt);
/// find_lfo_peak, or nothing when no bin lies in the search range (a spectrum too coarse for it).
std::optional<Peak> search_lfo_peak(const Spectrum& s, const PeakOptions& opt);

/// True if bin omega lies in an excluded band around a drive harmonic.
bool near_drive_harmonic(double omega, double domega, const PeakOptions& opt);

struct Intensity {
  double low_frequency_power = 0.0;  // P_low, the low-frequency asymptote of the spectrum
  std::size_t low_band_bins = 0;
  double I0 = 0.0;                   // (P(omega_0) - P_low) / P_low
};

/// Relative intensity of the LFO peak (thesis sec. 2.2, Fig. 2.6b): the distance from the
/// low-frequency asymptotic value of the spectrum to the maximum of the broad peak, normalised
/// by the asymptotic value.
Intensity relative_intensity(const Spectrum& s, const Peak& peak, const PeakOptions& opt);

// ---------------------------------------------------------------------------------------------
// Two-phase model frequencies from a density profile (thesis (2.23), (2.25))
// ---------------------------------------------------------------------------------------------

/// Density (packing fraction, number or mass density: the predictions do not depend on the
/// scale) in bins of equal width centred on z.
struct Profile {
  std::vector<double> z;
  std::vector<double> density;
};

struct ModelOptions {
  double g = 1.0;
  double gamma = 5.0 / 3.0;  // adiabatic index of a monatomic ideal gas, (2.25)
  /// Mean position of the bottom wall b; default: the lower edge of the first bin.
  std::optional<double> z_bottom;
  /// Interface xi between gas and solid; default: the centre of mass of the profile (the thesis
  /// identifies xi with z_cm; the centre of mass of the time-averaged profile is <z_cm>).
  std::optional<double> z_interface;
  /// The solid region ends (s) at the upper edge of the last bin, scanning up from the densest
  /// bin above xi, whose density is >= solid_threshold * that maximum. Particles above it are in
  /// free flight and are not counted in m_s (thesis sec. 2.3).
  double solid_threshold = 0.5;
};

/// Time-averaged number density centred on the instantaneous centre of mass,
/// rho*(z') = <rho(z' + z_cm(t), t)>_t (thesis sec. 2.3: "makes all profiles directly
/// comparable"), accumulated from snapshots of particle-centre heights. Bins of `bin_width`
/// cover z' in [-half_range, half_range); particles outside are counted in outside_fraction().
class CentredProfile {
 public:
  CentredProfile(double bin_width, double half_range, double base_area);
  /// One snapshot: particle-centre heights and the bottom wall position b(t) at that instant.
  void add(const std::vector<double>& heights, double z_wall);
  std::size_t snapshots() const { return snapshots_; }
  /// <z_cm - b>: the mean height of the centre of mass above the wall (h_g of the model).
  double mean_height_above_wall() const;
  double outside_fraction() const;
  /// Number per unit volume: count / (snapshots * bin_width * base_area); z is z' = z - z_cm.
  Profile profile() const;
  /// `base` with z_interface = 0 (the centre of mass) and z_bottom = -<z_cm - b>.
  ModelOptions model_options(ModelOptions base = {}) const;

  /// What has been accumulated, for checkpoints: restore(state()) continues bit for bit.
  struct State {
    std::vector<double> counts;
    std::size_t snapshots = 0;
    double particles = 0.0, outside = 0.0, sum_height = 0.0;
  };
  State state() const { return {counts_, snapshots_, particles_, outside_, sum_height_}; }
  /// Throws gw::InputError if the state has another number of bins.
  void restore(const State& s);

 private:
  double width_, half_range_, area_;
  std::vector<double> counts_;
  std::size_t snapshots_ = 0;
  double particles_ = 0.0, outside_ = 0.0, sum_height_ = 0.0;
};

struct TwoPhase {
  double z_bottom = 0.0, z_interface = 0.0, z_top = 0.0;  // b, xi, s
  double h_g = 0.0;    // xi - b, gas height
  double h_s = 0.0;    // s - xi
  double rho_g = 0.0;  // mean density over [b, xi]
  double m_g = 0.0;    // rho_g h_g
  double m_s = 0.0;    // integral of the density over [xi, s] (mass per unit base area)
  double rho_s = 0.0;  // m_s / h_s
  double omega_continuum = 0.0;  // (2.23): sqrt(g rho_g / m_s)
  double omega_thermo = 0.0;     // (2.25): sqrt(gamma g / h_g)
};

/// Throws gw::InputError for fewer than two bins, unequal bin widths, sizes that differ,
/// negative densities, or b >= xi.
TwoPhase two_phase_model(const Profile& p, const ModelOptions& opt = {});

// ---------------------------------------------------------------------------------------------
// Amplitude and frequency of one series with block errors
// ---------------------------------------------------------------------------------------------

/// a0 and w0 of one z_cm series (thesis Fig. 5.4), in the series' units.
struct LfoEstimate {
  double a0 = 0.0, a0_error = 0.0;  // std(z_cm) within each block, averaged over the blocks; error from blocks
  double a0_whole = 0.0;            // std(z_cm) of the whole analysed series (inflated by any drift of the mean)
  /// First half of the blocks' mean z_cm minus the second half's, in units of its standard error
  /// (from the spread of the block means in each half); NaN with fewer than 4 blocks.
  double drift_z = 0.0;
  bool stationary = true;           // |drift_z| <= 3 (true when not tested)
  double w0 = 0.0, w0_error = 0.0;  // spectral peak (angular); error from blocks
  double I0 = 0.0;                  // relative peak intensity of the whole series
  bool w0_resolved = false;         // the peak is a local maximum, not the edge of the search range
                                    // (false: the run is too short to resolve the LFO; w0 is a bound)
  /// Why w0 (and I0) were not measured, empty when they were: no spectral bin of the blocks lies in
  /// the search range (w0, w0_error, I0 are then NaN; a0 is measured all the same).
  std::string w0_not_measured;
  std::size_t blocks = 0, samples = 0;
};

/// Discards t < t_transient and cuts the rest into `blocks` consecutive blocks. a0 = the mean over
/// the blocks of the population std within each block: a drift or jump of the mean between
/// blocks (a bed that settles) does not enter it, as it would the whole series' std (a0_whole).
/// w0 = peak of the Welch spectrum (Hann, segments of one block, 50 % overlap; find_lfo_peak below
/// omega_drive), an average over segments too. Errors: a0 and w0 estimated on each block alone,
/// the standard error of the block values (blocks much longer than the LFO period are nearly
/// independent). Stationarity: drift_z compares the two halves' mean z_cm. Blocks too short for
/// any frequency in the search range leave w0 not measured (w0_not_measured says why). Throws
/// gw::InputError for fewer than 2 blocks or blocks of fewer than 16 samples.
LfoEstimate estimate_lfo(const Series& z, double t_transient, double omega_drive, std::size_t blocks);

// ---------------------------------------------------------------------------------------------
// Whole analysis and output
// ---------------------------------------------------------------------------------------------

struct AnalysisOptions {
  double t_transient = 0.0;  // samples before this time are discarded from every run
  SpectrumOptions spectrum;
  PeakOptions peak;
  ModelOptions model;
};

/// Is a series stationary? The first half of its blocks' means against the second half, in units
/// of the difference's standard error (from the spread of the block means in each half; the
/// blocks must be long against tau_int for that to hold), and the series' tau_int.
struct SeriesStationarity {
  double tau_int = 0.0;   // samples
  std::size_t blocks = 0;
  double drift_z = std::numeric_limits<double>::quiet_NaN();  // NaN with fewer than 4 blocks
  bool stationary = true;  // |drift_z| <= 3 (true when not tested)
};
/// The drift test of `x` cut into `blocks` consecutive blocks (the rest dropped).
SeriesStationarity series_stationarity(const std::vector<double>& x, std::size_t blocks);

struct Analysis {
  Spectrum spectrum;
  Peak peak;
  Intensity intensity;
  double omega0 = 0.0;      // = peak.omega
  double peak_power = 0.0;  // = peak.power
  double I0 = 0.0;          // = intensity.I0
  double A0 = 0.0;          // mean over runs of std(z_cm) after the transient, sec. 2.2
  double A0_error = 0.0;    // standard error of that mean (0 for one run)
  std::size_t runs = 0;
  std::size_t segments = 0;  // per run
  std::optional<TwoPhase> model;
  std::vector<Series> series;  // the analysed runs (after the transient)
  std::vector<SeriesStationarity> stationarity;  // per run: 8 blocks (fewer for short series)
};

/// Discards the transient, computes the spectrum, peak, I_0, A_0 and, if a profile is given,
/// the model frequencies.
Analysis analyse(const std::vector<Series>& runs, const AnalysisOptions& opt,
                 const Profile* profile = nullptr);

/// Writes /spectrum/{omega,psd,psd_error}, /zcm/run_<i> (analysed series) and the scalar results
/// as attributes of /lfo (layout in docs/lfo.md), atomically (temp file + rename).
void write_hdf5(const std::filesystem::path& path, const Analysis& a,
                const Provenance* provenance = nullptr);

}  // namespace gw::analysis::lfo
