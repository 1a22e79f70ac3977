// LFO analysis: spectra of z_cm(t) with FFTW, the LFO peak and its intensity, A_0, and the
// two-phase model frequencies (2.23) and (2.25). See docs/lfo.md for definitions and choices.
#include "gw/analysis/lfo.hpp"

#include <fftw3.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "gw/analysis/statistics.hpp"
#include "gw/common/error.hpp"
#include "gw/fields/hdf5.hpp"

namespace gw::analysis::lfo {

namespace {

constexpr double kPi = std::numbers::pi;

std::string num(double x) { return std::to_string(x); }

// FFTW buffers and a plan for one segment length, reused for every segment of every run.
class R2C {
 public:
  explicit R2C(std::size_t n)
      : n_(n),
        in_(fftw_alloc_real(n)),
        out_(fftw_alloc_complex(n / 2 + 1)),
        plan_(fftw_plan_dft_r2c_1d(static_cast<int>(n), in_, out_, FFTW_ESTIMATE)) {
    if (in_ == nullptr || out_ == nullptr || plan_ == nullptr)
      throw Error("lfo: cannot set up an FFTW plan of length " + std::to_string(n));
  }
  ~R2C() {
    if (plan_ != nullptr) fftw_destroy_plan(plan_);
    fftw_free(in_);
    fftw_free(out_);
  }
  R2C(const R2C&) = delete;
  R2C& operator=(const R2C&) = delete;

  double* input() { return in_; }
  // |Y_k|^2 for k = 0 .. n/2 after transforming the current input.
  void squared_magnitudes(std::vector<double>& out) {
    fftw_execute(plan_);
    out.resize(n_ / 2 + 1);
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = out_[k][0] * out_[k][0] + out_[k][1] * out_[k][1];
  }

 private:
  std::size_t n_;
  double* in_;
  fftw_complex* out_;
  fftw_plan plan_;
};

// Scale factor of bin k turning |Y_k|^2 into the one-sided density per unit angular frequency:
// two-sided S_k = |Y_k|^2 dt / (2 pi L); bins 0 < k < L/2 carry their mirror image (factor 2),
// DC and (for even L) Nyquist do not. Then sum_k P_k domega = (1/L^2) sum_all |Y|^2 = <y^2>.
double one_sided_factor(std::size_t k, std::size_t L, double dt) {
  const bool self_mirrored = (k == 0) || (L % 2 == 0 && k == L / 2);
  return (self_mirrored ? 1.0 : 2.0) * dt / (2.0 * kPi * static_cast<double>(L));
}

void check_runs(const std::vector<Series>& runs) {
  if (runs.empty()) throw InputError("lfo: no runs to analyse");
  const auto& r0 = runs.front();
  if (!(r0.dt > 0.0)) throw InputError("lfo: sampling interval dt must be > 0, got " + num(r0.dt));
  for (std::size_t r = 1; r < runs.size(); ++r) {
    if (runs[r].value.size() != r0.value.size())
      throw InputError("lfo: run " + std::to_string(r) + " has " +
                       std::to_string(runs[r].value.size()) + " samples, run 0 has " +
                       std::to_string(r0.value.size()) + " (ensemble averages need equal lengths)");
    if (std::abs(runs[r].dt - r0.dt) > 1e-12 * r0.dt)
      throw InputError("lfo: run " + std::to_string(r) + " has dt = " + num(runs[r].dt) +
                       ", run 0 has dt = " + num(r0.dt));
  }
}

}  // namespace

Series discard_transient(const Series& s, double t_transient) {
  Series out{s.t0, s.dt, {}};
  std::size_t first = 0;
  while (first < s.value.size() && s.time(first) < t_transient) ++first;
  out.t0 = s.time(first);
  out.value.assign(s.value.begin() + static_cast<std::ptrdiff_t>(first), s.value.end());
  return out;
}

Series stroboscopic(const Series& s, std::size_t stride, std::size_t offset) {
  if (stride == 0) throw InputError("lfo: stroboscopic stride must be >= 1");
  Series out{s.time(offset), s.dt * static_cast<double>(stride), {}};
  for (std::size_t i = offset; i < s.value.size(); i += stride) out.value.push_back(s.value[i]);
  return out;
}

double standard_deviation(const std::vector<double>& x) {
  if (x.empty()) throw InputError("lfo: standard deviation of an empty series");
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size()));
}

