// Unit tests of the LFO analysis (gw::analysis::lfo) on synthetic signals with known spectra,
// and of the block errors of a0 and w0 (estimate_lfo).
// Drive as in the thesis column runs: omega_f = 12 (S = 144 at A = 1), sampling dt = 0.05 T.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include "gw/common/error.hpp"
#include "gw/analysis/lfo.hpp"

namespace lfo = gw::analysis::lfo;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDrive = 12.0;
const double kDt = 0.05 * 2.0 * kPi / kDrive;

struct Sine {
  double amplitude, omega, phase;
};

lfo::Series sines(std::size_t n, const std::vector<Sine>& parts, double offset = 0.0) {
  lfo::Series s{0.0, kDt, std::vector<double>(n, offset)};
  for (std::size_t j = 0; j < n; ++j)
    for (const auto& p : parts) s.value[j] += p.amplitude * std::sin(p.omega * s.time(j) + p.phase);
  return s;
}

lfo::Series white(std::size_t n, std::uint64_t seed, double mean = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(mean, 1.0);
  lfo::Series s{0.0, kDt, std::vector<double>(n)};
  for (auto& v : s.value) v = normal(rng);
  return s;
}

// Mean square of the mean-removed, windowed, power-normalised segment, computed independently
// of the library (its window formulas written out here).
double normalised_mean_square(const double* x, std::size_t L, bool hann) {
  double m = 0.0;
  for (std::size_t j = 0; j < L; ++j) m += x[j];
  m /= static_cast<double>(L);
  double U = 0.0, sum = 0.0;
  for (std::size_t j = 0; j < L; ++j) {
    const double w = hann ? 0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(j) / static_cast<double>(L)) : 1.0;
    U += w * w;
    sum += (x[j] - m) * (x[j] - m) * w * w;
  }
  return sum / U;  // (1/L) sum y^2 with y = w (x - m) / sqrt(U), U = (1/L) sum w^2
}

double total_power(const lfo::Spectrum& s) {
  double p = 0.0;
  for (double v : s.psd) p += v * s.domega;
  return p;
}

