// Means, standard errors, t quantiles (GSL), tau_int (FFTW), block lengths, block averages and the jackknife.
#include "gw/analysis/statistics.hpp"

#include <fftw3.h>
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "gw/common/error.hpp"

namespace gw::analysis {

double mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return x.empty() ? 0.0 : s / static_cast<double>(x.size());
}

double student_t_quantile(double upper_tail, double dof) { return gsl_cdf_tdist_Qinv(upper_tail, dof); }

double chi2_upper_tail(double chi2, double dof) { return gsl_cdf_chisq_Q(chi2, dof); }

double standard_error(const std::vector<double>& x) {
  if (x.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  const double n = static_cast<double>(x.size());
  return std::sqrt(s / (n - 1.0) / n);
}

double integrated_autocorrelation_time(const std::vector<double>& x) {
  const std::size_t N = x.size();
  if (N < 2) return 0.0;
  const double m = mean(x);
  // Autocovariance by FFT of the zero-padded series (padding to 2N avoids circular wrap).
  std::size_t L = 1;
  while (L < 2 * N) L <<= 1;
  const std::size_t nc = L / 2 + 1;
  double* in = fftw_alloc_real(L);
  fftw_complex* out = fftw_alloc_complex(nc);
  fftw_plan fwd = fftw_plan_dft_r2c_1d(static_cast<int>(L), in, out, FFTW_ESTIMATE);
  fftw_plan bwd = fftw_plan_dft_c2r_1d(static_cast<int>(L), out, in, FFTW_ESTIMATE);
  if (in == nullptr || out == nullptr || fwd == nullptr || bwd == nullptr) {
    if (fwd != nullptr) fftw_destroy_plan(fwd);
    if (bwd != nullptr) fftw_destroy_plan(bwd);
    fftw_free(in);
    fftw_free(out);
    throw Error("integrated_autocorrelation_time: cannot set up FFTW plans of length " + std::to_string(L));
  }
  for (std::size_t i = 0; i < L; ++i) in[i] = i < N ? x[i] - m : 0.0;
  fftw_execute(fwd);
  for (std::size_t k = 0; k < nc; ++k) {
    out[k][0] = out[k][0] * out[k][0] + out[k][1] * out[k][1];
    out[k][1] = 0.0;
  }
  fftw_execute(bwd);
  const double c0 = in[0];
  double tau = 0.0;
  if (c0 > 1e-300 * static_cast<double>(L)) {
    // Sokal: tau(M) = 1/2 + sum_{t=1}^{M} rho(t); smallest M with M >= 5 tau(M).
    tau = 0.5;
    const std::size_t maxM = N / 2;
    for (std::size_t t = 1; t <= maxM; ++t) {
      tau += in[t] / c0;
      if (static_cast<double>(t) >= 5.0 * tau) break;
    }
    tau = std::max(tau, 0.5);
  }
  fftw_destroy_plan(fwd);
  fftw_destroy_plan(bwd);
  fftw_free(in);
  fftw_free(out);
  return tau;
}

BlockLength choose_block_length(std::int64_t N, std::int64_t granule, double tau, const BlockRule& rule) {
  BlockLength out;
  const double g = std::max(1.0, 2.0 * tau);  // statistical inefficiency
  std::int64_t target = rule.block_length > 0 ? rule.block_length
                                              : static_cast<std::int64_t>(std::ceil(rule.block_factor * g));
  target = std::max<std::int64_t>(target, 1);
  out.samples = granule * ((target + granule - 1) / granule);
  if (rule.block_length <= 0 && N / out.samples < rule.min_blocks) {
    // Too few samples for blocks that long: keep min_blocks blocks and say the error bars may be
    // too small (correlated blocks).
    out.adequate = false;
    out.samples = std::max(granule, (N / std::max<std::int64_t>(rule.min_blocks, 1)) / granule * granule);
  }
  return out;
}

Jackknife::Jackknife(std::size_t quantities) : s1_(quantities, 0.0), s2_(quantities, 0.0) {}

void Jackknife::add(std::span<const double> leave_one_out) {
  if (leave_one_out.size() != s1_.size())
    throw Error("jackknife: replicate of " + std::to_string(leave_one_out.size()) + " values, expected " +
                std::to_string(s1_.size()));
  for (std::size_t i = 0; i < s1_.size(); ++i) {
    s1_[i] += leave_one_out[i];
    s2_[i] += leave_one_out[i] * leave_one_out[i];
  }
  ++n_;
}

std::vector<double> Jackknife::errors() const {
  std::vector<double> err(s1_.size(), std::numeric_limits<double>::quiet_NaN());
  if (n_ < 2) return err;
  const double n = static_cast<double>(n_);
  for (std::size_t i = 0; i < err.size(); ++i) {
    const double m = s1_[i] / n;
    // (n-1)/n sum (theta - m)^2 = (n-1) (<theta^2> - m^2); clamped: round-off can make it negative.
    const double var = std::max(0.0, s2_[i] / n - m * m);
    err[i] = std::sqrt((n - 1.0) * var);
  }
  return err;
}

MeanEstimate block_average(const std::vector<double>& x, const BlockRule& rule) {
  MeanEstimate r;
  const auto N = static_cast<std::int64_t>(x.size());
  r.info.samples = N;
  if (N == 0) return r;
  r.info.tau_int = integrated_autocorrelation_time(x);
  const BlockLength B = choose_block_length(N, 1, r.info.tau_int, rule);
  r.info.block_length = B.samples;
  r.info.adequate = B.adequate;
  const std::int64_t nb = std::max<std::int64_t>(1, N / B.samples);
  // Block sums and sizes; left-over samples join the last block.
  std::vector<double> sum(static_cast<std::size_t>(nb), 0.0);
  std::vector<double> cnt(static_cast<std::size_t>(nb), 0.0);
  double total = 0.0;
  for (std::int64_t i = 0; i < N; ++i) {
    const auto b = static_cast<std::size_t>(std::min(i / B.samples, nb - 1));
    sum[b] += x[static_cast<std::size_t>(i)];
    cnt[b] += 1.0;
    total += x[static_cast<std::size_t>(i)];
  }
  r.mean = total / static_cast<double>(N);
  r.info.blocks = nb;
  Jackknife jk(1);
  for (std::size_t b = 0; b < sum.size(); ++b) {
    const double loo = (total - sum[b]) / (static_cast<double>(N) - cnt[b]);
    jk.add({&loo, 1});
  }
  r.error = jk.errors().front();
  return r;
}

}  // namespace gw::analysis
