#pragma once
// Parameters, initial state and result types of the event-driven engine (see docs/particles.md).
// Units: diameter d = mass m = gravity g = 1 unless the caller says otherwise. Axis D-1 is z,
// gravity acts along -z.
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "gw/particles/observer.hpp"
#include "gw/particles/vibration.hpp"

namespace gw::particles {

/// Kind of one boundary (lower or upper end of an axis).
enum class WallKind : std::uint8_t {
  Periodic,     // both ends of the axis must be Periodic
  Elastic,      // specular reflection
  Dissipative,  // normal velocity reversed and multiplied by the wall restitution
  Thermal,      // full thermal wall: flux-weighted normal speed, Gaussian tangential velocity
  Open,         // only the upper end of z: no lid, particles may fly arbitrarily high
};

struct WallSpec {
  WallKind kind = WallKind::Periodic;
  double restitution = 1.0;  // Dissipative walls
  double temperature = 0.0;  // Thermal walls (T0, energy units m g d)
  // Rough particles only (SystemParams::rough), Elastic and Dissipative walls: Walton model of
  // the particle-wall contact (beta_w = -1 or friction = 0: smooth wall, rotation untouched).
  double tangential_restitution = -1.0;  // beta_w in [-1, 1]
  double friction = 0.0;                 // mu_w (static and dynamic)
};

/// How much invariant checking the engine does while running (tests use Full).
enum class Validation : std::uint8_t {
  Off,
  Partners,  // after every event: the partners of the event against their neighbours
  Full,      // after every event: all pairs (via cells) and cell membership; O(N) per event
};

/// Normal restitution law of pair collisions.
enum class RestitutionModel : std::uint8_t {
  Constant,           // r (eq. 1.1)
  VelocityDependent,  // ch. 3: r(v) = 1 - (1 - r0)(v/v0)^(1/5) for v <= v0, r0 (v/v0)^(-1/4) above
};

template <int D>
struct SystemParams {
  Vec<D> lo{};  // lower corner; lo[D-1] is the floor
  Vec<D> hi{};  // upper corner; hi[D-1] ignored for an Open top
  std::array<std::array<WallSpec, 2>, D> walls{};  // [axis][0 = lower, 1 = upper]
  double gravity = 0.0;  // g along -z (axis D-1); requires walls (not periodic) in z

  // Collision law of pairs (eq. 1.1 of the thesis with the collapse guards of ch. 2, 4-6).
  double restitution = 1.0;  // constant normal restitution r
  double tc = 0.0;           // TC model: elastic if either partner collided less than tc ago
  double v_min = 0.0;        // elastic when the relative normal speed is below v_min
  double wall_v_min = 0.0;   // dissipative walls: elastic when the normal speed is below this
  RestitutionModel restitution_model = RestitutionModel::Constant;
  double r0 = 1.0;  // velocity-dependent: restitution at v = v0
  double v0 = 1.0;  // velocity-dependent: crossover speed

  // Rough particles (docs/particles.md, "Rough particles"): angular velocities and the Walton
  // three-parameter model for pairs (normal restitution as above, tangential restitution beta0,
  // Coulomb friction); wall parameters in WallSpec. Smooth runs keep no rotational state.
  bool rough = false;
  double tangential_restitution = -1.0;  // beta0 in [-1, 1]: -1 smooth, +1 perfectly rough
  double friction = 0.0;                 // static Coulomb coefficient mu (decides sticking)
  double friction_dynamic = -1.0;        // sliding impulse mu_d J_n; < 0: equal to friction
  double inertia_factor = D == 3 ? 0.4 : 0.5;  // q in I = q m (d/2)^2 (solid sphere / disk)

  // Vibrated box (docs/particles.md, "Vibrated containers"): the whole box moves vertically; the
  // floor (lower z wall, Elastic or Dissipative, restitution relative to the floor velocity) is
  // at lo[D-1] + z_w(t). The top is open, or a lid (upper z wall, Elastic or Dissipative with its
  // own restitution, relative to the lid velocity) at hi[D-1] + z_w(t) moving with the box.
  DriveSpec drive{};
  // With a drive and sample_phase >= 0, the first sample is moved to the first time >= first_sample
  // at which w t mod 2 pi = sample_phase (stroboscopic series with sample_interval = k T).
  double sample_phase = -1.0;

  double sample_interval = 0.0;  // scheduled sampling events (0 = none)
  double first_sample = 0.0;     // time of the first sampling event (>= start_time)
  double start_time = 0.0;       // time of the initial state (>= 0; the drive phase is w t)
  std::uint64_t seed = 1;        // Random123 philox key (thermal walls, initial conditions)

  // Cell grid. Cells are cubes of side just above the largest diameter laterally; in z the same
  // spacing up to grid_top, above which a last, unbounded row holds every higher particle.
  // grid_top = 0 means: twice the initial height of the highest particle plus 4 diameters.
  double grid_top = 0.0;

  // Reorder particles along a Morton curve every reorder_interval events (0 = 16 N, <0 = never).
  double reorder_interval = 0.0;