lfo::PeakOptions drive_options() {
  lfo::PeakOptions o;
  o.omega_drive = kDrive;
  return o;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST(LfoSeries, TransientAndStroboscopicSampling) {
  lfo::Series s{2.0, 0.5, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  const auto d = lfo::discard_transient(s, 3.2);  // times 2.0, 2.5, 3.0 dropped
  EXPECT_DOUBLE_EQ(d.t0, 3.5);
  EXPECT_EQ(d.value, (std::vector<double>{3, 4, 5, 6, 7, 8, 9}));
  const auto st = lfo::stroboscopic(s, 4, 1);
  EXPECT_DOUBLE_EQ(st.t0, 2.5);
  EXPECT_DOUBLE_EQ(st.dt, 2.0);
  EXPECT_EQ(st.value, (std::vector<double>{1, 5, 9}));
  EXPECT_THROW(lfo::stroboscopic(s, 0), gw::InputError);
}

TEST(LfoSpectrum, ParsevalHoldsForWindowedNormalisedSignal) {
  for (bool hann : {false, true})
    for (std::size_t n : {1000u, 999u}) {  // even (Nyquist bin) and odd lengths
      SCOPED_TRACE(testing::Message() << "hann " << hann << " n " << n);
      const auto x = white(n, 7 + n, 3.0);
      lfo::SpectrumOptions o;
      o.window = hann ? lfo::Window::hann : lfo::Window::rectangular;
      const auto s = lfo::power_spectrum({x}, o);
      EXPECT_EQ(s.psd.size(), n / 2 + 1);
      EXPECT_NEAR(s.domega, 2.0 * kPi / (static_cast<double>(n) * kDt), 1e-15);
      const double expected = normalised_mean_square(x.value.data(), n, hann);
      EXPECT_NEAR(total_power(s), expected, 1e-12 * expected) << "hann " << hann << " n " << n;
      if (!hann) {
        EXPECT_NEAR(total_power(s), std::pow(lfo::standard_deviation(x.value), 2), 1e-12 * expected);
      }
    }
}

TEST(LfoSpectrum, ParsevalHoldsForWelchEnsembles) {
  const std::size_t n = 1000, L = 256;
  std::vector<lfo::Series> runs{white(n, 1), white(n, 2), white(n, 3)};
  lfo::SpectrumOptions o;
  o.segment_length = L;
  o.overlap = 0.5;
  const auto s = lfo::power_spectrum(runs, o);
  ASSERT_EQ(s.segments_per_run, (n - L) / 128 + 1);
  EXPECT_EQ(s.runs, 3u);
  double expected = 0.0;
  for (const auto& r : runs)
    for (std::size_t k = 0; k < s.segments_per_run; ++k)
      expected += normalised_mean_square(r.value.data() + 128 * k, L, true);
  expected /= static_cast<double>(3 * s.segments_per_run);
  EXPECT_NEAR(total_power(s), expected, 1e-12 * expected);
  // Unequal runs cannot be averaged.
  runs.push_back(white(n - 1, 4));
  EXPECT_THROW(lfo::power_spectrum(runs, o), gw::InputError);
}

TEST(LfoSpectrum, BinCentredSineHasExactHannPeak) {
  // A sine exactly on bin 40: the periodic Hann window spreads it over bins 39..41 with powers
  // 1/4 : 1 : 1/4, so the peak psd is (a^2/2) / (1.5 domega) and the refinement offset is 0.
  const std::size_t n = 4096;
  const double domega = 2.0 * kPi / (static_cast<double>(n) * kDt);
  const double a = 1.7;
  const auto s = lfo::power_spectrum({sines(n, {{a, 40 * domega, 0.4}})});
  auto o = drive_options();
  const auto p = lfo::find_lfo_peak(s, o);
  EXPECT_EQ(p.bin, 40u);
  EXPECT_TRUE(p.local_maximum);
  EXPECT_NEAR(p.offset, 0.0, 1e-9);
  EXPECT_NEAR(p.power, a * a / 2.0 / (1.5 * domega), 1e-9 * p.power);
  EXPECT_NEAR(s.psd[39] / s.psd[40], 0.25, 1e-9);
  EXPECT_NEAR(lfo::band_power(s, 38.5 * domega, 41.5 * domega), a * a / 2.0, 1e-9);
}

TEST(LfoSpectrum, SumOfSinesPeaksAtRightFrequencyWithRightPower) {
  // Off-bin sines (0.48 and 0.27 bins off) plus strong drive lines at omega_f and 2 omega_f.
  const std::size_t n = 1 << 14;
  const double domega = 2.0 * kPi / (static_cast<double>(n) * kDt);
  const Sine lfo_line{2.0, 20.48 * domega, 0.1}, second{0.5, 170.27 * domega, 1.3};
  const auto x = sines(n, {lfo_line, second, {5.0, kDrive, 0.3}, {1.0, 2 * kDrive, 2.0}}, 7.0);
  const auto s = lfo::power_spectrum({x});
  // Gaussian (log-parabola) interpolation of the Hann main lobe is biased by at most 0.016 bin
  // (measured over offsets 0 .. 0.5, worst near 0.3); 0.03 bin is the stated tolerance.
  auto o = drive_options();
  const auto p = lfo::find_lfo_peak(s, o);
  EXPECT_TRUE(p.local_maximum);
  EXPECT_NEAR(p.omega, lfo_line.omega, 0.03 * domega);
  o.search_min = 2.0;
  o.search_max = 4.0;
  const auto p2 = lfo::find_lfo_peak(s, o);
  EXPECT_NEAR(p2.omega, second.omega, 0.03 * domega);
  // Power of each line: the psd summed over +-8 bins holds all but ~1e-5 of a^2/2 (Hann
  // sidelobes fall off as the 6th power of the distance in bins).
  for (const auto& line : {lfo_line, second, Sine{5.0, kDrive, 0}, Sine{1.0, 2 * kDrive, 0}}) {
    const double band = lfo::band_power(s, line.omega - 8 * domega, line.omega + 8 * domega);
    EXPECT_NEAR(band, line.amplitude * line.amplitude / 2, 1e-4 * line.amplitude * line.amplitude)
        << "line at " << line.omega;
  }
  // Total power = variance sum a^2/2 (the windowed mean square differs by ~1e-4 here).
  EXPECT_NEAR(total_power(s), (2.0 + 0.125 + 12.5 + 0.5), 0.01);
}

TEST(LfoPeak, DriveHarmonicsAreExcludedFromTheSearch) {
  auto o = drive_options();
  EXPECT_TRUE(lfo::near_drive_harmonic(kDrive, 0.001, o));
  EXPECT_TRUE(lfo::near_drive_harmonic(2 * kDrive + 0.5, 0.001, o));  // half-width 0.6
  EXPECT_FALSE(lfo::near_drive_harmonic(2 * kDrive + 0.7, 0.001, o));
  EXPECT_FALSE(lfo::near_drive_harmonic(0.5 * kDrive, 0.001, o));
  EXPECT_FALSE(lfo::near_drive_harmonic(0.3, 0.001, o));
  EXPECT_TRUE(lfo::near_drive_harmonic(kDrive + 0.7, 0.1, o));  // 8-bin minimum half-width
  o.subharmonic = 2;
  EXPECT_TRUE(lfo::near_drive_harmonic(1.5 * kDrive, 0.001, o));

  // Lines at omega_f and 2 omega_f 10^5 and 10^4 times stronger (in power) than the LFO line;
  // the search runs up to 3 omega_f and still returns the LFO.
  const std::size_t n = 1 << 14;
  const double domega = 2.0 * kPi / (static_cast<double>(n) * kDt);
  const auto x = sines(n, {{0.02, 0.4, 0.0}, {6.0, kDrive, 0.2}, {2.0, 2 * kDrive, 1.0}});
  auto wide = drive_options();
  wide.search_max = 3 * kDrive;
  const auto s = lfo::power_spectrum({x});
  const auto p = lfo::find_lfo_peak(s, wide);
  EXPECT_NEAR(p.omega, 0.4, 0.03 * domega);
  // Only drive lines (plus weak white noise): the pick is never inside a drive band.
  auto y = white(n, 11);
  for (std::size_t j = 0; j < n; ++j)
    y.value[j] = 1e-3 * y.value[j] + 6.0 * std::sin(kDrive * y.time(j)) + 2.0 * std::sin(2 * kDrive * y.time(j));
  const auto sy = lfo::power_spectrum({y});
  const auto py = lfo::find_lfo_peak(sy, wide);
  EXPECT_FALSE(lfo::near_drive_harmonic(py.omega, sy.domega, wide));
  EXPECT_LT(py.omega, 3 * kDrive);
  // The unexcluded maximum would be the drive line.
  std::size_t kmax = 1;
  for (std::size_t k = 1; k < sy.psd.size(); ++k)
    if (sy.psd[k] > sy.psd[kmax]) kmax = k;
  EXPECT_NEAR(sy.omega[kmax], kDrive, sy.domega);
}

// ---------------------------------------------------------------------------------------------
// AR(2): x_j = a1 x_{j-1} + a2 x_{j-2} + e_j, e_j ~ N(0, 1), a1 = 2 r cos(theta), a2 = -r^2.
// One-sided psd per unit angular frequency: P(w) = 2 dt / (2 pi) / |1 - a1 z - a2 z^2|^2 with
// z = exp(-i w dt); its maximum is at cos(w_p dt) = (1 + r^2) cos(theta) / (2 r).
namespace {

struct AR2 {
  double r = 0.9995;
  double omega_peak = 0.3;
  double cos_theta() const { return 2 * r * std::cos(omega_peak * kDt) / (1 + r * r); }
  double a1() const { return 2 * r * cos_theta(); }
  double a2() const { return -r * r; }
  double psd(double w) const {
    const double c1 = std::cos(w * kDt), s1 = std::sin(w * kDt);
    const double c2 = std::cos(2 * w * kDt), s2 = std::sin(2 * w * kDt);
    const double re = 1 - a1() * c1 - a2() * c2, im = a1() * s1 + a2() * s2;
    return 2 * kDt / (2 * kPi) / (re * re + im * im);
  }
  // n samples after a discarded transient of 20/(1-r) samples, plus a drive line.
  lfo::Series run(std::size_t n, std::uint64_t seed, double drive_amplitude) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const auto transient = static_cast<std::size_t>(20.0 / (1 - r));
    lfo::Series s{0.0, kDt, std::vector<double>(n)};
    double x1 = 0, x2 = 0;
    for (std::size_t j = 0; j < transient + n; ++j) {
      const double x = a1() * x1 + a2() * x2 + normal(rng);
      x2 = x1;
      x1 = x;
      if (j >= transient) s.value[j - transient] = x;
    }
    for (std::size_t j = 0; j < n; ++j) s.value[j] += drive_amplitude * std::sin(kDrive * s.time(j));
    return s;
  }
};

// Relative rms deviation of the estimated psd from the exact one over bins in [lo, hi].
double relative_rms(const lfo::Spectrum& s, const AR2& ar, double lo, double hi, double* mean_ratio) {
  double sum = 0, sum2 = 0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < s.psd.size(); ++k)
    if (s.omega[k] >= lo && s.omega[k] <= hi) {
      const double q = s.psd[k] / ar.psd(s.omega[k]);
      sum += q;
      sum2 += (q - 1) * (q - 1);
      ++count;
    }
  *mean_ratio = sum / static_cast<double>(count);
  return std::sqrt(sum2 / static_cast<double>(count));
}

}  // namespace

