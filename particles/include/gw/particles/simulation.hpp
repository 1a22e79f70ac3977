#pragma once
// Event-driven hard disks (D = 2) and hard spheres (D = 3) under gravity (docs/particles.md).
//
//   SystemParams<3> p = ...;                       // box, walls, gravity, collision law, seed
//   Simulation<3> sim(p, perturbed_lattice(p, N, packing, T));
//   sim.add_observer(&my_observer);                // sampling + collision callbacks
//   sim.run_until(100.0);
//   auto P = sim.pressure(); auto s = sim.stats();
//
// Particles carry their own time t_i (only the partners of an event are advanced); every particle
// has one scheduled next event (pair collision, wall collision or cell crossing) in a calendar
// queue (event_queue.hpp), invalidated lazily by per-particle collision counters. The engine
// itself, its memory layout and its event loop, is private to the library (src/engine.hpp).
//
// All internal times (particles, events, queue, sampling) are relative to a moving origin, a
// whole number of time quanta (drive periods for a vibrated box) after t = 0, which moves forward
// every kOriginSpan time units; time() and every time handed out are absolute. So round-off stays
// that of times below kOriginSpan however long the run, and the drive phase is exact.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "gw/particles/collision_law.hpp"
#include "gw/particles/observer.hpp"
#include "gw/particles/params.hpp"
#include "gw/particles/vibration.hpp"

namespace gw {
class Progress;
}

namespace gw::particles {

template <int D>
class Engine;

template <int D>
class Simulation {
 public:
  Simulation(const SystemParams<D>& params, const InitialState<D>& initial);
  /// Continues a run from a checkpoint written by save_checkpoint (observers are not saved).
  explicit Simulation(const std::filesystem::path& checkpoint);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void add_observer(Observer<D>* observer);
  void set_progress(gw::Progress* progress);
  /// Replace the pair collision law (default: SmoothPairLaw from the params).
  void set_pair_law(std::unique_ptr<PairLaw<D>> law);

  /// Executes all events up to time t (sampling events included), then sets time() = t.
  /// Returns early (interrupted() == true) if gw::interrupted() becomes true.
  void run_until(double t);
  /// Executes the next n events (collisions, crossings and stale events all count).
  void run_for_events(std::uint64_t n);
  bool interrupted() const;

  /// Absolute simulated time.
  double time() const;
  std::size_t size() const;
  const SystemParams<D>& params() const;
  const Statistics& stats() const;
  BoxView<D> box() const;
  /// Vibrated box: the floor motion (inactive without a drive) and the floor height now.
  const vibration::FloorMotion& floor_motion() const;
  double floor_height() const;
  /// Moving time origin: internal times are relative to origin_quanta() * time_quantum().
  std::int64_t origin_quanta() const;
  double time_quantum() const;
  /// Closed vibrated box: the lid moves with the box, at hi_z + z_w(t) (hi_z for a fixed lid).
  bool moving_lid() const;
  double lid_height() const;
  /// Work of the sine floor root finder so far (not checkpointed).
  const vibration::RootStats& floor_root_stats() const;

  /// All particles predicted to time(), in the original particle order (ids 0..N-1). The spans
  /// stay valid until the next call of snapshot() or the next sampling event.
  Snapshot<D> snapshot();

  /// Pressure tensor over [pressure start, time()]; NaN entries for an open top (no volume).
  PressureTensor<D> pressure() const;
  void reset_pressure();

  /// Built-in time series, one row per sampling event.
  const std::vector<TimeSeriesRow<D>>& time_series() const;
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
  bool wide_scan() const;

 private:
  // The engine (particles/src/engine.hpp): every call forwards to it once, the event loop runs
  // entirely inside it.
  std::unique_ptr<Engine<D>> engine_;
};

extern template class Simulation<2>;
extern template class Simulation<3>;

}  // namespace gw::particles
