#pragma once
// The narrow interface between the event-driven engine and everything that watches it
// (coarse-graining, time series, trajectory output). Observers never change the dynamics:
// they receive const views, and the engine's event sequence is identical with or without them.
#include <array>
#include <cstdint>
#include <limits>
#include <span>

namespace gw::particles {

template <int D>
using Vec = std::array<double, D>;

/// Number of angular-velocity components of a rough particle: 3 for spheres, 1 for disks (the
/// component normal to the plane, right-handed with respect to the axes (0, 1)).
template <int D>
inline constexpr int kSpin = D == 3 ? 3 : 1;
template <int D>
using Spin = std::array<double, kSpin<D>>;

/// Partner index used for collisions with a wall (j in CollisionRecord).
inline constexpr std::uint32_t kWall = std::numeric_limits<std::uint32_t>::max();

/// Geometry an observer needs to interpret positions. Axis D-1 is vertical (z, against gravity).
template <int D>
struct BoxView {
  Vec<D> lo{};                 // lower corner (z: floor position at rest)
  Vec<D> hi{};                 // upper corner; hi[D-1] = +infinity for an open top
  std::array<bool, D> periodic{};
  double floor_z = 0.0;        // current floor height (differs from lo[D-1] for a vibrated box)
  double gravity = 1.0;        // g, acting along -z
};

/// Synchronised state of all particles at one sampling time (all particles advanced to `time`).
template <int D>
struct Snapshot {
  double time = 0.0;
  std::uint64_t events = 0;                  // events executed so far
  BoxView<D> box;
  std::span<const Vec<D>> position;
  std::span<const Vec<D>> velocity;
  std::span<const double> diameter;
  std::span<const double> mass;
  // Angular velocities for rough particles (3 components in 3D, 1 in 2D); empty when smooth.
  std::span<const double> angular_velocity;
  double drive_phase = 0.0;                  // phase of the drive in [0, 2 pi) (0 without vibration)
};

/// One executed collision. For a wall collision j == kWall and the `_j` fields are zero.
template <int D>
struct CollisionRecord {
  double time = 0.0;
  std::uint32_t i = 0, j = kWall;
  Vec<D> position_i{};   // centre of i at contact
  Vec<D> branch{};       // r_i - r_j at contact (minimum image); for a wall: from contact point to r_i
  Vec<D> impulse{};      // momentum change of i (j receives -impulse)
  double energy_change_i = 0.0;  // kinetic (translational + rotational) energy change of i
  double energy_change_j = 0.0;  // same for j
};

template <int D>
class Observer {
 public:
  virtual ~Observer() = default;
  /// Called at every scheduled sampling time with the synchronised state.
  virtual void on_sample(const Snapshot<D>& /*state*/) {}
  /// Called after every executed collision (pair or wall).
  virtual void on_collision(const CollisionRecord<D>& /*c*/) {}
  /// Whether on_collision is wanted (lets the engine skip building records when nobody listens).
  virtual bool wants_collisions() const { return false; }
};

}  // namespace gw::particles