TEST(LfoAR2, ResonanceFoundThroughStrongDriveLine) {
  const AR2 ar;
  const double line = 2000.0;  // drive line power a^2/2 = 2e6, ~50 times the AR(2) variance
  std::vector<lfo::Series> runs;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) runs.push_back(ar.run(1 << 18, seed, line));
  lfo::SpectrumOptions so;
  so.segment_length = 1 << 17;  // 3 Welch segments per run, domega = 0.0018
  const auto s = lfo::power_spectrum(runs, so);
  EXPECT_EQ(s.segments_per_run, 3u);
  const auto p = lfo::find_lfo_peak(s, drive_options());
  EXPECT_TRUE(p.local_maximum);
  // Peak half-width ~ (1 - r)/dt = 0.019. 48 segments (~40 independent) give a relative psd
  // scatter eps ~ 0.16 per bin; bins within |w - w_p| < hw sqrt(eps) ~ 0.008 compete for the
  // maximum. Measured over 6 independent 16-run ensembles: error rms 0.005, max 0.008.
  // Tolerance 0.015 (5% of w_p, ~3 sigma).
  EXPECT_NEAR(p.omega, ar.omega_peak, 0.015);
  // The peak height: the maximum of the ~4 competing noisy bins is biased upward by ~eps; the
  // 6 ensembles gave ratios 0.96 .. 1.25 (mean 1.13, rms scatter 0.11). Stated: 1.15 +- 0.3.
  EXPECT_NEAR(p.power / ar.psd(ar.omega_peak), 1.15, 0.3);
  // Physical units: away from the peak the mean ratio to the exact psd is 1; ~2200 bins with
  // Hann-correlated neighbours (~1100 independent) of scatter 0.16: error 0.005, tolerance 0.02.
  double mean_ratio = 0;
  relative_rms(s, ar, 1.0, 5.0, &mean_ratio);
  EXPECT_NEAR(mean_ratio, 1.0, 0.02);
  // Psd error bars from the 16 independent runs describe the scatter: the mean squared
  // relative deviation from the exact psd equals the mean squared relative error bar (both
  // unbiased estimates of the variance; over ~2000 independent bins they agree within ~3%).
  double dev2 = 0, err2 = 0;
  for (std::size_t k = 0; k < s.psd.size(); ++k)
    if (s.omega[k] >= 1.0 && s.omega[k] <= 5.0) {
      const double exact = ar.psd(s.omega[k]);
      dev2 += std::pow((s.psd[k] - exact) / exact, 2);
      err2 += std::pow(s.psd_error[k] / exact, 2);
    }
  EXPECT_NEAR(std::sqrt(dev2 / err2), 1.0, 0.1);
}