std::string to_string(Window w) { return w == Window::hann ? "hann" : "rectangular"; }

std::vector<double> window_values(Window w, std::size_t n) {
  std::vector<double> v(n, 1.0);
  if (w == Window::hann)
    for (std::size_t j = 0; j < n; ++j)
      v[j] = 0.5 * (1.0 - std::cos(2.0 * kPi * static_cast<double>(j) / static_cast<double>(n)));
  return v;
}

Spectrum power_spectrum(const std::vector<Series>& runs, const SpectrumOptions& opt) {
  check_runs(runs);
  const std::size_t n = runs.front().value.size();
  const std::size_t L = opt.segment_length == 0 ? n : opt.segment_length;
  if (L < 4 || L > n)
    throw InputError("lfo: segment length " + std::to_string(L) + " must be in [4, " +
                     std::to_string(n) + "] (samples per run)");
  if (!(opt.overlap >= 0.0 && opt.overlap < 1.0))
    throw InputError("lfo: Welch overlap must be in [0, 1), got " + num(opt.overlap));
  const auto overlap = static_cast<std::size_t>(std::lround(opt.overlap * static_cast<double>(L)));
  const std::size_t step = std::max<std::size_t>(1, L - overlap);
  const std::size_t segments = (n - L) / step + 1;

  const std::vector<double> win = window_values(opt.window, L);
  double U = 0.0;  // power normalisation of the window: mean of w^2
  for (double w : win) U += w * w;
  U /= static_cast<double>(L);
  const double inv_sqrt_U = 1.0 / std::sqrt(U);

  const double dt = runs.front().dt;
  const std::size_t bins = L / 2 + 1;
  R2C fft(L);
  std::vector<double> mag;
  std::vector<double> sum(bins, 0.0), sum_sq(bins, 0.0);  // of per-run (R >= 2) or per-segment
  std::vector<double> run_mean(bins);
  const bool error_from_runs = runs.size() >= 2;
  for (const auto& run : runs) {
    std::fill(run_mean.begin(), run_mean.end(), 0.0);
    for (std::size_t s = 0; s < segments; ++s) {
      const double* x = run.value.data() + s * step;
      double m = 0.0;
      for (std::size_t j = 0; j < L; ++j) m += x[j];
      m /= static_cast<double>(L);
      double* in = fft.input();
      for (std::size_t j = 0; j < L; ++j) in[j] = (x[j] - m) * win[j] * inv_sqrt_U;
      fft.squared_magnitudes(mag);
      for (std::size_t k = 0; k < bins; ++k) {
        const double p = mag[k] * one_sided_factor(k, L, dt);
        run_mean[k] += p / static_cast<double>(segments);
        if (!error_from_runs) {
          sum[k] += p;
          sum_sq[k] += p * p;
        }
      }
    }
    if (error_from_runs)
      for (std::size_t k = 0; k < bins; ++k) {
        sum[k] += run_mean[k];
        sum_sq[k] += run_mean[k] * run_mean[k];
      }
  }

  Spectrum out;
  out.dt = dt;
  out.segment_length = L;
  out.runs = runs.size();
  out.segments_per_run = segments;
  out.window = opt.window;
  out.domega = 2.0 * kPi / (static_cast<double>(L) * dt);
  // Error: scatter of the per-run spectra (independent runs); with one run, the scatter of its
  // segments (overlapping Welch segments are correlated, so this underestimates it somewhat).
  const double count = static_cast<double>(error_from_runs ? runs.size() : segments);
  out.omega.resize(bins);
  out.psd.resize(bins);
  out.psd_error.assign(bins, 0.0);
  for (std::size_t k = 0; k < bins; ++k) {
    out.omega[k] = static_cast<double>(k) * out.domega;
    const double mean = sum[k] / count;
    out.psd[k] = mean;
    if (count > 1.0) {
      const double var = std::max(0.0, (sum_sq[k] - count * mean * mean) / (count - 1.0));
      out.psd_error[k] = std::sqrt(var / count);
    }
  }
  return out;
}

