#pragma once
// The run loop shared by the comparison pipeline and the vibrated-box study members (internal to
// gw_compare): the engine runs in chunks so that Ctrl-C, stop_at and periodic checkpoints are
// handled between chunks. Chunking does not change the trajectory, so a resumed run continues
// bit for bit.
#include <algorithm>
#include <chrono>

namespace gw::compare::detail {

/// Runs `sim` (a particles::Simulation<D>) to t_end (particle units) in chunks of about 0.25 s wall
/// time each, the first one a sample interval long. After a chunk:
///   - `stop(why)` if the engine was interrupted (Ctrl-C) or the time reached `stop_at` (the run
///     stops exactly there); it saves the state and throws, it must not return;
///   - `save()` if `checkpoint_interval` > 0 and at least that many wall seconds passed since the
///     last save (or the start).
template <class Simulation, class Stop, class Save>
void run_in_chunks(Simulation& sim, double t_end, double stop_at, double checkpoint_interval, Stop&& stop,
                   Save&& save) {
  using clock = std::chrono::steady_clock;
  auto last_save = clock::now();
  double chunk = sim.params().sample_interval > 0 ? sim.params().sample_interval : 1.0;
  while (sim.time() < t_end) {
    double target = std::min(t_end, sim.time() + chunk);
    const bool stopping = sim.time() < stop_at && stop_at <= target;
    if (stopping) target = stop_at;
    const auto t0 = clock::now();
    const double sim0 = sim.time();
    sim.run_until(target);
    if (sim.interrupted()) stop("interrupted");
    if (stopping) stop("interrupted (stop_at reached)");
    const auto now = clock::now();
    if (checkpoint_interval > 0 && std::chrono::duration<double>(now - last_save).count() >= checkpoint_interval) {
      save();
      last_save = clock::now();
    }
    const double spent = std::max(std::chrono::duration<double>(now - t0).count(), 1e-6);
    if (target > sim0) chunk = std::clamp(0.25 / spent * (target - sim0), 0.5 * chunk, 4.0 * chunk);
  }
}

}  // namespace gw::compare::detail