TEST(LfoAR2, EnsembleAveragingReducesScatterAsOneOverSqrtRuns) {
  // Full-run Hann periodograms (no Welch). One periodogram of a Gaussian process has P/S
  // exponentially distributed: relative rms deviation 1. Averaging M = 16 runs gives 1/4.
  // Band [1, 5] holds ~4400 bins (~2000 independent): the rms estimates carry ~3% error.
  const AR2 ar;
  const std::size_t n = 1 << 18;
  std::vector<lfo::Series> runs;
  for (std::uint64_t seed = 101; seed <= 116; ++seed) runs.push_back(ar.run(n, seed, 50.0));
  double m1 = 0, m16 = 0;
  const double rms1 = relative_rms(lfo::power_spectrum({runs.front()}), ar, 1.0, 5.0, &m1);
  const double rms16 = relative_rms(lfo::power_spectrum(runs), ar, 1.0, 5.0, &m16);
  EXPECT_NEAR(rms1, 1.0, 0.1);
  EXPECT_NEAR(rms16, 0.25, 0.025);
  EXPECT_NEAR(rms1 / rms16, 4.0, 0.5);
  EXPECT_NEAR(m1, 1.0, 0.06);   // mean of ~2000 independent Exp(1): error 0.022
  EXPECT_NEAR(m16, 1.0, 0.02);  // error 0.0056
}

// ---------------------------------------------------------------------------------------------