double band_power(const Spectrum& s, double omega_lo, double omega_hi) {
  double p = 0.0;
  for (std::size_t k = 0; k < s.psd.size(); ++k)
    if (s.omega[k] >= omega_lo && s.omega[k] <= omega_hi) p += s.psd[k] * s.domega;
  return p;
}

bool near_drive_harmonic(double omega, double domega, const PeakOptions& opt) {
  const double base = opt.omega_drive / static_cast<double>(std::max(1, opt.subharmonic));
  const double hw = std::max(opt.harmonic_halfwidth * opt.omega_drive, opt.harmonic_min_bins * domega);
  const double j = std::max(1.0, std::round(omega / base));  // nearest line j >= 1
  return std::abs(omega - j * base) <= hw;
}

Peak find_lfo_peak(const Spectrum& s, const PeakOptions& opt) {
  if (auto p = search_lfo_peak(s, opt)) return *p;
  const double hi = opt.search_max > 0.0 ? opt.search_max : opt.omega_drive;
  throw InputError("lfo: no spectral bin in the LFO search range [" + num(opt.search_min) + ", " + num(hi) +
                   "] outside the drive-harmonic bands");
}

std::optional<Peak> search_lfo_peak(const Spectrum& s, const PeakOptions& opt) {
  if (!(opt.omega_drive > 0.0))
    throw InputError("lfo: drive frequency omega_drive must be > 0, got " + num(opt.omega_drive));
  const double hi = opt.search_max > 0.0 ? opt.search_max : opt.omega_drive;
  auto searched = [&](std::size_t k) {
    return k >= 1 && k < s.psd.size() && s.omega[k] >= opt.search_min && s.omega[k] <= hi &&
           !near_drive_harmonic(s.omega[k], s.domega, opt);
  };
  Peak p;
  bool found = false;
  for (std::size_t k = 1; k < s.psd.size(); ++k) {
    if (!searched(k)) continue;
    ++p.searched_bins;
    if (!found || s.psd[k] > s.psd[p.bin]) {
      p.bin = k;
      found = true;
    }
  }
  if (!found) return std::nullopt;
  const std::size_t k = p.bin;
  p.local_maximum = searched(k - 1) && searched(k + 1);
  p.omega = s.omega[k];
  p.power = s.psd[k];
  // Parabola through (−1, a), (0, b), (1, c) with a, b, c the log powers: vertex at
  // offset = (a − c) / (2 (a − 2b + c)), value b − (a − c) offset / 4. Exact for a Gaussian peak.
  if (p.local_maximum && s.psd[k - 1] > 0.0 && s.psd[k + 1] > 0.0 && s.psd[k] > 0.0) {
    const double a = std::log(s.psd[k - 1]), b = std::log(s.psd[k]), c = std::log(s.psd[k + 1]);
    const double curvature = a - 2.0 * b + c;
    if (curvature < 0.0) {
      p.offset = std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
      p.omega = (static_cast<double>(k) + p.offset) * s.domega;
      p.power = std::exp(b - 0.25 * (a - c) * p.offset);
    }
  }
  return p;
}

Intensity relative_intensity(const Spectrum& s, const Peak& peak, const PeakOptions& opt) {
  Intensity out;
  double sum = 0.0;
  for (std::size_t k = 1; k < s.psd.size(); ++k) {
    if (out.low_band_bins >= 1 && s.omega[k] > opt.low_band_fraction * peak.omega) break;
    sum += s.psd[k];
    ++out.low_band_bins;
  }
  if (out.low_band_bins == 0) throw InputError("lfo: spectrum has no bin above DC");
  out.low_frequency_power = sum / static_cast<double>(out.low_band_bins);
  if (!(out.low_frequency_power > 0.0))
    throw InputError("lfo: low-frequency asymptote of the spectrum is zero; I0 undefined");
  out.I0 = (peak.power - out.low_frequency_power) / out.low_frequency_power;
  return out;
}

