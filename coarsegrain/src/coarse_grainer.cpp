#include "gw/coarsegrain/coarse_grainer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "gw/common/error.hpp"
#include "gw/fields/units.hpp"
#include "quadrature.hpp"
#include "stream.hpp"

namespace gw::coarsegrain {

using particles::CollisionRecord;
using particles::kWall;
using particles::Snapshot;

std::string to_string(Coordinates c) {
  switch (c) {
    case Coordinates::Global: return "global";
    case Coordinates::Z: return "z";
    case Coordinates::XZ: return "xz";
  }
  return "?";
}

Coordinates coordinates_from_string(const std::string& s) {
  if (s == "global") return Coordinates::Global;
  if (s == "z") return Coordinates::Z;
  if (s == "xz") return Coordinates::XZ;
  throw InputError("coarse-graining coordinates '" + s + "': expected global, z or xz");
}

SoundSpeedSquared thesis_sound_speed_squared(double d, double m) {
  const double nc = 2.0 / (std::sqrt(3.0) * d * d);
  return [nc, m](double n, double T) {
    return T / m * (nc * nc + 2.0 * n * nc - n * n) / ((n - nc) * (n - nc));
  };
}

// ---------------------------------------------------------------------------------------------
// Layout of the per-cell quantities.
//
// Kinetic (per sample): number, mass, volume, m v_a (D), m v_a v_b (a <= b), m v^2/2,
//   m v^2 v_a / 2 (D).
// Collisional (summed over collisions): r_a J_b (D*D, branch component first), r_a dE (D),
//   dissipated energy at the contact point.
// Wall (global sums): wall impulse on the particles J_a (D), wall energy input, pair virial r.J.
// Global observables per sample (block length): total kinetic energy, z_cm, total momentum (D),
//   pair virial in the interval.
namespace {
template <int D>
struct Layout {
  static constexpr std::size_t nsym = D * (D + 1) / 2;
  static constexpr std::size_t number = 0, mass = 1, volume = 2, mom = 3, flux = mom + D,
                               ke = flux + nsym, eflux = ke + 1, nk = eflux + D;
  static constexpr std::size_t stress = 0, cflux = D * D, diss = cflux + D, nc = diss + 1;
  static constexpr std::size_t nw = D + 2, nglobal = D + 3;
  static constexpr std::size_t sym(std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    // row-major upper triangle
    return a * D - a * (a - 1) / 2 + (b - a);
  }
};

template <int D>
constexpr std::array<const char*, D> axis_names() {
  if constexpr (D == 2) return {"x", "z"};
  else return {"x", "y", "z"};
}

}  // namespace

template <int D>
struct CoarseGrainer<D>::Geometry {
  Axis z, x;  // x: single cell spanning nothing for Global/Z (unused)
  Kernel1D kernel{KernelType::Heaviside, 1.0, 1.0};
  bool heaviside = true;
  std::size_t nz = 1, nx = 1;
  double cell_volume = 1.0;  // resolved cell extent x averaged box lengths
  double base_area = 1.0;    // product of the horizontal box lengths
  std::vector<double> box_lengths;
  std::size_t cells() const { return nz * nx; }
};

template <int D>
CoarseGrainer<D>::CoarseGrainer(Options options) : opt_(std::move(options)) {
  if (!(opt_.z_max > opt_.z_min))
    throw InputError("coarsegrain: z_max must be greater than z_min (got " +
                     std::to_string(opt_.z_min) + ", " + std::to_string(opt_.z_max) + ")");
  if (opt_.coordinates != Coordinates::Global && !(opt_.bin > 0.0))
    throw InputError("coarsegrain: bin width must be > 0");
  if (opt_.coordinates == Coordinates::XZ && D < 2) throw InputError("coarsegrain: xz needs D >= 2");
  if (opt_.phase_bins < 0) throw InputError("coarsegrain: phase_bins must be >= 0");
  if (opt_.block_factor <= 0.0) throw InputError("coarsegrain: block_factor must be > 0");
  // Validate the kernel parameters now (throws on bad width/cutoff).
  (void)Kernel1D(opt_.coordinates == Coordinates::Global ? KernelType::Heaviside : opt_.kernel,
                 opt_.width, opt_.cutoff);
}

template <int D>
CoarseGrainer<D>::~CoarseGrainer() = default;
template <int D>
CoarseGrainer<D>::CoarseGrainer(CoarseGrainer&&) noexcept = default;
template <int D>
CoarseGrainer<D>& CoarseGrainer<D>::operator=(CoarseGrainer&&) noexcept = default;

template <int D>
void CoarseGrainer<D>::initialise(const Snapshot<D>& s) {
  using L = Layout<D>;
  auto g = std::make_unique<Geometry>();
  g->box_lengths.resize(D);
  g->base_area = 1.0;
  for (int a = 0; a < D; ++a) {
    g->box_lengths[static_cast<std::size_t>(a)] = s.box.hi[static_cast<std::size_t>(a)] - s.box.lo[static_cast<std::size_t>(a)];
    if (a < D - 1) {
      const double La = g->box_lengths[static_cast<std::size_t>(a)];
      if (!std::isfinite(La) || !(La > 0.0))
        throw Error("coarsegrain: horizontal box length along axis " + std::to_string(a) +
                    " must be finite and positive");
      g->base_area *= La;
    }
  }
  const bool global = opt_.coordinates == Coordinates::Global;
  g->heaviside = global || opt_.kernel == KernelType::Heaviside;
  g->kernel = Kernel1D(g->heaviside ? KernelType::Heaviside : opt_.kernel, opt_.width, opt_.cutoff);
  const double span = opt_.z_max - opt_.z_min;
  g->z.lo = opt_.z_min;
  if (global) {
    g->z.n = 1;
    g->z.h = span;
  } else {
    g->z.n = static_cast<std::size_t>(std::llround(span / opt_.bin));
    if (g->z.n == 0 || std::abs(static_cast<double>(g->z.n) * opt_.bin - span) > 1e-9 * span)
      throw InputError("coarsegrain: z range [" + std::to_string(opt_.z_min) + ", " +
                       std::to_string(opt_.z_max) + "] is not a whole number of bins of " +
                       std::to_string(opt_.bin));
    g->z.h = opt_.bin;
  }
  // A periodic z (bulk gas without gravity) wraps when the grid covers the whole box.
  g->z.periodic = s.box.periodic[D - 1] && !opt_.com_shift &&
                  std::abs(opt_.z_min - s.box.lo[D - 1]) < 1e-12 * (1 + std::abs(opt_.z_min)) &&
                  std::abs(opt_.z_max - s.box.hi[D - 1]) < 1e-12 * (1 + std::abs(opt_.z_max));
  if (g->z.periodic && !global && 2.0 * g->kernel.support() >= span)
    throw InputError("coarsegrain: kernel support wider than the periodic box");
  g->nz = g->z.n;
  double resolved = g->z.h;
  double averaged = 1.0;
  if (opt_.coordinates == Coordinates::XZ) {
    const double x0 = std::isnan(opt_.x_min) ? s.box.lo[0] : opt_.x_min;
    const double x1 = std::isnan(opt_.x_max) ? s.box.hi[0] : opt_.x_max;
    const double xs = x1 - x0;
    const auto nx = static_cast<std::size_t>(std::llround(xs / opt_.bin));
    if (!(xs > 0.0) || nx == 0 || std::abs(static_cast<double>(nx) * opt_.bin - xs) > 1e-9 * xs)
      throw InputError("coarsegrain: x range is not a whole number of bins of " +
                       std::to_string(opt_.bin));
    g->x.lo = x0;
    g->x.h = opt_.bin;
    g->x.n = nx;
    // Kernels wrap around only when the grid covers the whole periodic box.
    g->x.periodic = s.box.periodic[0] && std::abs(x0 - s.box.lo[0]) < 1e-12 * (1 + std::abs(x0)) &&
                    std::abs(x1 - s.box.hi[0]) < 1e-12 * (1 + std::abs(x1));
    if (g->x.periodic && 2.0 * g->kernel.support() >= xs)
      throw InputError("coarsegrain: kernel support wider than the periodic box");
    g->nx = nx;
    resolved *= g->x.h;
    for (int a = 1; a < D - 1; ++a) averaged *= g->box_lengths[static_cast<std::size_t>(a)];
  } else {
    for (int a = 0; a < D - 1; ++a) averaged *= g->box_lengths[static_cast<std::size_t>(a)];
  }
  g->cell_volume = resolved * averaged;
  geo_ = std::move(g);
  const std::size_t nc = geo_->cells();
  kin_.assign(nc * L::nk, 0.0);
  col_.assign(nc * L::nc, 0.0);
  wall_.assign(L::nw, 0.0);
  all_ = std::make_unique<detail::Stream>(nc * L::nk, nc * L::nc, L::nw, L::nglobal);
  phase_.clear();
  for (int p = 0; p < opt_.phase_bins; ++p)
    phase_.push_back(std::make_unique<detail::Stream>(nc * L::nk, nc * L::nc, L::nw, L::nglobal));
}

template <int D>
void CoarseGrainer<D>::on_sample(const Snapshot<D>& s) {
  using L = Layout<D>;
  const std::size_t N = s.position.size();
  if (s.velocity.size() != N || s.mass.size() != N || s.diameter.size() != N)
    throw Error("coarsegrain: snapshot spans have different lengths");
  double duration = 0.0;
  if (!have_sample_) {
    initialise(s);
    first_box_ = s.box;
    have_sample_ = true;
    t_first_ = s.time;
  } else {
    if (check_box_) {
      // A loaded state continues only on the box its grid was built for.
      for (std::size_t a = 0; a < D; ++a)
        if (!(s.box.lo[a] == first_box_.lo[a] && s.box.hi[a] == first_box_.hi[a] &&
              s.box.periodic[a] == first_box_.periodic[a]))
          throw InputError("coarsegrain: the loaded state was accumulated in another box (axis " +
                           std::to_string(a) + ": [" + std::to_string(first_box_.lo[a]) + ", " +
                           std::to_string(first_box_.hi[a]) + "], this sample: [" + std::to_string(s.box.lo[a]) +
                           ", " + std::to_string(s.box.hi[a]) + "])");
      check_box_ = false;
    }
    duration = s.time - t_prev_;
    if (duration < 0.0) throw Error("coarsegrain: sampling times must not decrease");
  }
  const Geometry& g = *geo_;
  constexpr std::size_t Z = D - 1;
  // Centre of mass and the global observables (all particles, inside the grid or not).
  double M = 0.0, mz = 0.0, ke = 0.0;
  std::array<double, D> P{};
  for (std::size_t i = 0; i < N; ++i) {
    const double m = s.mass[i];
    M += m;
    mz += m * s.position[i][Z];
    double v2 = 0.0;
    for (std::size_t a = 0; a < D; ++a) {
      P[a] += m * s.velocity[i][a];
      v2 += s.velocity[i][a] * s.velocity[i][a];
    }
    ke += 0.5 * m * v2;
  }
  const double zcm = M > 0.0 ? mz / M : 0.0;
  std::fill(kin_.begin(), kin_.end(), 0.0);
  const double shift = opt_.com_shift ? zcm : 0.0;
  const bool xz = opt_.coordinates == Coordinates::XZ;
  std::array<double, L::nk> q{};
  for (std::size_t i = 0; i < N; ++i) {
    const double m = s.mass[i];
    const auto& v = s.velocity[i];
    const double z = s.position[i][Z] - shift;
    const double x = s.position[i][0];
    const double R = 0.5 * s.diameter[i];
    double v2 = 0.0;
    for (std::size_t a = 0; a < D; ++a) v2 += v[a] * v[a];
    q[L::number] = 1.0;
    q[L::mass] = m;
    q[L::volume] = g.heaviside ? 0.0 : ball_measure(D, R);  // Heaviside: exact slabs below
    for (std::size_t a = 0; a < D; ++a) {
      q[L::mom + a] = m * v[a];
      q[L::eflux + a] = 0.5 * m * v2 * v[a];
      for (std::size_t b = a; b < D; ++b) q[L::flux + L::sym(a, b)] = m * v[a] * v[b];
    }
    q[L::ke] = 0.5 * m * v2;
    if (g.heaviside) {
      // bins: the one cell holding the centre gets weight 1 (fast path, no weight lists)
      const std::size_t cz = g.z.cell_of(z), cx = xz ? g.x.cell_of(x) : 0;
      if (cz < g.nz && cx < g.nx) {
        double* dst = &kin_[(cz * g.nx + cx) * L::nk];
        for (std::size_t f = 0; f < L::nk; ++f) dst[f] += q[f];
      }
    } else {
      point_weights(g.z, g.kernel, z, wz_);
      if (xz) point_weights(g.x, g.kernel, x, wx_);
      else wx_.assign(1, CellWeight{0, 1.0});
      for (const auto& cz : wz_)
        for (const auto& cx : wx_) {
          const double w = cz.w * cx.w;
          double* dst = &kin_[(cz.cell * g.nx + cx.cell) * L::nk];
          for (std::size_t f = 0; f < L::nk; ++f) dst[f] += w * q[f];
        }
    }
    if (g.heaviside) {
      // Exact volume of the particle inside each z slab (and x column for maps).
      const double zw = g.z.wrap(z);
      const double kz0 = std::floor((zw - R - g.z.lo) / g.z.h), kz1 = std::floor((zw + R - g.z.lo) / g.z.h);
      if (kz0 == kz1) {  // the whole particle inside one slab
        wv_.clear();
        if (g.z.periodic || (kz0 >= 0.0 && kz0 < static_cast<double>(g.nz))) {
          const auto n = static_cast<long>(g.nz), k = static_cast<long>(kz0);
          wv_.push_back({static_cast<std::size_t>(((k % n) + n) % n), ball_measure(D, R)});
        }
      } else {
        slab_measures(D, g.z, R, z, wv_);
      }
      if (!xz) {
        for (const auto& c : wv_) kin_[(c.cell * g.nx) * L::nk + L::volume] += c.w;
      } else {
        const double xw = g.x.wrap(x);
        const auto k0 = static_cast<long>(std::floor((xw - R - g.x.lo) / g.x.h));
        const auto k1 = static_cast<long>(std::floor((xw + R - g.x.lo) / g.x.h));
        const auto nxl = static_cast<long>(g.nx);
        if (k0 != k1 && opt_.map_volume == MapVolume::Separable) {
          // product of the exact z-slab and x-slab measures / ball measure: both marginals exact
          slab_measures(D, g.x, R, x, wx_);
          const double inv = 1.0 / ball_measure(D, R);
          for (const auto& c : wv_)
            for (const auto& cxw : wx_)
              kin_[(c.cell * g.nx + cxw.cell) * L::nk + L::volume] += c.w * cxw.w * inv;
        } else if (k0 == k1) {
          if (g.x.periodic || (k0 >= 0 && k0 < nxl)) {
            const auto cx = static_cast<std::size_t>(((k0 % nxl) + nxl) % nxl);
            for (const auto& c : wv_) kin_[(c.cell * g.nx + cx) * L::nk + L::volume] += c.w;
          }
        } else {
          // Share each exact slab measure between the x columns in proportion to quadratures
          // of the column measures (the row sum stays exact).
          std::array<double, 64> col{};
          const long nk = std::min<long>(k1 - k0 + 1, 64);
          const double Lz = g.z.hi() - g.z.lo;
          for (const auto& c : wv_) {
            const double z0 = g.z.edge(c.cell), z1 = g.z.edge(c.cell + 1);
            // periodic z: the image of the particle next to this (wrapped) slab
            const double zimg = !g.z.periodic ? z : z0 >= zw + R ? zw + Lz : z1 <= zw - R ? zw - Lz : zw;
            double tot = 0.0;
            for (long k = 0; k < nk; ++k) {
              const double e0 = g.x.lo + g.x.h * static_cast<double>(k0 + k);
              col[static_cast<std::size_t>(k)] = ball_column_measure(D, R, xw, zimg, e0, e0 + g.x.h, z0, z1);
              tot += col[static_cast<std::size_t>(k)];
            }
            if (!(tot > 0.0)) continue;
            for (long k = 0; k < nk; ++k) {
              const long kk = k0 + k;
              if (!g.x.periodic && (kk < 0 || kk >= nxl)) continue;
              const auto cx = static_cast<std::size_t>(((kk % nxl) + nxl) % nxl);
              kin_[(c.cell * g.nx + cx) * L::nk + L::volume] += c.w * col[static_cast<std::size_t>(k)] / tot;
            }
          }
        }
      }
    }
  }
  std::array<double, L::nglobal> glob{};
  glob[0] = ke;
  glob[1] = zcm;
  for (std::size_t a = 0; a < D; ++a) glob[2 + a] = P[a];
  glob[2 + D] = wall_[D + 1];
  all_->add_sample(s.time, kin_.data(), col_.data(), wall_.data(), duration, glob.data());
  if (!phase_.empty()) {
    double ph = std::fmod(s.drive_phase, 2.0 * std::numbers::pi);
    if (ph < 0.0) ph += 2.0 * std::numbers::pi;
    auto p = static_cast<std::size_t>(ph / (2.0 * std::numbers::pi) * static_cast<double>(phase_.size()));
    p = std::min(p, phase_.size() - 1);
    phase_[p]->add_sample(s.time, kin_.data(), col_.data(), wall_.data(), duration, glob.data());
  }
  std::fill(col_.begin(), col_.end(), 0.0);
  std::fill(wall_.begin(), wall_.end(), 0.0);
  diameter_.assign(s.diameter.begin(), s.diameter.end());
  t_prev_ = s.time;
  z_shift_ = shift;
}

template <int D>
void CoarseGrainer<D>::on_collision(const CollisionRecord<D>& c) {
  // Collisions before the first sample belong to no sampling interval.
  if (!have_sample_) return;
  deposit_collision(c, col_, wall_);
}

template <int D>
void CoarseGrainer<D>::deposit_collision(const CollisionRecord<D>& c, std::vector<double>& col,
                                         std::vector<double>& wall) {
  using L = Layout<D>;
  const Geometry& g = *geo_;
  constexpr std::size_t Z = D - 1;
  const bool is_wall = c.j == kWall;
  double rJ = 0.0;
  for (std::size_t a = 0; a < D; ++a) rJ += c.branch[a] * c.impulse[a];
  if (is_wall) {
    for (std::size_t a = 0; a < D; ++a) wall[a] += c.impulse[a];
    wall[D] += c.energy_change_i;
    if (!opt_.wall_collisions_in_fields) return;
  } else {
    wall[D + 1] += rJ;
  }
  // Contributions per unit of branch-segment weight.
  std::array<double, L::nc> val{};
  const double dE = is_wall ? c.energy_change_i : 0.5 * (c.energy_change_i - c.energy_change_j);
  for (std::size_t a = 0; a < D; ++a) {
    for (std::size_t b = 0; b < D; ++b) val[L::stress + a * D + b] = c.branch[a] * c.impulse[b];
    val[L::cflux + a] = c.branch[a] * dE;
  }
  const bool xz = opt_.coordinates == Coordinates::XZ;
  // Segment from r_j = r_i - branch (or the wall contact point) to r_i.
  const double zi = c.position_i[Z] - z_shift_, xi = c.position_i[0];
  const double zj = zi - c.branch[Z], xj = xi - c.branch[0];
  auto add_point = [&](double xp, double zp, double w, const double* v, std::size_t first,
                       std::size_t count) {
    point_weights(g.z, g.kernel, zp, wz_);
    if (xz) point_weights(g.x, g.kernel, xp, wx_);
    else wx_.assign(1, CellWeight{0, 1.0});
    for (const auto& cz : wz_)
      for (const auto& cx : wx_) {
        double* dst = &col[(cz.cell * g.nx + cx.cell) * L::nc];
        const double ww = w * cz.w * cx.w;
        for (std::size_t f = first; f < first + count; ++f) dst[f] += ww * v[f];
      }
  };
  if (!xz) {
    // Exact line integral of the kernel along the branch (fraction of the segment per cell).
    segment_weights(g.z, g.kernel, zj, zi, wv_);
    for (const auto& cz : wv_) {
      double* dst = &col[cz.cell * L::nc];
      for (std::size_t f = 0; f < L::diss; ++f) dst[f] += cz.w * val[f];
    }
  } else if (g.heaviside) {
    // Exact line integral of the bin indicator: fraction of the segment inside each bin.
    std::array<double, 256> s{};
    std::size_t ns = 0;
    s[ns++] = 0.0;
    s[ns++] = 1.0;
    auto crossings = [&](const Axis& ax, double a, double b) {
      if (a == b) return;
      const double lo = std::min(a, b), hi = std::max(a, b);
      const auto k0 = static_cast<long>(std::ceil((lo - ax.lo) / ax.h));
      const auto k1 = static_cast<long>(std::floor((hi - ax.lo) / ax.h));
      for (long k = k0; k <= k1 && ns < s.size(); ++k) {
        const double e = ax.lo + ax.h * static_cast<double>(k);
        const double t = (e - a) / (b - a);
        if (t > 0.0 && t < 1.0) s[ns++] = t;
      }
    };
    crossings(g.z, zj, zi);
    if (xz) crossings(g.x, xj, xi);
    std::sort(s.begin(), s.begin() + static_cast<long>(ns));
    for (std::size_t k = 0; k + 1 < ns; ++k) {
      const double ds = s[k + 1] - s[k];
      if (!(ds > 0.0)) continue;
      const double t = 0.5 * (s[k] + s[k + 1]);
      add_point(xj + t * (xi - xj), zj + t * (zi - zj), ds, val.data(), 0, L::diss);
    }
  } else {
    // Smooth kernels: Gauss-Legendre line integral along the branch (each node's weights sum
    // to one, so the sum rules stay exact).
    const auto& gl = detail::gauss_legendre();
    for (std::size_t q = 0; q < gl.x.size(); ++q) {
      const double t = 0.5 * (1.0 + gl.x[q]);
      add_point(xj + t * (xi - xj), zj + t * (zi - zj), 0.5 * gl.w[q], val.data(), 0, L::diss);
    }
  }
  if (!is_wall) {
    // Energy lost in the collision, located at the contact point.
    double frac = 0.5;
    if (c.i < diameter_.size() && c.j < diameter_.size())
      frac = diameter_[c.i] / (diameter_[c.i] + diameter_[c.j]);
    std::array<double, L::nc> loss{};
    loss[L::diss] = -(c.energy_change_i + c.energy_change_j);
    add_point(xi - frac * c.branch[0], zi - frac * c.branch[Z], 1.0, loss.data(), L::diss, 1);
  }
}

template <int D>
void CoarseGrainer<D>::merge(const CoarseGrainer& other) {
  if (!other.have_sample_) return;
  if (!have_sample_) throw Error("coarsegrain merge: take at least one sample before merging");
  if (!(other.grid() == grid()) || other.opt_.coordinates != opt_.coordinates ||
      other.opt_.kernel != opt_.kernel || other.phase_.size() != phase_.size())
    throw Error("coarsegrain merge: accumulators differ in grid, kernel or phase bins");
  all_->merge_runs(*other.all_);
  for (std::size_t p = 0; p < phase_.size(); ++p) phase_[p]->merge_runs(*other.phase_[p]);
}

template <int D>
std::int64_t CoarseGrainer<D>::samples() const {
  return all_ ? all_->samples() : 0;
}

template <int D>
fields::Grid CoarseGrainer<D>::grid() const {
  if (!geo_) throw Error("coarsegrain: no sample taken yet (grid unknown)");
  fields::Grid gr;
  for (std::size_t k = 0; k <= geo_->nz; ++k) gr.z_edges.push_back(geo_->z.edge(k));
  if (opt_.coordinates == Coordinates::XZ)
    for (std::size_t k = 0; k <= geo_->nx; ++k) gr.x_edges.push_back(geo_->x.edge(k));
  return gr;
}

namespace {
struct FieldSpec {
  std::string name, units, description;
  bool derived;
};

/// Computes every output field of one cell from the mean kinetic quantities and the
/// collisional rates. `emit` receives (spec index, value); the spec list is built by the same
/// routine (specs != nullptr), so names and values cannot drift apart.
template <int D>
void cell_fields(const double* k, const double* c, double V, const SoundSpeedSquared& c2,
                 std::vector<FieldSpec>* specs, double* out) {
  using L = Layout<D>;
  const auto ax = axis_names<D>();
  namespace unit = fields::unit;
  const std::string nd = unit::number_density(D), energy = unit::energy_density(D),
                    eflux = unit::energy_flux(D);
  std::size_t idx = 0;
  auto emit = [&](const std::string& name, const std::string& units, const char* desc,
                  bool derived, double value) {
    if (specs) specs->push_back({name, units, desc, derived});
    else out[idx] = value;
    ++idx;
  };
  const double n = k[L::number] / V, rho = k[L::mass] / V;
  emit("number_density", nd, "number of particle centres per volume (kernel-weighted)", false, n);
  emit("mass_density", unit::mass_density(D), "mass per volume", false, rho);
  emit("packing_fraction", unit::dimensionless, "particle volume per volume (exact slab cross-sections for heaviside)",
       false, k[L::volume] / V);
  std::array<double, D> u{};
  for (std::size_t a = 0; a < D; ++a) {
    emit(std::string("momentum_density_") + ax[a], unit::momentum_density(D), "sum m v_a W / V",
         false, k[L::mom + a] / V);
    u[a] = k[L::mom + a] / k[L::mass];  // NaN where no mass
  }
  for (std::size_t a = 0; a < D; ++a)
    for (std::size_t b = a; b < D; ++b)
      emit(std::string("momentum_flux_") + ax[a] + ax[b], energy,
           "kinetic momentum flux sum m v_a v_b W / V", false, k[L::flux + L::sym(a, b)] / V);
  emit("kinetic_energy_density", energy, "sum m v^2/2 W / V (translational)", false,
       k[L::ke] / V);
  for (std::size_t a = 0; a < D; ++a)
    emit(std::string("energy_flux_") + ax[a], eflux,
         "kinetic energy flux sum m v^2 v_a/2 W / V", false, k[L::eflux + a] / V);
  for (std::size_t a = 0; a < D; ++a)
    for (std::size_t b = 0; b < D; ++b)
      emit(std::string("collisional_stress_") + ax[a] + ax[b], energy,
           "(1/(V t)) sum r_ij,a J_b along the branch (compression positive)", false,
           c[L::stress + a * D + b] / V);
  for (std::size_t a = 0; a < D; ++a)
    emit(std::string("collisional_energy_flux_") + ax[a], eflux,
         "(1/(V t)) sum r_ij,a (dE_i - dE_j)/2 along the branch", false, c[L::cflux + a] / V);
  emit("dissipation", unit::power_density(D), "energy lost in collisions per volume per time", false,
       c[L::diss] / V);
  // ---- derived from the averaged primary fields
  for (std::size_t a = 0; a < D; ++a)
    emit(std::string("velocity_") + ax[a], unit::velocity, "momentum density / mass density", true, u[a]);
  std::array<std::array<double, D>, D> Pk{};
  double u2 = 0.0;
  for (std::size_t a = 0; a < D; ++a) {
    u2 += u[a] * u[a];
    for (std::size_t b = 0; b < D; ++b)
      Pk[a][b] = (k[L::flux + L::sym(a, b)] - k[L::mass] * u[a] * u[b]) / V;
  }
  double trPk = 0.0, trPc = 0.0;
  for (std::size_t a = 0; a < D; ++a) {
    trPk += Pk[a][a];
    trPc += c[L::stress + a * D + a] / V;
  }
  const double T = trPk / (static_cast<double>(D) * n);
  emit("temperature", unit::temperature, "per degree of freedom: (tr K - rho u^2)/(D n)", true, T);
  for (std::size_t a = 0; a < D; ++a)
    emit(std::string("temperature_") + ax[a] + ax[a], unit::temperature, "(K_aa - rho u_a^2)/n", true,
         Pk[a][a] / n);
  for (std::size_t a = 0; a < D; ++a)
    for (std::size_t b = a; b < D; ++b)
      emit(std::string("kinetic_stress_") + ax[a] + ax[b], energy, "K_ab - rho u_a u_b", true,
           Pk[a][b]);
  for (std::size_t a = 0; a < D; ++a)
    for (std::size_t b = 0; b < D; ++b)
      emit(std::string("stress_") + ax[a] + ax[b], energy, "kinetic + collisional stress",
           true, Pk[a][b] + c[L::stress + a * D + b] / V);
  emit("pressure", energy, "trace of kinetic + collisional stress / D", true,
       (trPk + trPc) / static_cast<double>(D));
  emit("kinetic_pressure", energy, "trace of kinetic stress / D", true,
       trPk / static_cast<double>(D));
  emit("collisional_pressure", energy, "trace of collisional stress / D", true,
       trPc / static_cast<double>(D));
  emit("nT", energy, "n T (= kinetic_pressure)", true, n * T);
  std::array<double, D> qk{}, qc{};
  for (std::size_t a = 0; a < D; ++a) {
    // sum m |v-u|^2 (v-u)_a / 2 = E_a - e u_a - u_b K_ba + rho u^2 u_a
    double uK = 0.0, uS = 0.0;
    for (std::size_t b = 0; b < D; ++b) {
      uK += u[b] * k[L::flux + L::sym(a, b)];
      uS += u[b] * c[L::stress + a * D + b];
    }
    qk[a] = (k[L::eflux + a] - k[L::ke] * u[a] - uK + k[L::mass] * u2 * u[a]) / V;
    qc[a] = (c[L::cflux + a] - uS) / V;  // energy flux in the frame moving with u
  }
  for (std::size_t a = 0; a < D; ++a)
    emit(std::string("kinetic_heat_flux_") + ax[a], eflux,
         "sum m |v-u|^2 (v-u)_a / 2 W / V", true, qk[a]);
  for (std::size_t a = 0; a < D; ++a)
    emit(std::string("collisional_heat_flux_") + ax[a], eflux,
         "collisional energy flux - u_b sigma^c_ab", true, qc[a]);
  for (std::size_t a = 0; a < D; ++a)
    emit(std::string("heat_flux_") + ax[a], eflux, "kinetic + collisional heat flux",
         true, qk[a] + qc[a]);
  if (c2) {
    const double cs = std::sqrt(c2(n, T));
    emit("sound_speed", unit::velocity, "c = sqrt(dp/drho) at fixed T from the equation of state", true, cs);
    emit("mach_number", unit::dimensionless, "|u| / c (thesis eq. 6.6)", true, std::sqrt(u2) / cs);
  }
}
}  // namespace

template <int D>
fields::FieldSet CoarseGrainer<D>::finish(const detail::Stream& st, const Provenance& prov,
                                          const EquationOfState* eos) const {
  analysis::BlockInfo info;
  const std::vector<detail::Block> blocks = st.blocks(opt_, info);
  return finish(blocks, info, prov, eos);
}

template <int D>
fields::FieldSet CoarseGrainer<D>::finish(const std::vector<detail::Block>& blocks, const analysis::BlockInfo& info,
                                          const Provenance& prov, const EquationOfState* eos) const {
  using L = Layout<D>;
  if (blocks.empty()) throw Error("coarsegrain: no samples to average");
  const Geometry& g = *geo_;
  const std::size_t ncell = g.cells();
  const SoundSpeedSquared none;
  const SoundSpeedSquared& c2 = eos ? eos->sound_speed_squared : none;
  std::vector<FieldSpec> specs;
  {
    std::array<double, L::nk> k{};
    std::array<double, L::nc> c{};
    cell_fields<D>(k.data(), c.data(), 1.0, c2, &specs, nullptr);
  }
  const std::size_t nf = specs.size();
  // values of all fields of all cells from one (partial) total
  auto evaluate = [&](const detail::Block& b, std::vector<double>& out) {
    out.assign(ncell * nf, 0.0);
    std::array<double, L::nk> k{};
    std::array<double, L::nc> c{};
    for (std::size_t cell = 0; cell < ncell; ++cell) {
      for (std::size_t f = 0; f < L::nk; ++f)
        k[f] = b.kin[cell * L::nk + f] / static_cast<double>(b.samples);
      for (std::size_t f = 0; f < L::nc; ++f)
        c[f] = b.duration > 0.0 ? b.col[cell * L::nc + f] / b.duration : 0.0;
      cell_fields<D>(k.data(), c.data(), g.cell_volume, c2, nullptr,
                     &out[cell * nf]);
    }
  };
  detail::Block total = blocks.front();
  for (std::size_t b = 1; b < blocks.size(); ++b) total.add(blocks[b]);
  std::vector<double> value;
  evaluate(total, value);
  const std::size_t nb = blocks.size();
  // Jackknife over blocks: theta_(b) from all blocks but b (NaN errors with a single block).
  analysis::Jackknife jackknife(ncell * nf);
  if (nb >= 2) {
    std::vector<double> loo;
    for (std::size_t b = 0; b < nb; ++b) {
      detail::Block part = total;
      part.subtract(blocks[b]);
      evaluate(part, loo);
      jackknife.add(loo);
    }
  }
  const std::vector<double> err = jackknife.errors();
  // Blocks in which a cell held mass (the independent samples behind its derived fields).
  std::vector<std::int64_t> occupied(ncell, 0);
  for (const auto& b : blocks)
    for (std::size_t cell = 0; cell < ncell; ++cell)
      if (b.kin[cell * L::nk + L::mass] > 0.0) ++occupied[cell];

  fields::FieldSet fs;
  fs.grid = grid();
  fs.provenance = prov;
  if (fs.provenance.source.empty()) fs.provenance.source = "particles";
  for (std::size_t f = 0; f < nf; ++f) {
    fields::Field fld;
    fld.name = specs[f].name;
    fld.units = specs[f].units;
    fld.description = specs[f].description;
    fld.derived = specs[f].derived;
    fld.value.resize(ncell);
    fld.error.resize(ncell);
    fld.count.resize(ncell);
    for (std::size_t cell = 0; cell < ncell; ++cell) {
      fld.value[cell] = value[cell * nf + f];
      fld.error[cell] = err[cell * nf + f];
      fld.count[cell] = fld.derived ? occupied[cell] : static_cast<std::int64_t>(nb);
    }
    fs.add(std::move(fld));
  }
  auto& md = fs.metadata;
  md["coarse_graining.coordinates"] = to_string(opt_.coordinates);
  md["coarse_graining.resolved_directions"] =
      std::string(opt_.coordinates == Coordinates::Global ? "none"
                  : opt_.coordinates == Coordinates::Z    ? "z"
                                                          : "x z");
  md["coarse_graining.averaged_directions"] =
      std::string(opt_.coordinates == Coordinates::XZ ? (D == 3 ? "y" : "none")
                  : opt_.coordinates == Coordinates::Z ? (D == 3 ? "x y" : "x")
                                                       : (D == 3 ? "x y z" : "x z"));
  md["coarse_graining.kernel"] = to_string(g.kernel.type());
  md["coarse_graining.bin"] = opt_.coordinates == Coordinates::Global ? g.z.h : opt_.bin;
  md["coarse_graining.width"] = g.heaviside ? (opt_.coordinates == Coordinates::Global ? g.z.h : opt_.bin)
                                            : opt_.width;
  md["coarse_graining.cutoff"] = g.heaviside ? 0.0 : g.kernel.support();
  if (opt_.coordinates == Coordinates::XZ && g.heaviside)
    md["coarse_graining.map_volume"] =
        std::string(opt_.map_volume == MapVolume::Exact ? "exact" : "separable");
  md["coarse_graining.com_shift"] = std::int64_t{opt_.com_shift ? 1 : 0};
  md["coarse_graining.wall_collisions_in_fields"] = std::int64_t{opt_.wall_collisions_in_fields ? 1 : 0};
  md["coarse_graining.dimension"] = std::int64_t{D};
  md["coarse_graining.cell_volume"] = g.cell_volume;
  md["coarse_graining.box_lengths"] = g.box_lengths;
  md["time.t_start"] = total.t_first;
  md["time.t_end"] = total.t_last;
  md["time.averaging"] = std::string("uniform over sampling times; collisional rates = sum / window");
  md["statistics.samples"] = info.samples;
  md["statistics.blocks"] = info.blocks;
  md["statistics.block_length"] = info.block_length;
  md["statistics.tau_int"] = info.tau_int;
  md["statistics.independent_runs"] = std::int64_t{info.independent_runs ? 1 : 0};
  md["statistics.blocks_adequate"] = std::int64_t{info.adequate ? 1 : 0};
  md["statistics.error"] = std::string("jackknife standard error over independent blocks");
  md["conventions.temperature"] = std::string("per degree of freedom: T = m <|v-u|^2> / D");
  md["conventions.stress"] = std::string(
      "positive in compression; collisional_stress_ab = (1/(V t)) sum r_ij,a J_i,b (branch index first)");
  if (eos) md["coarse_graining.eos"] = eos->name;
  // Wall momentum and energy input per unit base area and time (global).
  std::vector<double> wf(D);
  for (std::size_t a = 0; a < D; ++a)
    wf[a] = total.duration > 0.0 ? total.wall[a] / (g.base_area * total.duration) : 0.0;
  md["wall.force_per_base"] = wf;
  md["wall.energy_input_per_base"] =
      total.duration > 0.0 ? total.wall[D] / (g.base_area * total.duration) : 0.0;
  return fs;
}

template <int D>
fields::FieldSet CoarseGrainer<D>::result(const Provenance& provenance, const EquationOfState* eos) const {
  if (!all_ || all_->samples() == 0) throw Error("coarsegrain: no samples taken");
  return finish(*all_, provenance, eos);
}

template <int D>
std::optional<std::pair<fields::FieldSet, fields::FieldSet>> CoarseGrainer<D>::half_results(
    const Provenance& provenance, const EquationOfState* eos) const {
  if (!all_ || all_->samples() == 0) throw Error("coarsegrain: no samples taken");
  analysis::BlockInfo info;
  const std::vector<detail::Block> blocks = all_->blocks(opt_, info);
  if (blocks.size() < 4) return std::nullopt;
  const auto mid = blocks.begin() + static_cast<std::ptrdiff_t>(blocks.size() / 2);
  const std::vector<detail::Block> first(blocks.begin(), mid), second(mid, blocks.end());
  analysis::BlockInfo half = info;
  half.blocks = static_cast<std::int64_t>(first.size());
  auto a = finish(first, half, provenance, eos);
  half.blocks = static_cast<std::int64_t>(second.size());
  return std::pair{std::move(a), finish(second, half, provenance, eos)};
}

template <int D>
std::vector<fields::FieldSet> CoarseGrainer<D>::block_results(const Provenance& provenance,
                                                              const EquationOfState* eos) const {
  if (!all_ || all_->samples() == 0) throw Error("coarsegrain: no samples taken");
  analysis::BlockInfo info;
  const std::vector<detail::Block> blocks = all_->blocks(opt_, info);
  std::vector<fields::FieldSet> out;
  if (blocks.size() < 2) return out;
  analysis::BlockInfo one = info;
  one.blocks = 1;
  for (const auto& b : blocks) out.push_back(finish({b}, one, provenance, eos));
  return out;
}

template <int D>
std::vector<fields::FieldSet> CoarseGrainer<D>::phase_results(const Provenance& provenance,
                                                              const EquationOfState* eos) const {
  std::vector<fields::FieldSet> out;
  for (std::size_t p = 0; p < phase_.size(); ++p) {
    if (phase_[p]->samples() == 0) throw Error("coarsegrain: phase bin " + std::to_string(p) + " has no samples");
    out.push_back(finish(*phase_[p], provenance, eos));
    const double w = 2.0 * std::numbers::pi / static_cast<double>(phase_.size());
    out.back().metadata["phase.bin"] = static_cast<std::int64_t>(p);
    out.back().metadata["phase.lo"] = w * static_cast<double>(p);
    out.back().metadata["phase.hi"] = w * static_cast<double>(p + 1);
  }
  return out;
}

template class CoarseGrainer<2>;
template class CoarseGrainer<3>;

}  // namespace gw::coarsegrain