TEST(LfoAmplitude, A0IsTheStandardDeviationAfterTheTransient) {
  // Two sines over whole periods of both (period 20 and 500 samples, 10000 samples):
  // population variance (a^2 + b^2)/2 exactly. The 100 transient samples (value 1000) are dropped.
  const std::size_t transient = 100, n = 10000;
  std::vector<lfo::Series> runs;
  std::vector<double> expected;
  for (double a : {1.5, 2.5}) {
    const double b = 0.8 * a;
    lfo::Series s{0.0, kDt, std::vector<double>(transient + n, 1000.0)};
    for (std::size_t j = 0; j < n; ++j) {
      const double jj = static_cast<double>(j);
      s.value[transient + j] = 10.0 + a * std::sin(2 * kPi * jj / 20 + 0.3) + b * std::sin(2 * kPi * jj / 500 + 1.1);
    }
    runs.push_back(s);
    expected.push_back(std::sqrt((a * a + b * b) / 2));
  }
  EXPECT_NEAR(lfo::standard_deviation(lfo::discard_transient(runs[0], 99.5 * kDt).value), expected[0], 1e-12);
  lfo::AnalysisOptions o;
  o.t_transient = 99.5 * kDt;
  o.peak = drive_options();
  const auto a = lfo::analyse(runs, o);
  EXPECT_EQ(a.series.front().value.size(), n);
  EXPECT_NEAR(a.A0, 0.5 * (expected[0] + expected[1]), 1e-12);
  EXPECT_NEAR(a.A0_error, 0.5 * std::abs(expected[0] - expected[1]), 1e-12);  // SE of 2 values
  // The LFO line (period 500 dt = 25 T, omega = 0.48) is the peak, on bin 20.
  EXPECT_NEAR(a.omega0, kDrive / 25, 1e-9);
}

TEST(LfoIntensity, I0OnConstructedSpectrum) {
  // P(w) = B + H exp(-(w - 0.3)^2 / (2 s^2)) on bins of 0.01: the maximum sits on bin 30, is
  // symmetric (offset 0) and equals B + H; P_low is the mean over 0 < w <= 0.075 (bins 1..7).
  lfo::Spectrum s;
  s.domega = 0.01;
  const double B = 2.0, H = 5.0, sig = 0.04;
  auto P = [&](double w) { return B + H * std::exp(-(w - 0.3) * (w - 0.3) / (2 * sig * sig)); };
  for (std::size_t k = 0; k <= 400; ++k) {
    s.omega.push_back(0.01 * static_cast<double>(k));
    s.psd.push_back(P(s.omega.back()));
  }
  const auto o = drive_options();
  const auto p = lfo::find_lfo_peak(s, o);
  EXPECT_EQ(p.bin, 30u);
  EXPECT_NEAR(p.offset, 0.0, 1e-9);
  EXPECT_NEAR(p.power, B + H, 1e-9);
  const auto in = lfo::relative_intensity(s, p, o);
  double low = 0;
  for (int k = 1; k <= 7; ++k) low += P(0.01 * k) / 7;
  EXPECT_EQ(in.low_band_bins, 7u);
  EXPECT_NEAR(in.low_frequency_power, low, 1e-12);
  EXPECT_NEAR(in.I0, (B + H - low) / low, 1e-9);
  EXPECT_NEAR(in.I0, 2.5, 1e-6);  // the Gaussian tail at w <= 0.075 is < 1e-6 of H
}

TEST(LfoPeak, LogParabolaRefinementIsExactForGaussianPeaks) {
  lfo::Spectrum s;
  s.domega = 0.01;
  for (std::size_t k = 0; k <= 400; ++k) {
    const double w = 0.01 * static_cast<double>(k);
    s.omega.push_back(w);
    s.psd.push_back(std::exp(3.0 - (w - 0.3137) * (w - 0.3137) / (2 * 0.02 * 0.02)));
  }
  const auto p = lfo::find_lfo_peak(s, drive_options());
  EXPECT_NEAR(p.omega, 0.3137, 1e-12);
  EXPECT_NEAR(p.power, std::exp(3.0), 1e-10);
  // A monotonic spectrum has no peak: the maximum is on the search edge.
  for (std::size_t k = 0; k < s.psd.size(); ++k) s.psd[k] = 1.0 / (1.0 + s.omega[k]);
  EXPECT_FALSE(lfo::find_lfo_peak(s, drive_options()).local_maximum);
  EXPECT_THROW(lfo::find_lfo_peak(s, lfo::PeakOptions{}), gw::InputError);  // no drive frequency
}

// ---------------------------------------------------------------------------------------------