namespace {

// Integral of the piecewise-constant profile over [a, b] (zero outside the bins).
double integrate(const Profile& p, double width, double a, double b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.z.size(); ++i) {
    const double lo = std::max(a, p.z[i] - 0.5 * width), hi = std::min(b, p.z[i] + 0.5 * width);
    if (hi > lo) sum += p.density[i] * (hi - lo);
  }
  return sum;
}

double check_profile(const Profile& p) {
  if (p.z.size() != p.density.size())
    throw InputError("lfo: profile has " + std::to_string(p.z.size()) + " heights and " +
                     std::to_string(p.density.size()) + " densities");
  if (p.z.size() < 2) throw InputError("lfo: profile needs at least two bins");
  const double width = p.z[1] - p.z[0];
  if (!(width > 0.0)) throw InputError("lfo: profile heights must increase");
  for (std::size_t i = 1; i < p.z.size(); ++i)
    if (std::abs(p.z[i] - p.z[i - 1] - width) > 1e-6 * width)
      throw InputError("lfo: profile bins must have equal widths (z[" + std::to_string(i) +
                       "] - z[" + std::to_string(i - 1) + "] = " + num(p.z[i] - p.z[i - 1]) +
                       ", first width " + num(width) + ")");
  for (std::size_t i = 0; i < p.z.size(); ++i)
    if (!(p.density[i] >= 0.0))
      throw InputError("lfo: profile density at z = " + num(p.z[i]) + " is " + num(p.density[i]));
  return width;
}

}  // namespace

TwoPhase two_phase_model(const Profile& p, const ModelOptions& opt) {
  const double width = check_profile(p);
  const double lo_edge = p.z.front() - 0.5 * width, hi_edge = p.z.back() + 0.5 * width;
  TwoPhase m;
  m.z_bottom = opt.z_bottom.value_or(lo_edge);
  if (opt.z_interface) {
    m.z_interface = *opt.z_interface;
  } else {
    double mass = 0.0, moment = 0.0;
    for (std::size_t i = 0; i < p.z.size(); ++i) {
      mass += p.density[i];
      moment += p.density[i] * p.z[i];
    }
    if (!(mass > 0.0)) throw InputError("lfo: profile has no mass");
    m.z_interface = moment / mass;
  }
  if (!(m.z_interface > m.z_bottom))
    throw InputError("lfo: interface z = " + num(m.z_interface) + " must lie above the bottom z = " +
                     num(m.z_bottom));

  // Solid top s: from the densest bin above xi upward while density >= threshold * max.
  std::size_t top = p.z.size();
  for (std::size_t i = 0; i < p.z.size(); ++i)
    if (p.z[i] + 0.5 * width > m.z_interface && (top == p.z.size() || p.density[i] > p.density[top]))
      top = i;
  if (top == p.z.size() || !(p.density[top] > 0.0))
    throw InputError("lfo: profile has no mass above the interface z = " + num(m.z_interface));
  const double cut = opt.solid_threshold * p.density[top];
  while (top + 1 < p.z.size() && p.density[top + 1] >= cut) ++top;
  m.z_top = std::min(p.z[top] + 0.5 * width, hi_edge);

  m.h_g = m.z_interface - m.z_bottom;
  m.h_s = m.z_top - m.z_interface;
  m.rho_g = integrate(p, width, m.z_bottom, m.z_interface) / m.h_g;
  m.m_g = m.rho_g * m.h_g;
  m.m_s = integrate(p, width, m.z_interface, m.z_top);
  m.rho_s = m.m_s / m.h_s;
  m.omega_continuum = std::sqrt(opt.g * m.rho_g / m.m_s);  // (2.23)
  m.omega_thermo = std::sqrt(opt.gamma * opt.g / m.h_g);   // (2.25)
  return m;
}

