#pragma once
// Fixed-duration runs of the dynamic solver (dynamic.hpp): the same semi-discrete Lagrangian
// system, integrated for a given simulated time with the state reported at output times, whether
// or not it is steady at the end. solve_dynamic (integrate until steady) is unchanged beside it.
//
//   gw::continuum::DynamicRun run(params);                 // params.initial: steady, uniform, file...
//   run.advance(100.0, {10, 20, ..., 100}, [](const gw::continuum::DynamicFrame& f) { ... });
//
// A run can be stopped between steps (keep_going) and continued from its DynamicState in another
// process: CVODE is then restarted from the saved unknowns with CVodeReInit (order 1, a new initial
// step), because its BDF history is not saved. A continued run therefore agrees with an
// uninterrupted one to the integration tolerances, not bit for bit, unless it was saved where the
// uninterrupted run restarts CVODE itself: at the kinks of a bi-parabolic floor's velocity
// (at_restart()), where it continues bit for bit.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gw/continuum/dynamic.hpp"

namespace gw::continuum {

/// The state at one output time.
struct DynamicFrame {
  /// t, centre of mass, energies, the budget integrals since t = 0, R, max Mach; step = CVODE
  /// steps taken so far.
  DynamicSample sample;
  double wall_heat_flux = 0.0;  // instantaneous heat flux into the bed at the wall
  double dissipation = 0.0;     // instantaneous total dissipation, sum over cells of I h
  /// Moving floor: its velocity, the force of particle-floor collisions on the gas (floor.hpp; with
  /// the instant heat it is F(V(t)), reported, not fed back), the gas temperature at the floor.
  double floor_velocity = 0.0;
  double floor_force = 0.0;
  double wall_temperature = 0.0;
  DynamicSolution profile;      // native cells and faces at t (stats: the run's so far)
};
using FrameObserver = std::function<void(const DynamicFrame&)>;
/// Called after every accepted step with the time and the step count; false stops the run there.
using KeepGoing = std::function<bool(double t, std::int64_t steps)>;

/// All a checkpoint needs to continue a run: the CVODE unknowns (3 per cell, then the integrals of
/// the wall heat input and of the dissipation) at time t, and the number of steps taken.
struct DynamicState {
  double t = 0.0;
  std::int64_t steps = 0;
  std::vector<double> y;
};

class DynamicRun {
 public:
  /// Starts at t = 0 from params.initial. Throws gw::InputError for invalid parameters or an
  /// unusable initial profile (as solve_dynamic does).
  explicit DynamicRun(const DynamicParams& params);
  /// Continues a saved state of a run with the same parameters (CVodeReInit, see above). Throws
  /// gw::InputError when the state does not fit the parameters (size, non-finite values).
  DynamicRun(const DynamicParams& params, const DynamicState& state);
  ~DynamicRun();
  DynamicRun(const DynamicRun&) = delete;
  DynamicRun& operator=(const DynamicRun&) = delete;

  const DynamicParams& params() const;
  double time() const;
  std::int64_t steps() const;
  /// True when CVODE was (re)started at time(): at the start, on continuing a saved state, and on a
  /// kink of the floor's velocity (the moving floor with the bi-parabolic drive: advance() stops on
  /// every kink and restarts there). A state saved then continues exactly as this run does.
  bool at_restart() const;
  /// True for the runs advance() restarts on kinks (at_restart() comes every half period).
  bool restarts_at_kinks() const;
  /// The state at time() (an accepted step, or the start).
  DynamicState state() const;
  /// The frame at time().
  DynamicFrame frame();
  /// The right-hand side dy/dt of the semi-discrete system at (state.t, state.y), the two budget
  /// integrals last (for linear analyses: a difference-quotient Jacobian about a steady state).
  /// Throws gw::InputError for a state of the wrong size and gw::Error for one the closure cannot
  /// evaluate.
  std::vector<double> derivative(const DynamicState& state);
  /// CVODE counters of this process's integration, the steps counted over the whole run.
  DynamicStats stats() const;

  /// Integrates to t_end (steps stop exactly there), calling on_output for every output time in
  /// (time(), t_end] (output_times must be sorted; gw::InputError otherwise), in increasing order, with the state interpolated by CVODE at that time, and
  /// keep_going after every accepted step (after the outputs that step passed). Returns true at
  /// t_end, false when keep_going stopped it (time() is then the last accepted step). Throws
  /// gw::Error, naming the parameters, the time and the CVODE flag, on a CVODE failure or when
  /// params.max_steps (counted over the whole run) is exceeded.
  bool advance(double t_end, const std::vector<double>& output_times, const FrameObserver& on_output,
               const KeepGoing& keep_going = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Refuses (gw::InputError naming the file and what is wrong) an initial file that cannot be read
/// as a field file, is a 2D map, or lacks number_density or temperature. DynamicRun calls it for
/// InitialProfile::file before the file's mass is checked against the filling (1%).
void check_initial_file(const std::string& path);

}  // namespace gw::continuum