namespace {
// Bins of 0.5 on [0, 15]: gas 0.05 on [0, 6), solid 0.5 on [6, 12), free-flight tail 0.01 on
// [12, 15). Mass 3.33, first moment 28.305: centre of mass 8.5.
lfo::Profile piecewise_profile() {
  lfo::Profile p;
  for (int i = 0; i < 30; ++i) {
    const double z = 0.25 + 0.5 * i;
    p.z.push_back(z);
    p.density.push_back(z < 6 ? 0.05 : (z < 12 ? 0.5 : 0.01));
  }
  return p;
}
}  // namespace

TEST(LfoModel, PredictionsOnPiecewiseProfile) {
  const auto m = lfo::two_phase_model(piecewise_profile());
  EXPECT_NEAR(m.z_bottom, 0.0, 1e-12);
  EXPECT_NEAR(m.z_interface, 8.5, 1e-12);
  EXPECT_NEAR(m.z_top, 12.0, 1e-12);  // tail 0.01 < 0.5 * 0.5: free flight, not solid
  EXPECT_NEAR(m.h_g, 8.5, 1e-12);
  EXPECT_NEAR(m.h_s, 3.5, 1e-12);
  EXPECT_NEAR(m.rho_g, (0.05 * 6 + 0.5 * 2.5) / 8.5, 1e-12);
  EXPECT_NEAR(m.m_g, 1.55, 1e-12);
  EXPECT_NEAR(m.m_s, 0.5 * 3.5, 1e-12);
  EXPECT_NEAR(m.rho_s, 0.5, 1e-12);
  EXPECT_NEAR(m.omega_continuum, std::sqrt((1.55 / 8.5) / 1.75), 1e-12);  // (2.23), g = 1
  EXPECT_NEAR(m.omega_thermo, std::sqrt((5.0 / 3.0) / 8.5), 1e-12);      // (2.25)

  // Explicit wall and interface inside bins: fractional bins are integrated exactly.
  lfo::ModelOptions o;
  o.z_bottom = 0.1;
  o.z_interface = 8.3;
  o.g = 2.0;
  o.gamma = 1.4;
  const auto m2 = lfo::two_phase_model(piecewise_profile(), o);
  EXPECT_NEAR(m2.rho_g, (0.05 * 5.9 + 0.5 * 2.3) / 8.2, 1e-12);
  EXPECT_NEAR(m2.m_s, 0.5 * 3.7, 1e-12);
  EXPECT_NEAR(m2.omega_continuum, std::sqrt(2.0 * (1.445 / 8.2) / 1.85), 1e-12);
  EXPECT_NEAR(m2.omega_thermo, std::sqrt(1.4 * 2.0 / 8.2), 1e-12);

  // A threshold below the tail density counts the tail as solid.
  lfo::ModelOptions all;
  all.solid_threshold = 0.01;
  const auto m3 = lfo::two_phase_model(piecewise_profile(), all);
  EXPECT_NEAR(m3.z_top, 15.0, 1e-12);
  EXPECT_NEAR(m3.m_s, 1.75 + 0.03, 1e-12);

  // Scale invariance: number density instead of packing fraction gives the same frequencies.
  auto scaled = piecewise_profile();
  for (auto& d : scaled.density) d *= 6 / kPi;
  EXPECT_NEAR(lfo::two_phase_model(scaled).omega_continuum, m.omega_continuum, 1e-12);
}

TEST(LfoModel, CentredProfileFromSnapshots) {
  // Two snapshots with the same shape relative to z_cm (3 and 4) and walls at 0 and 1:
  // z' = {-2, -1, 0, 3} both times; bins of 1 on [-5, 5); base area 2.
  lfo::CentredProfile acc(1.0, 5.0, 2.0);
  acc.add({1, 2, 3, 6}, 0.0);
  acc.add({2, 3, 4, 7}, 1.0);
  acc.add({100.0, 0.0}, 50.0);  // z' = +-50: outside the range
  EXPECT_EQ(acc.snapshots(), 3u);
  EXPECT_NEAR(acc.outside_fraction(), 0.2, 1e-15);
  EXPECT_NEAR(acc.mean_height_above_wall(), (3.0 + 3.0 + 0.0) / 3.0, 1e-15);
  const auto p = acc.profile();
  ASSERT_EQ(p.z.size(), 10u);
  const std::vector<double> expected{0, 0, 0, 2, 2, 2, 0, 0, 2, 0};  // counts in [-5,-4) .. [4,5)
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_NEAR(p.z[i], -4.5 + static_cast<double>(i), 1e-15);
    EXPECT_NEAR(p.density[i], expected[i] / (3 * 1.0 * 2.0), 1e-15);
  }
  const auto o = acc.model_options();
  EXPECT_EQ(*o.z_interface, 0.0);
  EXPECT_NEAR(*o.z_bottom, -2.0, 1e-15);
  const auto m = lfo::two_phase_model(p, o);
  EXPECT_NEAR(m.h_g, 2.0, 1e-15);
  EXPECT_NEAR(m.rho_g, (2.0 + 2.0) / 6.0 / 2.0, 1e-15);  // bins [-2,-1), [-1,0) over h_g = 2
  EXPECT_NEAR(m.z_top, 1.0, 1e-15);  // the densest bin above 0 is [0,1); [1,2) is empty
  EXPECT_NEAR(m.m_s, 2.0 / 6.0, 1e-15);
}