CentredProfile::CentredProfile(double bin_width, double half_range, double base_area)
    : width_(bin_width), half_range_(half_range), area_(base_area) {
  if (!(bin_width > 0.0 && half_range > 0.0 && base_area > 0.0))
    throw InputError("lfo: centred profile needs bin width, half range and base area > 0 (got " +
                     num(bin_width) + ", " + num(half_range) + ", " + num(base_area) + ")");
  counts_.assign(static_cast<std::size_t>(std::ceil(2.0 * half_range / bin_width)), 0.0);
}

void CentredProfile::add(const std::vector<double>& heights, double z_wall) {
  if (heights.empty()) throw InputError("lfo: centred profile: snapshot without particles");
  double zcm = 0.0;
  for (double z : heights) zcm += z;
  zcm /= static_cast<double>(heights.size());
  for (double z : heights) {
    const double u = (z - zcm + half_range_) / width_;
    if (u >= 0.0 && u < static_cast<double>(counts_.size()))
      counts_[static_cast<std::size_t>(u)] += 1.0;
    else
      outside_ += 1.0;
  }
  particles_ += static_cast<double>(heights.size());
  sum_height_ += zcm - z_wall;
  ++snapshots_;
}

void CentredProfile::restore(const State& s) {
  if (s.counts.size() != counts_.size())
    throw InputError("centred profile state has " + std::to_string(s.counts.size()) + " bins, this profile " +
                     std::to_string(counts_.size()));
  counts_ = s.counts;
  snapshots_ = s.snapshots;
  particles_ = s.particles;
  outside_ = s.outside;
  sum_height_ = s.sum_height;
}

double CentredProfile::mean_height_above_wall() const {
  if (snapshots_ == 0) throw InputError("lfo: centred profile has no snapshots");
  return sum_height_ / static_cast<double>(snapshots_);
}

double CentredProfile::outside_fraction() const { return particles_ > 0.0 ? outside_ / particles_ : 0.0; }

Profile CentredProfile::profile() const {
  if (snapshots_ == 0) throw InputError("lfo: centred profile has no snapshots");
  Profile p;
  const double norm = 1.0 / (static_cast<double>(snapshots_) * width_ * area_);
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    p.z.push_back(-half_range_ + (static_cast<double>(i) + 0.5) * width_);
    p.density.push_back(counts_[i] * norm);
  }
  return p;
}

ModelOptions CentredProfile::model_options(ModelOptions base) const {
  base.z_interface = 0.0;
  base.z_bottom = -mean_height_above_wall();
  return base;
}

SeriesStationarity series_stationarity(const std::vector<double>& x, std::size_t blocks) {
  SeriesStationarity st;
  st.blocks = blocks;
  st.tau_int = x.size() >= 2 ? integrated_autocorrelation_time(x) : 0.0;
  if (blocks < 4 || x.size() < blocks) return st;
  const std::size_t len = x.size() / blocks;
  std::vector<double> first, second;
  for (std::size_t b = 0; b < blocks; ++b) {
    const auto begin = x.begin() + static_cast<std::ptrdiff_t>(b * len);
    (b < blocks / 2 ? first : second).push_back(mean(std::vector<double>(begin, begin + static_cast<std::ptrdiff_t>(len))));
  }
  st.drift_z = (mean(first) - mean(second)) / std::hypot(standard_error(first), standard_error(second));
  st.stationary = !(std::abs(st.drift_z) > 3.0);
  return st;
}