  Validation validate = Validation::Off;

  // Speed options: they change how fast the engine runs, never a trajectory (docs/particles.md,
  // "Speed"). The environment can switch either one off for a whole process (A/B measurements):
  // GW_PORTABLE_SCAN=1 forces the portable scan, GW_NO_THP=1 drops the huge-page advice.
  bool portable_scan = false;  // the portable pair scan even where the AVX-512 one can run
  bool huge_pages = true;      // hot arrays of >= 2 MiB on transparent huge pages (MADV_HUGEPAGE)

  // The TC model at the walls (docs/particles.md, "The TC model at walls"): with tc > 0, a
  // collision with a dissipative wall (or the vibrated floor or lid) is elastic if the particle's
  // previous collision, pair or wall, was less than tc ago, as the TC model treats pairs; it keeps
  // a particle squeezed between a neighbour and a dissipative wall from collapsing onto it. Off
  // by default: runs without it keep their trajectories. Placed last, in what was the tail
  // padding of the params block (its size is unchanged; older checkpoints get false).
  bool wall_tc = false;
};

/// Particle positions and velocities; diameter and mass either empty (all 1), of size 1 (all
/// equal to that value) or of size N.
template <int D>
struct InitialState {
  std::vector<Vec<D>> position;
  std::vector<Vec<D>> velocity;
  std::vector<double> diameter;
  std::vector<double> mass;
  std::vector<Spin<D>> angular_velocity;  // rough particles only: empty (all 0) or of size N
  std::size_t size() const { return position.size(); }
};

/// Counters of everything the engine did, including every numerical repair.
struct Statistics {
  std::uint64_t events = 0;           // all executed events (collisions, crossings, stale)
  std::uint64_t pair_collisions = 0;
  std::uint64_t wall_collisions = 0;
  std::uint64_t cell_crossings = 0;
  std::uint64_t stale_events = 0;     // invalidated by a partner's counter, rescheduled
  std::uint64_t samples = 0;
  std::uint64_t elastic_by_tc = 0;    // pair collisions made elastic by the TC model
  std::uint64_t elastic_by_vmin = 0;  // pair collisions made elastic by the velocity cut-off
  std::uint64_t reorders = 0;
  // Numerical repairs (all should stay 0 or tiny fractions of the events):
  std::uint64_t overlapped_pairs = 0;   // approaching pair found overlapped beyond 1e-10 d
  double max_overlap = 0.0;             // largest such overlap (in units of the contact distance)
  std::uint64_t receding_pairs = 0;     // valid pair event found non-approaching (grazing)
  std::uint64_t receding_walls = 0;     // valid wall event with the particle moving away
  std::uint64_t wall_speed_floor = 0;   // outgoing wall speed raised to avoid a stalled particle
  std::uint64_t floor_repairs = 0;      // vibrated floor (or lid): particle found beyond it, moved to contact
  double max_floor_penetration = 0.0;   // largest such penetration (d units), floor or lid
  std::uint64_t floor_root_capped = 0;  // sine search stopped by its iteration cap
  // Energy bookkeeping (kinetic energy changes at collisions, exact at each event; rotational
  // energy included for rough particles):
  double wall_energy_input = 0.0;  // sum over wall collisions of the particle's energy change
  double pair_energy_loss = 0.0;   // sum over pair collisions of the kinetic energy lost
  // Wall collisions made elastic by the TC model at walls (SystemParams::wall_tc). Last: the
  // checkpoints of format 5 stored the counters before it as a prefix of the same block.
  std::uint64_t wall_elastic_by_tc = 0;
};

/// Global pressure tensor from the collision virial, P_ab = (K_ab + W_ab) / (V t), with
/// K_ab = integral over time of sum_i m v_a v_b (exact between events, gravity included) and
/// W_ab = sum over pair collisions of r_ij,a dp_i,b. Wall impulses are not included (they are the
/// boundary's part of the virial); for a periodic box this is the full bulk pressure.
template <int D>
struct PressureTensor {
  std::array<double, D * D> kinetic{};      // K_ab / (V t)
  std::array<double, D * D> collisional{};  // W_ab / (V t)
  double volume = 0.0;
  double duration = 0.0;
  double total(int a, int b) const { return kinetic[a * D + b] + collisional[a * D + b]; }
  /// Scalar pressure tr(P)/D.
  double scalar() const {
    double s = 0;
    for (int a = 0; a < D; ++a) s += total(a, a);
    return s / D;
  }
};

/// One row of the built-in time series (recorded at every sampling event).
template <int D>
struct TimeSeriesRow {
  double time = 0.0;
  std::uint64_t events = 0, pair_collisions = 0, wall_collisions = 0;
  Vec<D> centre_of_mass{};
  double kinetic_energy = 0.0;  // translational, total
  Vec<D> kinetic_energy_dir{};  // sum m v_a^2 / 2 per direction
  Vec<D> momentum{};
  bool rough = false;             // rough particles: rotational_energy is meaningful
  double rotational_energy = 0.0; // sum I |w|^2 / 2 (rough particles)
};

}  // namespace gw::particles