TEST(LfoModel, RejectsBadProfiles) {
  auto p = piecewise_profile();
  p.z[5] += 0.1;
  EXPECT_THROW(lfo::two_phase_model(p), gw::InputError);
  p = piecewise_profile();
  p.density.pop_back();
  EXPECT_THROW(lfo::two_phase_model(p), gw::InputError);
  lfo::ModelOptions o;
  o.z_bottom = 9.0;
  EXPECT_THROW(lfo::two_phase_model(piecewise_profile(), o), gw::InputError);
}

// ---------------------------------------------------------------------------------------------

namespace {
double read_attr(hid_t obj, const char* name) {
  double x = std::nan("");
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_DOUBLE, &x);
  H5Aclose(a);
  return x;
}
std::vector<double> read_dataset(hid_t file, const char* name) {
  const hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  std::vector<double> v(n);
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(ds);
  return v;
}
}  // namespace

TEST(LfoOutput, Hdf5RoundTrip) {
  const auto dir = std::filesystem::path(GW_BINARY_DIR) / "test_lfo_output";
  std::filesystem::create_directories(dir);
  const auto path = dir / "lfo.h5";
  std::filesystem::remove(path);
  std::vector<lfo::Series> runs;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    auto r = white(4200, seed);
    for (std::size_t j = 0; j < r.value.size(); ++j) r.value[j] += 3 * std::sin(0.5 * r.time(j));
    runs.push_back(r);
  }
  lfo::AnalysisOptions o;
  o.t_transient = 200 * kDt - 1e-9;
  o.peak = drive_options();
  const auto prof = piecewise_profile();
  const auto a = lfo::analyse(runs, o, &prof);
  gw::Provenance prov = gw::make_provenance("particles", "test_lfo");
  lfo::write_hdf5(path, a, &prov);

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(read_dataset(f, "/spectrum/psd"), a.spectrum.psd);
  EXPECT_EQ(read_dataset(f, "/spectrum/omega"), a.spectrum.omega);
  EXPECT_EQ(read_dataset(f, "/zcm/run_1"), a.series[1].value);
  EXPECT_EQ(a.series[1].value.size(), 4000u);
  const hid_t g = H5Gopen2(f, "/lfo", H5P_DEFAULT);
  EXPECT_DOUBLE_EQ(read_attr(g, "omega0"), a.omega0);
  EXPECT_DOUBLE_EQ(read_attr(g, "A0"), a.A0);
  EXPECT_DOUBLE_EQ(read_attr(g, "I0"), a.I0);
  EXPECT_DOUBLE_EQ(read_attr(g, "omega_thermo_2_25"), a.model->omega_thermo);
  H5Gclose(g);
  const hid_t ds = H5Dopen2(f, "/zcm/run_0", H5P_DEFAULT);
  EXPECT_DOUBLE_EQ(read_attr(ds, "t0"), 200 * kDt);
  H5Dclose(ds);
  EXPECT_GT(H5Lexists(f, "/provenance", H5P_DEFAULT), 0);
  H5Fclose(f);
  EXPECT_NEAR(a.omega0, 0.5, 0.5 * a.spectrum.domega);

  // An unwritable target throws and leaves nothing behind.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  EXPECT_THROW(lfo::write_hdf5(dir / "missing" / "lfo.h5", a), gw::Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
}