Analysis analyse(const std::vector<Series>& runs, const AnalysisOptions& opt, const Profile* profile) {
  Analysis a;
  a.series.reserve(runs.size());
  for (const auto& r : runs) a.series.push_back(discard_transient(r, opt.t_transient));
  a.spectrum = power_spectrum(a.series, opt.spectrum);
  a.peak = find_lfo_peak(a.spectrum, opt.peak);
  a.intensity = relative_intensity(a.spectrum, a.peak, opt.peak);
  a.omega0 = a.peak.omega;
  a.peak_power = a.peak.power;
  a.I0 = a.intensity.I0;
  std::vector<double> sd;
  for (const auto& r : a.series) {
    sd.push_back(standard_deviation(r.value));
    // 8 blocks when each holds >= 16 samples, else as many as do (the test needs 4).
    a.stationarity.push_back(series_stationarity(r.value, std::min<std::size_t>(8, r.value.size() / 16)));
  }
  a.A0 = mean(sd);
  if (sd.size() > 1) a.A0_error = standard_error(sd);
  a.runs = a.spectrum.runs;
  a.segments = a.spectrum.segments_per_run;
  if (profile != nullptr) a.model = two_phase_model(*profile, opt.model);
  return a;
}

LfoEstimate estimate_lfo(const Series& z, double t_transient, double omega_drive, std::size_t blocks) {
  const Series a = discard_transient(z, t_transient);
  if (blocks < 2) throw InputError("estimate_lfo: at least 2 blocks are needed for an error");
  const std::size_t len = a.value.size() / blocks;
  if (len < 16)
    throw InputError("estimate_lfo: " + std::to_string(a.value.size()) +
                     " samples after the transient give blocks of " + std::to_string(len) +
                     " samples (need >= 16): run longer");
  LfoEstimate e;
  e.blocks = blocks;
  e.samples = a.value.size();
  e.a0_whole = standard_deviation(a.value);
  PeakOptions po;
  po.omega_drive = omega_drive;
  {
    SpectrumOptions so;
    so.segment_length = len;  // Welch, one block per segment
    const auto spec = power_spectrum({a}, so);
    if (const auto peak = search_lfo_peak(spec, po)) {
      e.w0 = peak->omega;
      e.w0_resolved = peak->local_maximum;
      e.I0 = relative_intensity(spec, *peak, po).I0;
    } else {  // blocks this short have no frequency bin below the drive: a0 is still measured
      e.w0 = e.w0_error = e.I0 = std::numeric_limits<double>::quiet_NaN();
      e.w0_not_measured = "blocks of " + num(static_cast<double>(len) * a.dt) +
                          " time units have no spectral bin in the LFO search range (bins " + num(spec.domega) +
                          " apart): run longer";
    }
  }
  std::vector<double> a0s, w0s;
  for (std::size_t b = 0; b < blocks; ++b) {
    Series s;
    s.dt = a.dt;
    s.t0 = a.time(b * len);
    s.value.assign(a.value.begin() + static_cast<std::ptrdiff_t>(b * len),
                   a.value.begin() + static_cast<std::ptrdiff_t>((b + 1) * len));
    a0s.push_back(standard_deviation(s.value));
    if (e.w0_not_measured.empty()) w0s.push_back(find_lfo_peak(power_spectrum({s}), po).omega);  // one segment
  }
  e.a0 = analysis::mean(a0s);
  e.a0_error = standard_error(a0s);
  if (e.w0_not_measured.empty()) e.w0_error = standard_error(w0s);
  const SeriesStationarity st = series_stationarity(a.value, blocks);
  e.drift_z = st.drift_z;
  e.stationary = st.stationary;
  return e;
}

// ---------------------------------------------------------------------------------------------
// HDF5 output (the fields module's HDF5 layer)
// ---------------------------------------------------------------------------------------------

namespace {

namespace h5 = fields::h5;

void attr(hid_t obj, const char* name, double x) { h5::write_attribute(obj, name, x); }
void attr(hid_t obj, const char* name, std::size_t x) { h5::write_attribute(obj, name, std::uint64_t{x}); }
void attr(hid_t obj, const char* name, const std::string& s) { h5::write_attribute(obj, name, s); }

void dataset(hid_t parent, const std::string& name, const std::vector<double>& v, const std::string& units) {
  h5::write_dataset(parent, name, v, {v.size()});
  const h5::Handle ds(h5::check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "cannot open dataset " + name), H5Dclose);
  attr(ds.get(), "units", units);
}

