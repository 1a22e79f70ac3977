#pragma once
// Statistics of time series: means and standard errors of independent values, the integrated
// autocorrelation time, the block length derived from it, block averages and the jackknife over
// blocks (docs/analysis.md). Used by the coarse-grainer for its error bars and by the LFO and
// study estimators.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace gw::analysis {

/// Arithmetic mean; 0 for no values.
double mean(const std::vector<double>& x);

/// Standard error of the mean of independent values: sample standard deviation (1/(n-1)) over
/// sqrt(n). NaN for fewer than two values.
double standard_error(const std::vector<double>& x);

/// Student's t quantile: the t with probability `upper_tail` above it for `dof` degrees of
/// freedom (GSL's gsl_cdf_tdist_Qinv).
double student_t_quantile(double upper_tail, double dof);

/// The probability that a chi^2 variable of `dof` degrees of freedom exceeds `chi2` (GSL's
/// gsl_cdf_chisq_Q): the p-value of a fit's chi^2.
double chi2_upper_tail(double chi2, double dof);

/// Integrated autocorrelation time (in samples) of a series, tau = 1/2 + sum_t rho(t), with
/// Sokal's automatic window (smallest M with M >= 5 tau(M), M <= N/2). The autocovariance comes
/// from an FFT of the zero-padded series, O(N log N). Returns 0.5 for white noise (up to noise)
/// and for any series the window cuts below 0.5, 0 for a constant series or fewer than 2 samples.
double integrated_autocorrelation_time(const std::vector<double>& x);

/// How blocks for error bars are sized.
struct BlockRule {
  std::int64_t block_length = 0;  // samples per block; 0 = block_factor x (2 tau_int)
  double block_factor = 10.0;
  std::int64_t min_blocks = 16;   // an automatic length leaving fewer blocks is shortened
};

struct BlockLength {
  std::int64_t samples = 1;  // samples per block, a multiple of the granule
  bool adequate = true;      // false: shortened to keep min_blocks blocks (blocks may be correlated)
};

/// Block length for N samples with integrated autocorrelation time tau: rule.block_length, or
/// ceil(block_factor x max(1, 2 tau)); rounded up to a multiple of `granule` (samples that are
/// already summed in groups of that size). An automatic length that leaves fewer than min_blocks
/// blocks is cut to floor(N / min_blocks) (whole granules, at least one) and flagged inadequate.
BlockLength choose_block_length(std::int64_t N, std::int64_t granule, double tau, const BlockRule& rule);

/// How the error bars of one result were formed.
struct BlockInfo {
  std::int64_t samples = 0;       // samples used
  std::int64_t blocks = 0;        // independent blocks (or runs)
  std::int64_t block_length = 0;  // samples per block (0 for independent runs)
  double tau_int = 0.0;           // integrated autocorrelation time (samples) the length came from
  bool independent_runs = false;  // blocks are independent runs, not pieces of one series
  bool adequate = true;           // false when blocks had to be shorter than the rule asked
};

/// Jackknife over leave-one-out estimates of several quantities at once, one replicate (the
/// estimates from all blocks but one) at a time:
///   error_i = sqrt((n-1)/n sum_b (theta_(b),i - mean_b theta_(b),i)^2),
/// computed from the running sums of theta and theta^2 (no replicate is stored).
class Jackknife {
 public:
  explicit Jackknife(std::size_t quantities);
  /// One replicate: theta_(b) for every quantity (size = quantities).
  void add(std::span<const double> leave_one_out);
  std::size_t replicates() const { return n_; }
  /// Standard errors; NaN for fewer than two replicates.
  std::vector<double> errors() const;

 private:
  std::vector<double> s1_, s2_;
  std::size_t n_ = 0;
};

/// Mean of a single series and its standard error by the jackknife over contiguous blocks sized
/// by `rule` from the series' own tau_int (left-over samples join the last block). For equal
/// blocks the jackknife error equals the standard error of the block means. error is NaN with
/// fewer than two blocks.
struct MeanEstimate {
  double mean = 0.0;
  double error = 0.0;
  BlockInfo info;
};
MeanEstimate block_average(const std::vector<double>& x, const BlockRule& rule = {});

}  // namespace gw::analysis
