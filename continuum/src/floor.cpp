#include "gw/continuum/floor.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace gw::continuum {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

double FloorDrive::period() const { return kTwoPi / frequency; }

double FloorDrive::position(double t) const {
  if (shape == FloorShape::sine) return amplitude * std::sin(frequency * t);
  const double T = period(), half = 0.5 * T, c1 = 8.0 * amplitude / T, c2 = 16.0 * amplitude / (T * T);
  const double k = std::floor(t / half), s = t - k * half;
  const double sgn = std::fmod(k, 2.0) == 0.0 ? 1.0 : -1.0;
  return sgn * (c1 * s - c2 * s * s);
}

double FloorDrive::velocity(double t) const {
  if (shape == FloorShape::sine) return amplitude * frequency * std::cos(frequency * t);
  const double T = period(), half = 0.5 * T, c1 = 8.0 * amplitude / T, c2 = 16.0 * amplitude / (T * T);
  const double k = std::floor(t / half), s = t - k * half;
  const double sgn = std::fmod(k, 2.0) == 0.0 ? 1.0 : -1.0;
  return sgn * (c1 - 2.0 * c2 * s);
}

double FloorDrive::next_kink(double t) const {
  if (shape == FloorShape::sine) return std::numeric_limits<double>::infinity();
  const double half = 0.5 * period(), at_t = kKinkTolerance * half;
  double k = std::floor(t / half) + 1.0;
  if (k * half <= t + at_t) k += 1.0;  // a kink within round-off of t is at t
  return k * half;
}

double FloorDrive::velocity_amplitude() const {
  return shape == FloorShape::sine ? amplitude * frequency : 4.0 * amplitude * frequency / std::numbers::pi;
}

double FloorDrive::mean_square_velocity() const {
  const double u = velocity_amplitude();
  return shape == FloorShape::sine ? 0.5 * u * u : u * u / 3.0;
}

FloorFluxes floor_fluxes(double W, double p, double T, double m, double e) {
  const double s = std::sqrt(T / m), x = W / s;
  const double phi = std::exp(-0.5 * x * x) / std::sqrt(kTwoPi);
  const double Phi = 0.5 * std::erfc(-x / std::numbers::sqrt2);
  const double J1 = x * Phi + phi;
  const double J2 = (1.0 + x * x) * Phi + x * phi;
  const double J3 = (x * x * x + 3.0 * x) * Phi + (x * x + 2.0) * phi;
  const double n_in = 2.0 * p / ((1.0 + e) * T);  // F(0) = p
  FloorFluxes f;
  f.collisions = n_in * s * J1;
  f.force = 2.0 * p * J2;
  f.heat = p * s * (2.0 * x * J2 - (1.0 - e) * J3);
  return f;
}

double mean_floor_heat(const FloorDrive& floor, double p, double T, double m) {
  const double u = floor.velocity_amplitude(), e = floor.restitution;
  if (floor.shape == FloorShape::biparabolic) {
    // V runs linearly over [-u, u] on each half period: <Q> = (1/2) int_{-1}^{1} Q(u xi) d xi.
    // Q is analytic in W: 20-point Gauss-Legendre on each half [-1, 0], [0, 1] is exact to round-off.
    static constexpr std::array<double, 10> x = {0.0765265211334973, 0.2277858511416451, 0.3737060887154195,
                                                 0.5108670019508271, 0.6360536807265150, 0.7463319064601508,
                                                 0.8391169718222188, 0.9122344282513259, 0.9639719272779138,
                                                 0.9931285991850949};
    static constexpr std::array<double, 10> w = {0.1527533871307258, 0.1491729864726037, 0.1420961093183820,
                                                 0.1316886384491766, 0.1181945319615184, 0.1019301198172404,
                                                 0.0832767415767048, 0.0626720483341091, 0.0406014298003869,
                                                 0.0176140071391521};
    double acc = 0.0;
    for (int half = 0; half < 2; ++half)
      for (std::size_t i = 0; i < x.size(); ++i)
        for (double sgn : {-1.0, 1.0}) {
          // node of [0, 1] (or [-1, 0]): (1 + sgn x_i)/2, weight w_i/2
          const double xi = (half == 0 ? 1.0 : -1.0) * 0.5 * (1.0 + sgn * x[i]);
          acc += 0.5 * w[i] * floor_fluxes(u * xi, p, T, m, e).heat;
        }
    return 0.5 * acc;
  }
  // Sine: V = u cos(theta), theta uniform; the trapezoidal rule of a periodic analytic function.
  constexpr int K = 128;
  double acc = 0.0;
  for (int k = 0; k < K; ++k) acc += floor_fluxes(u * std::cos(kTwoPi * (k + 0.5) / K), p, T, m, e).heat;
  return acc / K;
}

}  // namespace gw::continuum