void write_layout(hid_t file, const Analysis& a, const Provenance* prov) {
  {
    const h5::Handle g = h5::create_group(file, "spectrum");
    dataset(g.get(), "omega", a.spectrum.omega, "angular frequency, rad / time unit");
    dataset(g.get(), "psd", a.spectrum.psd, "length^2 time / rad (one-sided, per unit angular frequency)");
    dataset(g.get(), "psd_error", a.spectrum.psd_error, "same as psd (standard error)");
    attr(g.get(), "window", to_string(a.spectrum.window));
    attr(g.get(), "domega", a.spectrum.domega);
    attr(g.get(), "dt", a.spectrum.dt);
    attr(g.get(), "segment_length", a.spectrum.segment_length);
    attr(g.get(), "runs", a.spectrum.runs);
    attr(g.get(), "segments_per_run", a.spectrum.segments_per_run);
    attr(g.get(), "normalisation", std::string("sum(psd) * domega = mean square of the mean-removed, "
                                            "windowed, power-normalised segment"));
  }
  {
    const h5::Handle g = h5::create_group(file, "zcm");
    for (std::size_t r = 0; r < a.series.size(); ++r) {
      const std::string name = "run_" + std::to_string(r);
      dataset(g.get(), name, a.series[r].value, "length");
      const h5::Handle ds(h5::check(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), "cannot open dataset " + name),
                          H5Dclose);
      attr(ds.get(), "t0", a.series[r].t0);
      attr(ds.get(), "dt", a.series[r].dt);
      if (r < a.stationarity.size()) {
        const auto& st = a.stationarity[r];
        attr(ds.get(), "tau_int_samples", st.tau_int);
        attr(ds.get(), "drift_blocks", st.blocks);
        attr(ds.get(), "drift_z", st.drift_z);
        attr(ds.get(), "stationary", std::size_t{st.stationary ? 1u : 0u});
      }
    }
  }
  {
    const h5::Handle g = h5::create_group(file, "lfo");
    attr(g.get(), "omega0", a.omega0);
    attr(g.get(), "peak_power", a.peak_power);
    attr(g.get(), "peak_is_local_maximum", std::size_t{a.peak.local_maximum ? 1u : 0u});
    attr(g.get(), "low_frequency_power", a.intensity.low_frequency_power);
    attr(g.get(), "I0", a.I0);
    attr(g.get(), "A0", a.A0);
    attr(g.get(), "A0_error", a.A0_error);
    attr(g.get(), "runs", a.runs);
    attr(g.get(), "segments_per_run", a.segments);
    if (a.model) {
      const TwoPhase& m = *a.model;
      attr(g.get(), "omega_continuum_2_23", m.omega_continuum);
      attr(g.get(), "omega_thermo_2_25", m.omega_thermo);
      attr(g.get(), "rho_g", m.rho_g);
      attr(g.get(), "m_s", m.m_s);
      attr(g.get(), "m_g", m.m_g);
      attr(g.get(), "h_g", m.h_g);
      attr(g.get(), "z_bottom", m.z_bottom);
      attr(g.get(), "z_interface", m.z_interface);
      attr(g.get(), "z_top", m.z_top);
    }
  }
  if (prov != nullptr) {
    const h5::Handle g = h5::create_group(file, "provenance");
    attr(g.get(), "source", prov->source);
    attr(g.get(), "case_name", prov->case_name);
    attr(g.get(), "case_toml", prov->case_toml);
    attr(g.get(), "seed", static_cast<std::size_t>(prov->seed));
    attr(g.get(), "program", prov->program);
    attr(g.get(), "version", prov->version);
    attr(g.get(), "git_commit", prov->git_commit);
    attr(g.get(), "created", prov->created);
    attr(g.get(), "command_line", prov->command_line);
  }
}

}  // namespace

void write_hdf5(const std::filesystem::path& path, const Analysis& a, const Provenance* provenance) {
  try {
    fields::h5::write_file_atomically(path.string(), [&](hid_t file) { write_layout(file, a, provenance); });
  } catch (const Error& e) {
    throw Error("lfo: cannot write " + path.string() + ": " + e.what());
  }
}

}  // namespace gw::analysis::lfo
