// Floor motion of a vibrated box and the particle-floor root finders (docs/particles.md).
#include "gw/particles/vibration.hpp"

#include <algorithm>

#include "gw/common/error.hpp"
#include "gw/particles/free_flight.hpp"

namespace gw::particles::vibration {

namespace {
// Safe steps of one sine search before it gives up and accepts the current time as contact
// (counted in RootStats::capped). Only an endless near-tangent crawl can reach it.
constexpr int kMaxSteps = 100000;
// Half periods scanned by one biparabolic search while the particle stays in the band |z| <= A.
constexpr int kMaxPieces = 10000000;
constexpr double kEps = std::numeric_limits<double>::epsilon();
// Positive root s* of f + f' s - M s^2 / 2 = 0 (f >= 0), cancellation-free for f' < 0.
double safe_step(double f, double fp, double M) {
  const double r = std::sqrt(fp * fp + 2 * M * f);
  return fp >= 0 ? (fp + r) / M : 2 * f / (r - fp);
}
// +1 for the floor, -1 for the lid: the gap searched is f = sigma (y - z_w) (see the header).
double side_sign(MovingWall wall) { return wall == MovingWall::Floor ? 1.0 : -1.0; }
// Exact free flight of a particle at height y (velocity yv) outside the band |z| <= A to the
// band's edge facing the wall: down to z = A (floor) or up to z = -A (lid); kNever if it turns
// before (possible only below the lid).
double time_to_band(double y, double yv, double g, double A, double sigma) {
  return sigma > 0 ? flight::time_down(y - A, yv, g) : flight::time_up(-A - y, yv, g);
}
}  // namespace

FloorMotion::FloorMotion(DriveShape shape, double amplitude, double frequency)
    : shape_(shape), A_(amplitude), w_(frequency) {
  if (shape_ == DriveShape::None) return;
  if (!(A_ > 0) || !(w_ > 0) || !std::isfinite(A_) || !std::isfinite(w_))
    throw InputError("particles: a vibrated floor needs amplitude > 0 and angular frequency > 0");
  T_ = kTwoPi / w_;
  half_ = T_ / 2;
  c1_ = 8 * A_ / T_;
  c2_ = 16 * A_ / (T_ * T_);
  tol_ = 1e-12 * (1 + A_);
}

double FloorMotion::contact_tolerance(double t, double relative_speed) const {
  return tol_ + 2 * kEps * std::fabs(t) * (A_ * w_ + std::fabs(relative_speed));
}

double FloorMotion::piece_of(double t) const { return std::floor(t / half_); }

double FloorMotion::position(double t) const {
  switch (shape_) {
    case DriveShape::Sine: return A_ * std::sin(w_ * t);
    case DriveShape::Biparabolic: {
      const double k = piece_of(t), s = t - k * half_;
      const double sgn = std::fmod(k, 2.0) == 0 ? 1.0 : -1.0;
      return sgn * (c1_ * s - c2_ * s * s);
    }
    default: return 0.0;
  }
}

double FloorMotion::velocity(double t) const {
  switch (shape_) {
    case DriveShape::Sine: return A_ * w_ * std::cos(w_ * t);
    case DriveShape::Biparabolic: {
      const double k = piece_of(t), s = t - k * half_;
      const double sgn = std::fmod(k, 2.0) == 0 ? 1.0 : -1.0;
      return sgn * (c1_ - 2 * c2_ * s);
    }
    default: return 0.0;
  }
}

double FloorMotion::acceleration(double t) const {
  switch (shape_) {
    case DriveShape::Sine: return -A_ * w_ * w_ * std::sin(w_ * t);
    case DriveShape::Biparabolic: return std::fmod(piece_of(t), 2.0) == 0 ? -2 * c2_ : 2 * c2_;
    default: return 0.0;
  }
}

double FloorMotion::phase(double t) const {
  if (!active()) return 0.0;
  double p = std::fmod(w_ * t, kTwoPi);
  if (p < 0) p += kTwoPi;
  return p >= kTwoPi ? 0.0 : p;
}

double first_down_root(double F0, double F1, double c, double L) {
  if (F0 <= 0) {
    // In contact: caught now if approaching (or at rest relative to the floor and being pushed
    // into it), otherwise at the second root of F1 tau + c tau^2.
    if (F1 < 0 || (F1 == 0 && c < 0)) return 0.0;
    if (c < 0) {
      const double r = -F1 / c;
      return r <= L ? r : kNever;
    }
    return kNever;
  }
  if (c == 0) {
    if (!(F1 < 0)) return kNever;
    const double r = -F0 / F1;
    return r <= L ? r : kNever;
  }
  const double disc = F1 * F1 - 4 * c * F0;
  if (!(disc > 0)) return kNever;  // no real root, or a tangency (no impact)
  // Cancellation-free roots q / c and F0 / q.
  const double q = -0.5 * (F1 + std::copysign(std::sqrt(disc), F1));
  double best = kNever;
  for (double r : {q / c, F0 / q})
    if (r >= 0 && r < best) best = r;
  return best <= L ? best : kNever;
}

double FloorMotion::first_contact(double t0, double h, double v, double g, double t_max,
                                  RootStats* stats, MovingWall wall) const {
  switch (shape_) {
    case DriveShape::Sine: return first_contact_sine(t0, h, v, g, t_max, stats, wall);
    case DriveShape::Biparabolic: return first_contact_biparabolic(t0, h, v, g, t_max, wall);
    default: {
      const double t = t0 + (wall == MovingWall::Floor ? flight::time_down(h, v, g) : flight::time_up(-h, v, g));
      return t <= t_max ? t : kNever;
    }
  }
}

double FloorMotion::first_contact_biparabolic(double t0, double h, double v, double g, double t_max,
                                              MovingWall wall) const {
  // The time since t0 (tau) is the master variable; absolute times are only formed for the
  // result, so that large t0 (coarse ulp) does not quantise the search.
  const double sig = side_sign(wall);
  double tau = 0;
  bool jumped = false;
  if (sig * h > A_) {  // outside the band |z| <= A the wall cannot be reached: fly there exactly
    tau = time_to_band(h, v, g, A_, sig);
    if (!(t0 + tau <= t_max)) return kNever;
    jumped = true;
  }
  double k = piece_of(t0 + tau);
  for (int n = 0; n < kMaxPieces; ++n) {
    const double y = h + v * tau - 0.5 * g * tau * tau, yv = v - g * tau;
    if (!jumped && sig * y > A_ + tol_) {  // left the band away from the wall: fly back to it
      const double s = time_to_band(y, yv, g, A_, sig);
      if (!(t0 + tau + s <= t_max)) return kNever;
      tau += s;
      k = piece_of(t0 + tau);
      jumped = true;  // now at z = A up to round-off: do not jump again
      continue;
    }
    jumped = false;
    // On this half period the gap particle - wall is an exact quadratic in the time from t.
    const double base = t0 - k * half_;  // start of the piece relative to t0 (exact-ish difference)
    const double s = std::max(base + tau, 0.0);
    const double sgn = std::fmod(k, 2.0) == 0 ? 1.0 : -1.0;
    const double F0 = sig * (y - sgn * (c1_ * s - c2_ * s * s));
    const double F1 = sig * (yv - sgn * (c1_ - 2 * c2_ * s));
    const double c = sig * (-0.5 * g + sgn * c2_);
    const double r = first_down_root(F0, F1, c, std::max(half_ - s, 0.0));
    if (r < kNever) return t0 + tau + r <= t_max ? t0 + tau + r : kNever;
    k += 1;
    tau = std::max(tau, half_ - base);  // start of the next piece
    if (!(t0 + tau <= t_max)) return kNever;
  }
  throw Error("particles: biparabolic wall search did not terminate");
}

// Sine floor: f(s) = y(s) - A sin(w (t0 + s)) with |f''| <= M = g + A w^2 (the lid: f = -(y - A sin),
// same bound, the band left below instead of above). From any point with
// gap f >= 0 and slope f', the lower bound f + f' s - M s^2 / 2 stays positive up to
// s* = (f' + sqrt(f'^2 + 2 M f)) / M, so stepping by s* can never pass the first root
// (conservative advancement); it converges to a transversal root quadratically from above.
// Where the gap is already below the tolerance tol but the particle is not approaching (a grazing
// touch or a particle just leaving the floor), the step is the root of f + f' s - M s^2/2 = -tol:
// over it f cannot dip below -tol, so no contact deeper than the tolerance is ever skipped, and
// a step from f = 0 has at least the length sqrt(2 tol / M) (no stall).
double FloorMotion::first_contact_sine(double t0, double h, double v, double g, double t_max,
                                       RootStats* stats, MovingWall wall) const {
  if (stats) ++stats->calls;
  const double sig = side_sign(wall);
  const double M = g + A_ * w_ * w_;
  const double s_min = std::sqrt(2 * tol_ / M);
  double tau = 0;
  for (int it = 0;; ++it) {
    double y = h + v * tau - 0.5 * g * tau * tau, yv = v - g * tau;
    if (sig * y > A_ + tol_) {  // outside the band: exact free flight to its edge
      const double s = time_to_band(y, yv, g, A_, sig);
      if (!(t0 + tau + s <= t_max)) return kNever;
      tau += s;
      y = h + v * tau - 0.5 * g * tau * tau;
      yv = v - g * tau;
    }
    // Evaluate at the time the engine will use: t rounded to a double, the particle advanced by
    // t - t0 as advance() does, so that the gap seen here is the one seen when the event runs
    // (otherwise the gap would differ by |v| ulp(t), 1e-7 d late in long runs).
    const double t = t0 + tau;
    const double tq = t - t0;
    y = h + v * tq - 0.5 * g * tq * tq;
    yv = v - g * tq;
    const double ph = w_ * t;
    const double f = sig * (y - A_ * std::sin(ph));
    const double fp = sig * (yv - A_ * w_ * std::cos(ph));
    const double tol = contact_tolerance(t, fp);  // grows with ulp(t), see the header
    double step;
    if (f <= tol) {
      if (fp < 0) {
        // Contact within the tolerance. One Newton step where it is accurate (error of order
        // M f^2 / |f'|^3); skipped for slow grazing contacts.
        if (fp * fp > 100 * M * std::max(f, 0.0)) return t + std::max(f, 0.0) / -fp;
        return t;
      }
      // Grazing or leaving: step so that the gap cannot fall below -tol (the lower bound
      // f + f' s - M s^2/2 >= -tol), never accumulating dips.
      step = f + tol > 0 ? safe_step(f + tol, fp, M) : std::max(2 * fp / M, s_min);
    } else {
      step = safe_step(f, fp, M);
    }
    if (stats) ++stats->steps;
    if (it >= kMaxSteps) {
      if (stats) ++stats->capped;
      return t;
    }
    tau += step;
    if (!(t0 + tau <= t_max)) return kNever;
  }
}

}  // namespace gw::particles::vibration
