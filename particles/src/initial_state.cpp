#include "gw/particles/initial_state.hpp"

#include <Random123/philox.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "gw/common/error.hpp"

namespace gw::particles {

namespace {
constexpr std::uint64_t kInitStream = 0x494e4954ull;  // "INIT"
constexpr double kPi = 3.14159265358979323846;

// Eight uniforms in (0,1) for particle i.
std::array<double, 8> uniforms(std::uint64_t seed, std::uint64_t i) {
  r123::Philox4x64 gen;
  std::array<double, 8> u{};
  for (std::uint64_t block = 0; block < 2; ++block) {
    const auto out = gen({{block, kInitStream, 0, 0}}, {{seed, i}});
    for (int k = 0; k < 4; ++k)
      u[block * 4 + k] = (static_cast<double>(out.v[k] >> 11) + 0.5) * 0x1p-53;
  }
  return u;
}
}  // namespace

template <int D>
double particle_volume(double d) {
  return D == 2 ? kPi * d * d / 4 : kPi * d * d * d / 6;
}

template <int D>
double periodic_box_side(std::size_t N, double packing) {
  return std::pow(static_cast<double>(N) * particle_volume<D>() / packing, 1.0 / D);
}

template <int D>
InitialState<D> perturbed_lattice(const SystemParams<D>& p, std::size_t N, double packing,
                                  double T) {
  if (N == 0) throw InputError("particles: initial lattice needs N > 0");
  const double v0 = particle_volume<D>();
  const bool bed = p.gravity > 0;
  std::array<std::size_t, D> n{};
  std::array<double, D> a{};
  if (!bed) {
    double V = 1;
    for (int k = 0; k < D; ++k) V *= p.hi[k] - p.lo[k];
    if (packing > 0 && std::fabs(static_cast<double>(N) * v0 / V - packing) > 1e-6 * packing)
      throw InputError("particles: packing " + std::to_string(packing) + " inconsistent with N = " +
                       std::to_string(N) + " in the box (gives " + std::to_string(static_cast<double>(N) * v0 / V) + ")");
    // Largest spacing s with prod floor(L_k / s) >= N.
    double s = std::pow(V / static_cast<double>(N), 1.0 / D);
    while (true) {
      std::size_t total = 1;
      for (int k = 0; k < D; ++k) {
        n[k] = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor((p.hi[k] - p.lo[k]) / s)));
        total *= n[k];
      }
      if (total >= N) break;
      s *= 0.999;
    }
    for (int k = 0; k < D; ++k) a[k] = (p.hi[k] - p.lo[k]) / static_cast<double>(n[k]);
  } else {
    if (!(packing > 0)) throw InputError("particles: bed packing must be positive");
    // Lateral counts: round each L/s down or up, whichever combination leaves the larger
    // smallest spacing once the vertical spacing fixes the packing.
    const double s = std::pow(v0 / packing, 1.0 / D);
    double best_min = -1;
    std::size_t per_layer = 1;
    for (int mask = 0; mask < (1 << (D - 1)); ++mask) {
      std::array<std::size_t, D> nn{};
      std::array<double, D> aa{};
      double area = 1, smallest = std::numeric_limits<double>::infinity();
      std::size_t layer = 1;
      for (int k = 0; k < D - 1; ++k) {
        const double L = p.hi[k] - p.lo[k];
        const bool up = (mask >> k) & 1;
        nn[k] = std::max<std::size_t>(1, static_cast<std::size_t>(up ? std::ceil(L / s) : std::floor(L / s)));
        aa[k] = L / static_cast<double>(nn[k]);
        area *= aa[k];
        layer *= nn[k];
        smallest = std::min(smallest, aa[k]);
      }
      aa[D - 1] = v0 / (packing * area);
      smallest = std::min(smallest, aa[D - 1]);
      if (smallest > best_min) best_min = smallest, n = nn, a = aa, per_layer = layer;
    }
    n[D - 1] = (N + per_layer - 1) / per_layer;
    if (p.walls[D - 1][1].kind != WallKind::Open &&
        p.lo[D - 1] + static_cast<double>(n[D - 1]) * a[D - 1] > p.hi[D - 1])
      throw InputError("particles: the bed does not fit below the lid");
  }
  for (int k = 0; k < D; ++k)
    if (a[k] <= 1.0)
      throw InputError("particles: packing " + std::to_string(packing) +
                       " too high for an overlap-free lattice (spacing " + std::to_string(a[k]) + ")");

  InitialState<D> s;
  s.position.resize(N);
  s.velocity.resize(N);
  Vec<D> mean{};
  for (std::size_t i = 0; i < N; ++i) {
    const auto u = uniforms(p.seed, i);
    std::size_t rest = i;
    for (int k = 0; k < D; ++k) {
      const std::size_t q = rest % n[k];
      rest /= n[k];
      const double amp = 0.49 * (a[k] - 1.0);  // keeps every pair and wall clear
      s.position[i][k] = p.lo[k] + (static_cast<double>(q) + 0.5) * a[k] + amp * (2 * u[k] - 1);
    }
    // Box-Muller: uniforms (u3, u4) give components 0, 1; (u5, u6) give component 2.
    for (int k = 0; k < D; ++k) {
      const int pair = k / 2;
      const double r = std::sqrt(-2 * std::log(u[3 + 2 * pair]));
      const double phi = 2 * kPi * u[4 + 2 * pair];
      s.velocity[i][k] = r * (k % 2 == 0 ? std::cos(phi) : std::sin(phi));
    }
    for (int k = 0; k < D; ++k) mean[k] += s.velocity[i][k] / static_cast<double>(N);
  }
  bool all_periodic = true;
  for (int k = 0; k < D; ++k) all_periodic = all_periodic && p.walls[k][0].kind == WallKind::Periodic;
  double sum2 = 0;
  for (auto& v : s.velocity)
    for (int k = 0; k < D; ++k) {
      if (all_periodic) v[k] -= mean[k];
      sum2 += v[k] * v[k];
    }
  const double scale = T > 0 ? std::sqrt(T * D * static_cast<double>(N) / sum2) : 0.0;
  for (auto& v : s.velocity)
    for (int k = 0; k < D; ++k) v[k] *= scale;
  return s;
}

template <int D>
void require_finite(const InitialState<D>& s, const std::string& source) {
  auto check = [&](const auto& values, const char* what) {
    for (std::size_t i = 0; i < values.size(); ++i)
      for (const double x : values[i])
        if (!std::isfinite(x))
          throw InputError("particles: " + source + ": particle " + std::to_string(i) + " has a non-finite " +
                           what + " (" + std::to_string(x) + ")");
  };
  check(s.position, "position");
  check(s.velocity, "velocity");
  check(s.angular_velocity, "angular velocity");
}

template void require_finite(const InitialState<2>&, const std::string&);
template void require_finite(const InitialState<3>&, const std::string&);
template double particle_volume<2>(double);
template double particle_volume<3>(double);
template double periodic_box_side<2>(std::size_t, double);
template double periodic_box_side<3>(std::size_t, double);
template InitialState<2> perturbed_lattice(const SystemParams<2>&, std::size_t, double, double);
template InitialState<3> perturbed_lattice(const SystemParams<3>&, std::size_t, double, double);

}  // namespace gw::particles
