#pragma once
// The event-driven engine behind gw::particles::Simulation (simulation.hpp, the public face that
// forwards to it): its memory layout and hot loop live here, in src/, so that a change of layout
// recompiles only this library. Semantics of the public calls: simulation.hpp.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "gw/particles/collision_law.hpp"
#include "gw/particles/event_queue.hpp"
#include "gw/particles/observer.hpp"
#include "gw/particles/params.hpp"
#include "gw/particles/vibration.hpp"
#include "boundary.hpp"
#include "cell_grid.hpp"
#include "pair_scan.hpp"
#include "records.hpp"

namespace gw {
class Progress;
}

namespace gw::particles {

template <int D>
class Engine {
 public:
  Engine(const SystemParams<D>& params, const InitialState<D>& initial);
  /// Continues a run from a checkpoint written by save_checkpoint (observers are not saved).
  explicit Engine(const std::filesystem::path& checkpoint);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  void add_observer(Observer<D>* observer);
  void set_progress(gw::Progress* progress) { progress_ = progress; }
  /// Replace the pair collision law (default: SmoothPairLaw from the params).
  void set_pair_law(std::unique_ptr<PairLaw<D>> law);

  /// Executes all events up to time t (sampling events included), then sets time() = t.
  /// Returns early (interrupted() == true) if gw::interrupted() becomes true.
  void run_until(double t);
  /// Executes the next n events (collisions, crossings and stale events all count).
  void run_for_events(std::uint64_t n);
  bool interrupted() const { return interrupted_; }

  /// Absolute simulated time.
  double time() const { return absolute(now_); }
  std::size_t size() const { return parts_.size(); }
  const SystemParams<D>& params() const { return params_; }
  const Statistics& stats() const { return stats_; }
  BoxView<D> box() const;
  /// Vibrated box: the floor motion (inactive without a drive) and the floor height now.
  const vibration::FloorMotion& floor_motion() const { return bounds_.motion(); }
  double floor_height() const { return params_.lo[D - 1] + bounds_.motion().position(now_); }
  /// Moving time origin: internal times are relative to origin_quanta() * time_quantum().
  std::int64_t origin_quanta() const { return origin_quanta_; }
  double time_quantum() const { return quantum_; }
  /// Closed vibrated box: the lid moves with the box, at hi_z + z_w(t) (hi_z for a fixed lid).
  bool moving_lid() const { return bounds_.moving_lid(); }
  double lid_height() const { return params_.hi[D - 1] + bounds_.motion().position(now_); }
  /// Work of the sine floor root finder so far (not checkpointed).
  const vibration::RootStats& floor_root_stats() const { return bounds_.root_stats(); }

  /// All particles predicted to time(), in the original particle order (ids 0..N-1). The spans
  /// stay valid until the next call of snapshot() or the next sampling event.
  Snapshot<D> snapshot();

  /// Pressure tensor over [pressure start, time()]; NaN entries for an open top (no volume).
  PressureTensor<D> pressure() const;
  void reset_pressure();

  /// Built-in time series, one row per sampling event.
  const std::vector<TimeSeriesRow<D>>& time_series() const { return series_; }
  TimeSeriesRow<D> measure();

  /// Throws gw::Error if any pair overlaps by more than `tolerance` (relative to the contact
  /// distance), a particle is outside its cell, or the queue is inconsistent.
  void check_state(double tolerance = 1e-9) const;

  /// Writes the full state (particles, local times, counters, cells, queue, stats) to HDF5.
  void save_checkpoint(const std::filesystem::path& path) const;

  /// Bytes of engine memory per particle (particle data, events, queue, cells; no snapshots).
  double bytes_per_particle() const;
  /// The pair scan runs eight candidates at a time in AVX-512 registers (where the CPU has them,
  /// unless params().portable_scan or GW_PORTABLE_SCAN); both scans give the same trajectories.
  bool wide_scan() const { return pair_scan_.wide(); }

 private:
  using Particle = detail::Particle<D>;
  using Event = detail::Event;
  using EventSlot = detail::EventSlot;
  using Neighbours = typename detail::CellGrid<D>::Neighbours;

  SystemParams<D> params_;
  detail::HotVector<Particle> parts_;
  detail::HotVector<EventSlot> slots_;
  detail::HotVector<double> t_last_;  // time of each particle's previous collision (TC model)
  bool track_times_ = true;           // t_last_ is kept up to date (the pair law or the walls read it)
  bool wall_tc_ = false;              // the TC model at walls is on (params_.wall_tc and tc > 0)
  std::vector<std::uint32_t> ids_;    // original index of each stored particle
  std::vector<double> diam_, mass_;   // only for polydisperse systems
  // Angular velocities of rough particles (same order as parts_), empty for smooth ones: kept
  // out of the hot Particle line; they change only at collisions (no torque in free flight).
  std::vector<Spin<D>> omega_;
  double d0_ = 1, m0_ = 1, dmax_ = 1;
  bool poly_d_ = false, poly_m_ = false;
  EventQueue queue_;

  bool open_top_ = false;
  double g_ = 0;
  detail::CellGrid<D> grid_;
  detail::PairScan<D> pair_scan_;