TEST(LfoSpectrum, StroboscopicSamplingRemovesTheDriveLine) {
  // Sampled every 0.05 T, the drive line dominates; sampled once per period at a fixed phase it
  // is a constant, removed with the mean, and the LFO line (20 full cycles in the run) remains
  // with its full power a^2/2 and its frequency on bin 20.
  const std::size_t periods = 4096;
  const double w_lfo = 20 * kDrive / static_cast<double>(periods);
  const auto x = sines(20 * periods, {{1.2, w_lfo, 0.7}, {8.0, kDrive, 0.3}});
  const auto strobe = lfo::stroboscopic(x, 20, 5);
  ASSERT_EQ(strobe.value.size(), periods);
  const auto s = lfo::power_spectrum({strobe});
  EXPECT_NEAR(s.domega, kDrive / static_cast<double>(periods), 1e-12);
  const auto p = lfo::find_lfo_peak(s, drive_options());
  EXPECT_NEAR(p.omega, w_lfo, 1e-9);
  EXPECT_NEAR(total_power(s), normalised_mean_square(strobe.value.data(), periods, true), 1e-12);
  EXPECT_NEAR(lfo::band_power(s, w_lfo - 3 * s.domega, w_lfo + 3 * s.domega), 0.72, 1e-9);
}

TEST(LfoEstimate, SineSeriesGivesItsAmplitudeAndFrequency) {
  // z = z0 + a sin(w t): std = a / sqrt(2) (exact for whole periods per block), peak at w.
  // 8 blocks of 4096 samples, dt = 0.05, w placed on a bin of the block spectrum (32 periods each).
  lfo::Series z;
  z.dt = 0.05;
  const std::size_t n = 8 * 4096 + 100;
  const double T_block = 4096 * z.dt, w = 2 * kPi * 32 / T_block, a = 0.3;
  for (std::size_t i = 0; i < n; ++i) z.value.push_back(10 + a * std::sin(w * (z.time(i) - 100 * z.dt)));
  const auto e = lfo::estimate_lfo(z, 100 * z.dt - 1e-9, 30.0, 8);
  EXPECT_EQ(e.samples, 8u * 4096);
  EXPECT_NEAR(e.a0, a / std::sqrt(2.0), 1e-12);
  EXPECT_LT(e.a0_error, 1e-12);
  EXPECT_NEAR(e.w0, w, 1e-9 * w);
  EXPECT_LT(e.w0_error, 1e-9 * w);
  EXPECT_TRUE(e.w0_resolved);
  EXPECT_THROW(lfo::estimate_lfo(z, 0, 30.0, 1), gw::InputError);
  EXPECT_THROW(lfo::estimate_lfo(z, z.time(n - 20), 30.0, 2), gw::InputError);
  EXPECT_TRUE(e.w0_not_measured.empty());
}

// The drift test of a series: a stationary oscillation passes (its block means are equal), a
// step of the mean between the halves fails with the sign of the step.
TEST(LfoStationarity, AStepBetweenTheHalvesIsFlagged) {
  std::vector<double> flat, step;
  for (std::size_t i = 0; i < 8 * 64; ++i) {
    const double wiggle = 0.1 * std::sin(2 * kPi * static_cast<double>(i) / 16.0) + 0.01 * std::sin(0.37 * static_cast<double>(i * i));
    flat.push_back(1 + wiggle);
    step.push_back((i < 4 * 64 ? 1.2 : 1.0) + wiggle);
  }
  const auto f = lfo::series_stationarity(flat, 8);
  EXPECT_EQ(f.blocks, 8u);
  EXPECT_TRUE(f.stationary) << f.drift_z;
  EXPECT_GT(f.tau_int, 0.0);
  const auto s = lfo::series_stationarity(step, 8);
  EXPECT_FALSE(s.stationary);
  EXPECT_GT(s.drift_z, 3.0) << "the first half is the higher one";
  EXPECT_TRUE(std::isnan(lfo::series_stationarity(flat, 3).drift_z)) << "fewer than 4 blocks: not tested";
}

// Blocks too short for any frequency below the drive: w0 (and I0) are not measured, with the
// reason; a0 is measured all the same. 8 blocks of 16 samples, dt = 0.01: bins 2 pi / 0.16 = 39
// apart, all above the drive at 30.
TEST(LfoEstimate, BlocksWithoutASearchedBinLeaveW0NotMeasured) {
  lfo::Series z;
  z.dt = 0.01;
  const double a = 0.2, w = 2 * kPi / 0.16;  // one period per block: std a / sqrt(2) exactly
  for (std::size_t i = 0; i < 8 * 16; ++i) z.value.push_back(1 + a * std::sin(w * z.time(i)));
  const auto e = lfo::estimate_lfo(z, -1.0, 30.0, 8);
  EXPECT_NEAR(e.a0, a / std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(std::isnan(e.w0) && std::isnan(e.w0_error) && std::isnan(e.I0));
  EXPECT_FALSE(e.w0_resolved);
  EXPECT_NE(e.w0_not_measured.find("no spectral bin in the LFO search range"), std::string::npos) << e.w0_not_measured;
}
