#include "convection_window.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gw/analysis/convection.hpp"
#include "gw/analysis/statistics.hpp"
#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"

namespace gw::studies {

namespace {

constexpr const char* kFormat = "gw-convection-windows-1";

template <int D>
double particle_volume(double diameter) {
  return D == 3 ? std::numbers::pi / 6.0 * diameter * diameter * diameter
                : std::numbers::pi / 4.0 * diameter * diameter;
}

}  // namespace

nlohmann::json series_json(const std::vector<double>& C, double scale) {
  nlohmann::json a = nlohmann::json::array();
  for (double c : C) a.push_back(std::isfinite(c) ? nlohmann::json(c * scale) : nlohmann::json());
  return a;
}

template <int D>
ConvectionWindows<D>::ConvectionWindows(const Options& o) : o_(o) {
  if (o.samples_per_window < 1)
    throw InputError(fmt::format("convection windows: {} samples per window (needs >= 1)", o.samples_per_window));
  if (!(o.bin > 0) || !(o.z_max > o.z_min))
    throw InputError(fmt::format("convection windows: bins of {} over z in [{}, {}]: needs bin > 0 and z_max > z_min",
                                 o.bin, o.z_min, o.z_max));
}

template <int D>
void ConvectionWindows<D>::set_grid(const particles::BoxView<D>& box) {
  const double lx = box.hi[0] - box.lo[0];
  nx_ = static_cast<std::size_t>(std::max<long long>(1, std::llround(lx / o_.bin)));
  nz_ = static_cast<std::size_t>(std::ceil((o_.z_max - o_.z_min) / o_.bin - 1e-9));
  x0_ = box.lo[0];
  double depth = 1.0;
  for (int a = 1; a < D - 1; ++a) depth *= box.hi[static_cast<std::size_t>(a)] - box.lo[static_cast<std::size_t>(a)];
  dx_ = lx / static_cast<double>(nx_);
  cell_volume_ = dx_ * o_.bin * depth;
  mass_.assign(nx_ * nz_, 0.0);
  volume_.assign(nx_ * nz_, 0.0);
  pz_.assign(nx_ * nz_, 0.0);
}

template <int D>
void ConvectionWindows<D>::on_sample(const particles::Snapshot<D>& s) {
  if (nx_ == 0) set_grid(s.box);
  for (std::size_t i = 0; i < s.position.size(); ++i) {
    const double fx = std::floor((s.position[i][0] - x0_) / dx_), fz = std::floor((s.position[i][D - 1] - o_.z_min) / o_.bin);
    if (fz < 0 || fz >= static_cast<double>(nz_)) continue;  // above the grid (or below the lab-frame floor)
    const auto ix = static_cast<std::size_t>(std::clamp(fx, 0.0, static_cast<double>(nx_ - 1)));
    const std::size_t k = static_cast<std::size_t>(fz) * nx_ + ix;
    mass_[k] += s.mass[i];
    volume_[k] += particle_volume<D>(s.diameter[i]);
    pz_[k] += s.mass[i] * s.velocity[i][D - 1];
  }
  if (++in_window_ == o_.samples_per_window) close_window();
}

template <int D>
void ConvectionWindows<D>::close_window() {
  const std::size_t n = nx_ * nz_;
  std::vector<double> vz(n), phi(n), xc(nx_), zc(nz_);
  const double per = 1.0 / (static_cast<double>(in_window_) * cell_volume_);
  for (std::size_t k = 0; k < n; ++k) {
    vz[k] = mass_[k] > 0 ? pz_[k] / mass_[k] : std::nan("");
    phi[k] = volume_[k] * per;
  }
  for (std::size_t i = 0; i < nx_; ++i) xc[i] = x0_ + (static_cast<double>(i) + 0.5) * dx_;
  for (std::size_t i = 0; i < nz_; ++i) zc[i] = o_.z_min + (static_cast<double>(i) + 0.5) * o_.bin;
  const auto ci = analysis::convection_intensity(analysis::XZMapView{nx_, nz_, xc, zc, vz, {}, phi}, o_.min_packing);
  C_.push_back(ci.rows_used > 0 ? ci.C : std::nan(""));
  std::fill(mass_.begin(), mass_.end(), 0.0);
  std::fill(volume_.begin(), volume_.end(), 0.0);
  std::fill(pz_.begin(), pz_.end(), 0.0);
  in_window_ = 0;
}

template <int D>
WindowedC ConvectionWindows<D>::result() const {
  WindowedC r;
  std::vector<double> measured;
  for (double c : C_)
    if (std::isfinite(c)) measured.push_back(c);
  r.windows = static_cast<std::int64_t>(measured.size());
  r.skipped = static_cast<std::int64_t>(C_.size() - measured.size());
  if (measured.empty()) {
    r.C = r.error = std::nan("");
    return r;
  }
  const auto e = analysis::block_average(measured);
  r.C = e.mean;
  r.error = e.error;
  return r;
}

template <int D>
void ConvectionWindows<D>::save_state(const std::filesystem::path& path) const {
  nlohmann::json j;
  j["format"] = kFormat;
  j["dimension"] = D;
  j["samples_per_window"] = o_.samples_per_window;
  j["bin"] = o_.bin;
  j["z_min"] = o_.z_min;
  j["z_max"] = o_.z_max;
  j["min_packing"] = o_.min_packing;
  j["nx"] = nx_;
  j["nz"] = nz_;
  j["x0"] = x0_;
  j["dx"] = dx_;
  j["cell_volume"] = cell_volume_;
  j["in_window"] = in_window_;
  j["mass"] = mass_;
  j["volume"] = volume_;
  j["pz"] = pz_;
  j["C"] = series_json(C_, 1.0);
  write_text_atomically(path, j.dump() + "\n");
}

template <int D>
ConvectionWindows<D> ConvectionWindows<D>::load_state(const std::filesystem::path& path, const Options& o) {
  const auto bad = [&](const std::string& why) { return Error(fmt::format("{}: {}", path.string(), why)); };
  std::ifstream in(path);
  if (!in) throw bad("cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
    if (j.at("format").get<std::string>() != kFormat || j.at("dimension").get<int>() != D)
      throw bad(fmt::format("not a {}D convection-window state", D));
    if (j.at("samples_per_window").get<std::int64_t>() != o.samples_per_window || j.at("bin").get<double>() != o.bin ||
        j.at("z_min").get<double>() != o.z_min || j.at("z_max").get<double>() != o.z_max ||
        j.at("min_packing").get<double>() != o.min_packing)
      throw bad("saved with other window options");
    ConvectionWindows w(o);
    w.nx_ = j.at("nx").get<std::size_t>();
    w.nz_ = j.at("nz").get<std::size_t>();
    w.x0_ = j.at("x0").get<double>();
    w.dx_ = j.at("dx").get<double>();
    w.cell_volume_ = j.at("cell_volume").get<double>();
    w.in_window_ = j.at("in_window").get<std::int64_t>();
    w.mass_ = j.at("mass").get<std::vector<double>>();
    w.volume_ = j.at("volume").get<std::vector<double>>();
    w.pz_ = j.at("pz").get<std::vector<double>>();
    for (const auto& c : j.at("C")) w.C_.push_back(c.is_null() ? std::nan("") : c.get<double>());
    const std::size_t n = w.nx_ * w.nz_;
    if (w.mass_.size() != n || w.volume_.size() != n || w.pz_.size() != n) throw bad("sums do not match the grid");
    return w;
  } catch (const nlohmann::json::exception& e) {
    throw bad(e.what());
  }
}

template class ConvectionWindows<2>;
template class ConvectionWindows<3>;

}  // namespace gw::studies
