#pragma once
// Free flight under gravity and all root finding of the engine (DynamO style: collision laws
// never solve for times, this file never changes velocities). Motion along one axis with
// constant acceleration -a: x(t) = x + v t - a t^2 / 2 (a = g on z, 0 laterally).
//
// All quadratic roots use the cancellation-free forms q = -(b + sign(b) sqrt(disc)) / 2,
// roots q / A and C / q, so grazing and near contacts keep full relative precision.
#include <cmath>
#include <limits>

namespace gw::particles::flight {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

/// Time until the coordinate, now `h` above a target level, reaches the level moving DOWN
/// (dx/dt < 0 at the crossing). A slightly negative h (round-off) is treated as h = 0, so a
/// particle that just left the level upward is not caught again, and one below it moving down
/// is caught at once (t = 0).
inline double time_down(double h, double v, double a) {
  if (h < 0) h = 0;
  if (a == 0) return v < 0 ? h / -v : kNever;
  const double s = std::sqrt(v * v + 2 * a * h);
  // Larger root of (a/2) t^2 - v t - h = 0.
  return v >= 0 ? (v + s) / a : 2 * h / (s - v);
}

/// Time until the coordinate, now `H` below a target level, reaches it moving UP; kNever if it
/// turns before. A slightly negative H is treated as 0 (crossing now if moving up).
inline double time_up(double H, double v, double a) {
  if (v <= 0) return kNever;
  if (H < 0) H = 0;
  if (a == 0) return H / v;
  const double disc = v * v - 2 * a * H;
  if (disc < 0) return kNever;
  // Smaller root of (a/2) t^2 - v t + H = 0.
  return 2 * H / (v + std::sqrt(disc));
}

/// Contact time of two spheres with relative position r, relative velocity w (straight line
/// even under gravity) and contact distance sigma, given b = r.w, r2 = r.r, w2 = w.w. Returns
/// kNever when they do not approach or miss; 0 when they approach already in contact.
inline double pair_time(double b, double r2, double w2, double sigma) {
  if (b >= 0) return kNever;
  const double c = r2 - sigma * sigma;
  if (c <= 0) return 0;
  const double disc = b * b - w2 * c;
  if (disc <= 0) return kNever;
  // Smaller root of w2 t^2 + 2 b t + c = 0 in the stable form c / (-b + sqrt(disc)).
  return c / (std::sqrt(disc) - b);
}

}  // namespace gw::particles::flight