  std::unique_ptr<PairLaw<D>> pair_law_;
  double now_ = 0;           // relative to the time origin, as every internal time
  std::int64_t origin_quanta_ = 0;  // the time origin, in quanta
  double quantum_ = 1;       // drive period for a vibrated box, else 1
  double next_sample_ = 0;
  double pressure_t0_ = 0;
  std::array<double, D * D> kin_{}, vir_{};
  std::uint64_t next_reorder_ = 0;
  Statistics stats_;
  std::vector<TimeSeriesRow<D>> series_;
  std::vector<Observer<D>*> observers_;
  bool collision_observers_ = false;
  gw::Progress* progress_ = nullptr;
  bool interrupted_ = false;
  double progress_target_ = 0;

  // Snapshot buffers (original order), allocated at the first snapshot.
  std::vector<Vec<D>> snap_x_, snap_v_;
  std::vector<double> snap_d_, snap_m_;
  std::vector<double> snap_w_;  // rough: kSpin<D> components per particle

  // Walls, periodic ends, the vibrated floor and lid (boundary.hpp). Last, behind the members
  // every event reads.
  detail::Boundaries<D> bounds_;

  double diam(std::uint32_t i) const { return poly_d_ ? diam_[i] : d0_; }
  double mass(std::uint32_t i) const { return poly_m_ ? mass_[i] : m0_; }
  bool rough() const { return !omega_.empty(); }
  /// Moment of inertia I = q m (d/2)^2 (rough particles).
  double inertia(std::uint32_t i) const {
    const double r = diam(i) / 2;
    return params_.inertia_factor * mass(i) * r * r;
  }
  /// Rotational kinetic energy I |w|^2 / 2 of stored particle i (0 for smooth particles).
  double rotational_energy(std::uint32_t i) const;

  void setup_scan();  // the portable or the wide pair scan (params_.portable_scan, GW_PORTABLE_SCAN)
  // Held while hot arrays are allocated: their huge-page advice (params_.huge_pages, GW_NO_THP).
  detail::HugePageScope allocating() const;
  void setup_laws();
  void setup_boundaries();  // after the cells: the walls' laws, and the rows a moving wall reaches
  void setup_cells(const InitialState<D>& init);  // the grid, and every particle filed in its cell
  void predict(const Particle& p, double t, Vec<D>& x, Vec<D>& v) const;
  void advance(std::uint32_t i);
  void add_flight_flux(const Particle& p, double dt, double weight, std::array<double, D * D>& acc) const;
  // The event loop's routines are instantiated for the run's set of ends (Ends, one of the
  // detail::Ends<D, ...> types), visited once per run call, so that the boundaries' code is
  // chosen at compile time. They reach the set through bounds_ (Boundaries::set), not as an
  // argument handed down every call.
  // Full scan of the 3^D neighbour cells, or (layer_axis >= 0, after a crossing) only the new layer.
  template <class Ends>
  void schedule(std::uint32_t i, int layer_axis = -1, int layer_up = 0);
  // Prefetch policy of the event loop (engine.cpp, one section); inlined, as the loop had them.
  [[gnu::always_inline]] void prefetch_ahead(const std::array<std::uint32_t, 2>& ahead) const;
  [[gnu::always_inline]] void prefetch_ahead_partners(const std::array<std::uint32_t, 2>& ahead) const;
  [[gnu::always_inline]] void prefetch_pair(std::uint32_t i, std::uint32_t j) const;
  template <class Ends>
  void execute(std::uint32_t i);
  template <class Ends>
  void execute_pair(std::uint32_t i, std::uint32_t j);
  // A wall event of i with `wall`, one of the boundaries of Ends.
  template <class Ends, class Wall>
  void execute_wall(std::uint32_t i, const Wall& wall);
  // What a wall sees of particle i at its contact now.
  detail::WallHit<D> wall_hit(std::uint32_t i);
  // Files i in the cell of its position (after a wall moved it).
  void refile(std::uint32_t i);
  template <class Ends>
  void execute_cell(std::uint32_t i, int axis, int up);
  void sample(double t);
  /// The snapshot buffers (filled by fill_snapshot) seen as a snapshot at relative time t.
  Snapshot<D> snapshot_view(double t) const;
  long double origin() const { return static_cast<long double>(origin_quanta_) * quantum_; }
  double absolute(double t) const { return static_cast<double>(origin() + t); }
  double relative(double t) const { return static_cast<double>(static_cast<long double>(t) - origin()); }
  double next_sample_time() const;  // relative time of sample number stats_.samples
  // Moves the origin forward by whole quanta to just below now_; returns the shift.
  long double move_origin();
  void reorder();
  std::uint64_t reorder_period() const;  // events between reorderings (params_.reorder_interval)
  void check_particle(std::uint32_t i, double tolerance) const;
  void validate_after_event(std::uint32_t i, std::uint32_t j);
  // Executes events up to t_end (relative; moved with the origin) or until stop().
  template <class Stop>
  void run_loop(double& t_end, Stop stop);
  template <class Ends, class Stop>
  void run_events(double& t_end, Stop stop);
  void fill_snapshot(double t);
};

extern template class Engine<2>;
extern template class Engine<3>;

}  // namespace gw::particles
