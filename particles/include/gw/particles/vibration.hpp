#pragma once
// Vibrated containers: motion of the floor z_w(t) and the root finders for a free-flying particle
// meeting it (docs/particles.md, "Vibrated containers"). The whole box moves rigidly and
// vertically; smooth side walls only see the vertical motion tangentially, so only the floor and
// (in a closed box) the lid enter the dynamics. Both move by z_w(t); walls are infinitely massive.
//
//   sine:         z_w(t) = A sin(w t)
//   biparabolic:  thesis sec. 2.2, piecewise quadratic in t with the phase of A sin(w t):
//                 z_w = s (8A/T) tau (1 - 2 tau/T) on each half period, tau the time since the
//                 start of the half period, s = +1 on the first half, -1 on the second, T = 2 pi/w.
//                 (The printed formula is the same curve shifted by T/2, i.e. -A at t = T/4; we
//                 shift it so that both shapes have the same drive phase.)
//
// All heights passed to the root finders are measured from the rest level of the wall searched
// (floor or lid). The lid is met from below: one search serves both walls, written for the gap
// f = sigma (y - z_w), sigma = +1 for the floor (particle's lower surface above it) and -1 for the
// lid (particle's upper surface below it); f'' is bounded by g + A w^2 for both.
#include <cmath>
#include <cstdint>
#include <limits>

namespace gw::particles {

enum class DriveShape : std::uint8_t { None, Sine, Biparabolic };

/// Vertical vibration of the whole box (amplitude A in d, angular frequency w in sqrt(g/d)).
struct DriveSpec {
  DriveShape shape = DriveShape::None;
  double amplitude = 0.0;
  double frequency = 0.0;
};

namespace vibration {

/// Which moving wall a contact search is for: the floor (met from above) or the lid (from below).
enum class MovingWall : std::uint8_t { Floor, Lid };

inline constexpr double kNever = std::numeric_limits<double>::infinity();
inline constexpr double kTwoPi = 6.283185307179586476925286766559;

/// Work counters of the sine root finder (for tests and benchmarks).
struct RootStats {
  std::uint64_t calls = 0;
  std::uint64_t steps = 0;     // safe steps taken in the band |z| <= A
  std::uint64_t capped = 0;    // searches stopped by the iteration cap (accepted as contact)
};

class FloorMotion {
 public:
  FloorMotion() = default;
  FloorMotion(DriveShape shape, double amplitude, double frequency);

  bool active() const { return shape_ != DriveShape::None; }
  DriveShape shape() const { return shape_; }
  double amplitude() const { return A_; }
  double frequency() const { return w_; }
  double period() const { return T_; }
  /// z_w(t) relative to the rest level.
  double position(double t) const;
  double velocity(double t) const;
  double acceleration(double t) const;
  /// w t mod 2 pi, in [0, 2 pi).
  double phase(double t) const;

  /// First time t in [t0, t_max] at which a particle whose lower surface is at height h above
  /// the rest level at t0, with vertical velocity v and gravity g (z = h + v s - g s^2/2), meets
  /// the floor while approaching it. kNever if there is none up to t_max. A slightly negative
  /// gap (round-off after a collision) is treated as contact: caught at once if approaching,
  /// otherwise the search continues.
  /// For wall = Lid, h is the height of the particle's UPPER surface relative to the lid's rest
  /// level (h <= 0 when inside the box) and the contact is met from below (same guarantees).
  double first_contact(double t0, double h, double v, double g, double t_max,
                       RootStats* stats = nullptr, MovingWall wall = MovingWall::Floor) const;

  /// The sine's first root, for tests: same as first_contact for a sine drive.
  double first_contact_sine(double t0, double h, double v, double g, double t_max, RootStats* stats,
                            MovingWall wall = MovingWall::Floor) const;
  double first_contact_biparabolic(double t0, double h, double v, double g, double t_max,
                                   MovingWall wall = MovingWall::Floor) const;

  /// Gap below which the sine search accepts a contact at time t with relative normal speed u:
  /// 1e-12 (1 + A) plus the resolution of the gap at that time: the floor is evaluated at t
  /// rounded to ulp(t) and the particle advanced by a difference of such times, so the gap is
  /// known to ~ulp(t) (A w + |u|). The engine passes times relative to its moving origin (below
  /// about 64), which keeps this bounded in long runs.
  double contact_tolerance(double t, double relative_speed) const;

 private:
  DriveShape shape_ = DriveShape::None;
  double A_ = 0, w_ = 0, T_ = 0, half_ = 0;
  double c1_ = 0, c2_ = 0;  // biparabolic: z = s (c1 tau - c2 tau^2), c1 = 8A/T, c2 = 16A/T^2
  double tol_ = 0;
  // Biparabolic: index of the half period containing t (t in [k half, (k+1) half)).
  double piece_of(double t) const;
};

/// First tau in [0, L] at which F(tau) = F0 + F1 tau + c tau^2 reaches 0 from above (F0 < 0 is
/// treated as 0, i.e. in contact); kNever if none. A double root (tangency) is not a contact.
double first_down_root(double F0, double F1, double c, double L);

}  // namespace vibration
}  // namespace gw::particles
