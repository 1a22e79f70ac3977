// Event-driven engine: scheduling, event execution, cells, sampling (docs/particles.md).
#include "engine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <string>
#include <utility>

#include "gw/common/error.hpp"
#include "gw/common/progress.hpp"
#include "gw/particles/free_flight.hpp"
#include "gw/particles/initial_state.hpp"

namespace gw::particles {

namespace {

using detail::axis_name;
using detail::kNil;
using detail::kNone;
using detail::kPair;
using detail::kWallEvent;

// Relative overlap below which a contact counts as exact (round-off of the contact time).
constexpr double kOverlapRepairTol = 1e-10;
// Interrupt flag and progress line are checked every this many events.
constexpr std::uint64_t kCheckEvery = 10000;
// The time origin moves forward once the relative time reaches this: round-off stays that of
// times below it (ulp 1.4e-14), and the O(N) move is rare next to the events in between.
constexpr double kOriginSpan = 64.0;

}  // namespace

template <int D>
Engine<D>::Engine(const SystemParams<D>& params, const InitialState<D>& init)
    : params_(params) {
  const std::size_t N = init.size();
  if (N == 0) throw InputError("particles: the initial state has no particles");
  if (N >= kNil) throw InputError("particles: too many particles");
  if (init.velocity.size() != N)
    throw InputError("particles: initial velocity count " + std::to_string(init.velocity.size()) +
                     " differs from position count " + std::to_string(N));
  auto check_size = [&](const std::vector<double>& a, const char* name) {
    if (!a.empty() && a.size() != 1 && a.size() != N)
      throw InputError(std::string("particles: initial ") + name + " array must have size 0, 1 or N");
    for (double x : a)
      if (!(x > 0)) throw InputError(std::string("particles: non-positive ") + name);
  };
  require_finite(init, "initial state");
  check_size(init.diameter, "diameter");
  check_size(init.mass, "mass");
  d0_ = init.diameter.empty() ? 1.0 : init.diameter[0];
  m0_ = init.mass.empty() ? 1.0 : init.mass[0];
  poly_d_ = init.diameter.size() == N &&
            std::any_of(init.diameter.begin(), init.diameter.end(), [&](double d) { return d != d0_; });
  poly_m_ = init.mass.size() == N &&
            std::any_of(init.mass.begin(), init.mass.end(), [&](double m) { return m != m0_; });
  if (poly_d_) diam_ = init.diameter;
  if (poly_m_) mass_ = init.mass;
  dmax_ = poly_d_ ? *std::max_element(diam_.begin(), diam_.end()) : d0_;

#ifdef GW_VALIDATE
  // Validation builds check the partners of every event unless the caller asked for more.
  if (params_.validate == Validation::Off) params_.validate = Validation::Partners;
#endif
  g_ = params_.gravity;
  detail::Boundaries<D>::validate_walls(params_);
  open_top_ = detail::open_top(params_);
  if (g_ < 0) throw InputError("particles: gravity must be >= 0 (it acts along -z)");
  if (!(params_.restitution > 0 && params_.restitution <= 1))
    throw InputError("particles: restitution must lie in (0, 1]");
  if (params_.restitution_model == RestitutionModel::VelocityDependent &&
      !(params_.r0 > 0 && params_.r0 <= 1 && params_.v0 > 0 && std::isfinite(params_.v0)))
    throw InputError("particles: velocity-dependent restitution needs r0 in (0, 1] and v0 > 0");
  if (params_.rough) {
    auto check_walton = [](double beta, double mu, const std::string& what) {
      if (!(beta >= -1 && beta <= 1))
        throw InputError("particles: " + what + " tangential restitution " + std::to_string(beta) +
                         " must lie in [-1, 1]");
      if (!(mu >= 0 && std::isfinite(mu)))
        throw InputError("particles: " + what + " friction " + std::to_string(mu) + " must be >= 0");
    };
    check_walton(params_.tangential_restitution, params_.friction, "pair");
    if (params_.friction_dynamic >= 0) check_walton(params_.tangential_restitution, params_.friction_dynamic, "pair dynamic");
    for (int k = 0; k < D; ++k)
      for (int s = 0; s < 2; ++s)
        check_walton(params_.walls[k][s].tangential_restitution, params_.walls[k][s].friction,
                     "wall (" + axis_name<D>(k) + (s ? " upper)" : " lower)"));
    if (!(params_.inertia_factor > 0 && params_.inertia_factor <= 1))
      throw InputError("particles: inertia_factor q = " + std::to_string(params_.inertia_factor) +
                       " must lie in (0, 1] (I = q m (d/2)^2; 2/5 solid sphere, 1/2 disk)");
  }
  if (!init.angular_velocity.empty()) {
    if (!params_.rough) throw InputError("particles: initial angular velocities given for smooth particles");
    if (init.angular_velocity.size() != N)
      throw InputError("particles: initial angular velocity count " + std::to_string(init.angular_velocity.size()) +
                       " differs from position count " + std::to_string(N));
  }
  detail::Boundaries<D>::validate_drive(params_);

  setup_scan();
  const auto memory = allocating();
  parts_.resize(N);
  slots_.assign(N, EventSlot{Event{flight::kNever, 0, 0, kNone, 0, 0}, 0, kNil});
  t_last_.assign(N, -std::numeric_limits<double>::infinity());
  ids_.resize(N);
  if (params_.rough) {
    omega_.assign(N, Spin<D>{});
    if (!init.angular_velocity.empty()) omega_ = init.angular_velocity;
  }
  for (std::uint32_t i = 0; i < N; ++i) {
    parts_[i].x = init.position[i];
    parts_[i].v = init.velocity[i];
    parts_[i].t = 0;
    parts_[i].count = 0;
    ids_[i] = i;
  }
  setup_laws();
  setup_cells(init);
  setup_boundaries();
  if (!(params_.start_time >= 0 && std::isfinite(params_.start_time)))
    throw InputError("particles: start_time = " + std::to_string(params_.start_time) + " must be finite and >= 0");
  origin_quanta_ = static_cast<std::int64_t>(std::floor(params_.start_time / quantum_));
  now_ = relative(params_.start_time);
  for (auto& p : parts_) p.t = now_;
  pressure_t0_ = now_;
  check_state(1e-12);  // initial overlaps are user errors; check_state throws gw::Error
  if (params_.sample_interval > 0 && params_.first_sample < params_.start_time)
    throw InputError("particles: first_sample = " + std::to_string(params_.first_sample) +
                     " lies before start_time = " + std::to_string(params_.start_time));
  // Stroboscopic sampling (a vibrated box): the first sample moves to the requested drive phase.
  params_.first_sample = bounds_.phase_locked_sample(params_.first_sample, params_.sample_phase);
  next_sample_ = next_sample_time();
  next_reorder_ = reorder_period();
  queue_.reset(N);
  bounds_.visit([&](auto& ends) {
    for (std::uint32_t i = 0; i < N; ++i) schedule<std::decay_t<decltype(ends)>>(i);
  });
  queue_.retune();  // bucket width from the first real event times (reset() had all at 0)
}

template <int D>
Engine<D>::~Engine() = default;

template <int D>
void Engine<D>::setup_boundaries() {
  bounds_.build(params_, grid_, dmax_);
  // Whole drive periods: a moving wall's phase is w times the relative time, exactly.
  quantum_ = bounds_.time_quantum();
}

template <int D>
void Engine<D>::setup_scan() {
  pair_scan_.choose(params_.portable_scan || std::getenv("GW_PORTABLE_SCAN") != nullptr);
}

template <int D>
detail::HugePageScope Engine<D>::allocating() const {
  return detail::HugePageScope(detail::huge_pages_wanted(params_.huge_pages));
}

template <int D>
void Engine<D>::setup_laws() {
  const bool vdep = params_.restitution_model == RestitutionModel::VelocityDependent;
  if (params_.rough) {
    const WaltonTangential tan{params_.tangential_restitution, params_.friction,
                               params_.friction_dynamic >= 0 ? params_.friction_dynamic : params_.friction};
    if (vdep)
      pair_law_ = std::make_unique<RoughPairLaw<D>>(params_.r0, params_.v0, tan, params_.tc, params_.v_min);
    else
      pair_law_ = std::make_unique<RoughPairLaw<D>>(params_.restitution, tan, params_.tc, params_.v_min);
  } else if (vdep) {
    pair_law_ = std::make_unique<VelocityDependentPairLaw<D>>(params_.r0, params_.v0, params_.tc, params_.v_min);
  } else {
    pair_law_ = std::make_unique<SmoothPairLaw<D>>(params_.restitution, params_.tc, params_.v_min);
  }
  wall_tc_ = params_.wall_tc && params_.tc > 0;
  track_times_ = pair_law_->uses_collision_times() || wall_tc_;
}

template <int D>
void Engine<D>::set_pair_law(std::unique_ptr<PairLaw<D>> law) {
  if (!law) throw Error("particles: null pair law");
  // Times kept by the old law are stale if it kept none: the new one starts without history.
  const auto memory = allocating();
  if (law->uses_collision_times() && !track_times_) t_last_.assign(parts_.size(), -flight::kNever);
  pair_law_ = std::move(law);
  track_times_ = pair_law_->uses_collision_times() || wall_tc_;
}

template <int D>
void Engine<D>::add_observer(Observer<D>* observer) {
  observers_.push_back(observer);
  collision_observers_ = collision_observers_ || observer->wants_collisions();
}

// ---------------------------------------------------------------- cells

template <int D>
void Engine<D>::setup_cells(const InitialState<D>& init) {
  double ztop = 0;
  for (const auto& x : init.position) ztop = std::max(ztop, x[D - 1] - params_.lo[D - 1]);
  grid_.build(params_, dmax_, ztop, open_top_, detail::periodic_axes(params_));
  for (std::uint32_t i = 0; i < parts_.size(); ++i) {
    auto& x = parts_[i].x;
    const double r = diam(i) / 2;
    for (int k = 0; k < D; ++k) {
      if (grid_.periodic(k)) {
        x[k] = params_.lo[k] + std::fmod(x[k] - params_.lo[k], grid_.length(k));
        if (x[k] < params_.lo[k]) x[k] += grid_.length(k);
        if (x[k] >= params_.hi[k]) x[k] = params_.lo[k];
      } else {
        const bool above = !(k == D - 1 && open_top_) && x[k] + r > params_.hi[k];
        if (x[k] - r < params_.lo[k] || above) {
          const char* where = k == D - 1 ? (above ? "above the lid" : "below the floor") : "outside the box";
          throw InputError("particles: particle " + std::to_string(i) + " at " + axis_name<D>(k) + " = " +
                           std::to_string(x[k]) + " lies " + where + " (its surface must stay within [" +
                           std::to_string(params_.lo[k]) + ", " + std::to_string(params_.hi[k]) + "] along " +
                           axis_name<D>(k) + ")");
        }
      }
    }
    grid_.insert(parts_, slots_, i, grid_.cell_of(x));
  }
}

// ---------------------------------------------------------------- free flight

template <int D>
inline void Engine<D>::predict(const Particle& p, double t, Vec<D>& x, Vec<D>& v) const {
  const double dt = t - p.t;
  for (int k = 0; k < D; ++k) {
    x[k] = p.x[k] + p.v[k] * dt;
    v[k] = p.v[k];
  }
  if (g_ != 0) {
    x[D - 1] -= 0.5 * g_ * dt * dt;
    v[D - 1] -= g_ * dt;
  }
}

// Adds weight x the exact time integral of v_a v_b (a <= b) over a free flight of length dt
// starting from p's state (v_z is linear in time under gravity) to acc. Hot path: advance().
template <int D>
void Engine<D>::add_flight_flux(const Particle& p, double dt, double weight,
                                std::array<double, D * D>& acc) const {
  const double vz = p.v[D - 1];
  for (int a = 0; a < D; ++a)
    for (int b = a; b < D; ++b) {
      double I;
      if (b < D - 1 || g_ == 0)
        I = p.v[a] * p.v[b] * dt;
      else if (a < D - 1)
        I = p.v[a] * (vz * dt - 0.5 * g_ * dt * dt);
      else
        I = vz * vz * dt - vz * g_ * dt * dt + g_ * g_ * dt * dt * dt / 3.0;
      acc[a * D + b] += weight * I;
    }
}

template <int D>
void Engine<D>::advance(std::uint32_t i) {
  Particle& p = parts_[i];
  const double dt = now_ - p.t;
  if (dt == 0) return;
  add_flight_flux(p, dt, mass(i), kin_);
  Vec<D> x, v;
  predict(p, now_, x, v);
  p.x = x;
  p.v = v;
  p.t = now_;
}

// ---------------------------------------------------------------- scheduling

template <int D>
template <class Ends>
void Engine<D>::schedule(std::uint32_t i, int layer_axis, int layer_up) {
  Ends& ends = bounds_.template set<Ends>();
  const Particle& p = parts_[i];
  Vec<D> xi, vi;
  predict(p, now_, xi, vi);
  const std::uint32_t cell = slots_[i].cell;
  const auto c = grid_.coords(cell);
  const double ri = diam(i) / 2;

  Event ev = slots_[i].event;
  // After a crossing the old best event stays a candidate if it is still valid (the partner's
  // trajectory is unchanged); every other old neighbour was already scanned, see docs.
  const bool partial =
      layer_axis >= 0 && (ev.type != kPair || parts_[ev.partner].count == ev.partner_count);
  if (!partial) {
    ev.time = flight::kNever;
    ev.type = kNone;
    layer_axis = -1;  // full scan
  }
  double cross_t = flight::kNever;
  std::uint8_t cross = 0;

  // Cell crossings, and the walls with closed-form contact times (from an end row of cells), axis
  // by axis with the axis known at compile time (gravity and the boundary type of each end).
  auto axis = [&]<int k>() {
    const double a = (k == D - 1) ? g_ : 0.0;
    const double lo = params_.lo[k] + c[k] * grid_.side(k);
    const bool top_row = c[k] == grid_.n(k) - 1;
    if (a == 0 && (c[k] > 0 || grid_.periodic(k)) && (!top_row || grid_.periodic(k))) {
      // Free flight between two crossing faces: the face ahead is the one the velocity points
      // to. Branch-free, since the sign of v is unpredictable; the same values as time_down /
      // time_up (v = 0 gives inf or NaN, neither of which is taken).
      const bool up = vi[k] >= 0;
      const double ahead[2] = {xi[k] - lo, lo + grid_.side(k) - xi[k]};  // indexed: no jump
      const double t = now_ + std::max(ahead[up], 0.0) / std::fabs(vi[k]);
      // Arithmetic selects: GCC turns `earlier ? a : b` here into a jump, which the random
      // order of the three crossing times mispredicts.
      const int earlier = t < cross_t;
      cross = static_cast<std::uint8_t>(cross + earlier * (2 * k + up - cross));
      cross_t = std::min(cross_t, t);  // = earlier ? t : cross_t (minsd)
      return;
    }
    if (c[k] > 0 || grid_.periodic(k)) {
      const double t = now_ + flight::time_down(xi[k] - lo, vi[k], a);
      if (t < cross_t) cross_t = t, cross = static_cast<std::uint8_t>(2 * k);
    } else {
      const double t = ends.template closed_form<k, 0>(now_, xi[k], vi[k], ri, a);
      if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * k);
    }
    if (!top_row || grid_.periodic(k)) {
      const double t = now_ + flight::time_up(lo + grid_.side(k) - xi[k], vi[k], a);
      if (t < cross_t) cross_t = t, cross = static_cast<std::uint8_t>(2 * k + 1);
    } else {
      const double t = ends.template closed_form<k, 1>(now_, xi[k], vi[k], ri, a);
      if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * k + 1);
    }
  };
  [&]<int... k>(std::integer_sequence<int, k...>) {
    (axis.template operator()<k>(), ...);
  }(std::make_integer_sequence<int, D>{});

  Neighbours nb;
  grid_.gather(cell, c, layer_axis, layer_up, nb);
  pair_scan_.scan({parts_.data(), now_, g_, d0_, poly_d_ ? diam_.data() : nullptr}, i, xi, vi, nb, ev);

  // The moving walls' root searches, bounded by the earliest event so far: any later contact is
  // found again when that event reschedules this particle (walls are searched at every call).
  if constexpr (Ends::template bounded_search<0>()) {
    const double t = ends.template bounded<0>(now_, c[D - 1], xi[D - 1], vi[D - 1], ri, g_, std::min(ev.time, cross_t));
    if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * (D - 1));
  }
  if constexpr (Ends::template bounded_search<1>()) {
    const double t = ends.template bounded<1>(now_, c[D - 1], xi[D - 1], vi[D - 1], ri, g_, std::min(ev.time, cross_t));
    if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * (D - 1) + 1);
  }
  ev.cross = cross;
  ev.crossing_first = cross_t < ev.time;
  slots_[i].event = ev;
  queue_.update(i, ev.crossing_first ? cross_t : ev.time);
}

// ---------------------------------------------------------------- prefetch policy
// What the event loop requests before it needs it, all in this section (the pair scan's own
// level-by-level prefetches are in pair_scan.hpp, the list heads' in CellGrid::prefetch_heads).
// Each was measured (docs/particles.md, "Speed"); none changes a result.

// Before an event executes: the next event's particle, event slot and queue node (mostly
// missing lines), for each of the queue's guesses: one of them is right unless this event
// schedules an earlier one.
template <int D>
inline void Engine<D>::prefetch_ahead(const std::array<std::uint32_t, 2>& ahead) const {
  for (const std::uint32_t a : ahead)
    if (a != EventQueue::kNil) {
      __builtin_prefetch(&parts_[a]);
      __builtin_prefetch(&slots_[a]);
      queue_.prefetch(a);
    }
}

// After it: those lines have arrived by now, so the partner of a pair event starts loading too
// (its counter is the first thing the event reads), and the queue nodes its update unlinks.
template <int D>
inline void Engine<D>::prefetch_ahead_partners(const std::array<std::uint32_t, 2>& ahead) const {
  for (const std::uint32_t a : ahead)
    if (a != EventQueue::kNil) {
      const Event& e = slots_[a].event;
      if (e.type == kPair && !e.crossing_first) {
        __builtin_prefetch(&parts_[e.partner]);
        queue_.prefetch(e.partner);
      }
      queue_.prefetch_links(a);
    }
}

// A pair (or stale) event of i and j: the list heads of i's neighbour cells (both cases end in
// a full scan of them) and the partner's other lines (needed when it is rescheduled, after i's
// scan) load meanwhile. j's list heads follow in execute_pair, for j's scan after i's.
template <int D>
inline void Engine<D>::prefetch_pair(std::uint32_t i, std::uint32_t j) const {
  grid_.prefetch_heads(slots_[i].cell);
  __builtin_prefetch(&slots_[j]);
  if (track_times_) __builtin_prefetch(&t_last_[j]);
  queue_.prefetch(j);
}

// ---------------------------------------------------------------- execution

template <int D>
template <class Ends>
void Engine<D>::execute(std::uint32_t i) {
  const Event ev = slots_[i].event;
  ++stats_.events;
  if (ev.crossing_first) {
    execute_cell<Ends>(i, ev.cross / 2, ev.cross % 2);
  } else if (ev.type == kPair) {
    const std::uint32_t j = ev.partner;
    prefetch_pair(i, j);
    if (parts_[j].count != ev.partner_count) {
      ++stats_.stale_events;
      schedule<Ends>(i);
    } else {
      execute_pair<Ends>(i, ev.partner);
    }
  } else if (ev.type == kWallEvent) {
    bounds_.template set<Ends>().at(ev.partner, [&](const auto& wall) { execute_wall<Ends>(i, wall); });
  } else {
    throw Error("particles: internal error, particle without event");
  }
}

template <int D>
template <class Ends>
void Engine<D>::execute_pair(std::uint32_t i, std::uint32_t j) {
  grid_.prefetch_heads(slots_[j].cell);  // for j's scan, after i's
  advance(i);
  advance(j);
  Particle& pi = parts_[i];
  Particle& pj = parts_[j];
  Vec<D> r{};
  double r2 = 0, vn = 0;
  for (int k = 0; k < D; ++k) {
    double d = pi.x[k] - pj.x[k];
    if (grid_.periodic(k)) {
      if (d > 0.5 * grid_.length(k)) d -= grid_.length(k);
      if (d < -0.5 * grid_.length(k)) d += grid_.length(k);
    }
    r[k] = d;
    r2 += d * d;
  }
  const double dist = std::sqrt(r2);
  Vec<D> n{};
  for (int k = 0; k < D; ++k) {
    n[k] = r[k] / dist;
    vn += (pi.v[k] - pj.v[k]) * n[k];
  }
  if (!(vn < 0)) {
    // Recomputed from the current states the pair is not approaching (grazing round-off).
    ++stats_.receding_pairs;
    schedule<Ends>(i);
    schedule<Ends>(j);
    return;
  }
  const double sigma = poly_d_ ? (diam(i) + diam(j)) / 2 : d0_;
  const double overlap = (sigma - dist) / sigma;
  if (overlap > kOverlapRepairTol) {
    ++stats_.overlapped_pairs;
    stats_.max_overlap = std::max(stats_.max_overlap, overlap);
  }
  const Vec<D> vi0 = pi.v, vj0 = pj.v;
  const double mi = mass(i), mj = mass(j);
  PairContact<D> c;
  c.n = n;
  c.v_i = &pi.v;
  c.v_j = &pj.v;
  c.m_i = mi;
  c.m_j = mj;
  c.since_i = track_times_ ? now_ - t_last_[i] : flight::kNever;
  c.since_j = track_times_ ? now_ - t_last_[j] : flight::kNever;
  double erot_i0 = 0, erot_j0 = 0;  // rotational energies before (rough only)
  if (rough()) {
    c.w_i = &omega_[i];
    c.w_j = &omega_[j];
    c.R_i = diam(i) / 2;
    c.R_j = diam(j) / 2;
    c.I_i = inertia(i);
    c.I_j = inertia(j);
    erot_i0 = rotational_energy(i);
    erot_j0 = rotational_energy(j);
  }
  pair_law_->collide(c);
  stats_.elastic_by_tc += c.elastic_by_tc;
  stats_.elastic_by_vmin += c.elastic_by_vmin;
  Vec<D> dp{};
  for (int k = 0; k < D; ++k) dp[k] = mi * (pi.v[k] - vi0[k]);
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) vir_[a * D + b] += r[a] * dp[b];
  ++pi.count;
  ++pj.count;
  if (track_times_) t_last_[i] = t_last_[j] = now_;
  ++stats_.pair_collisions;
  {
    double ei = 0, ej = 0;
    for (int k = 0; k < D; ++k) {
      ei += pi.v[k] * pi.v[k] - vi0[k] * vi0[k];
      ej += pj.v[k] * pj.v[k] - vj0[k] * vj0[k];
    }
    stats_.pair_energy_loss -= 0.5 * (mi * ei + mj * ej);
    if (rough()) stats_.pair_energy_loss -= (rotational_energy(i) - erot_i0) + (rotational_energy(j) - erot_j0);
  }
  if (collision_observers_) {
    CollisionRecord<D> rec;
    rec.time = absolute(now_);
    rec.i = ids_[i];
    rec.j = ids_[j];
    rec.position_i = pi.x;
    rec.branch = r;
    rec.impulse = dp;
    double ei = 0, ej = 0;
    for (int k = 0; k < D; ++k) {
      ei += pi.v[k] * pi.v[k] - vi0[k] * vi0[k];
      ej += pj.v[k] * pj.v[k] - vj0[k] * vj0[k];
    }
    rec.energy_change_i = 0.5 * mi * ei;
    rec.energy_change_j = 0.5 * mj * ej;
    if (rough()) {
      rec.energy_change_i += rotational_energy(i) - erot_i0;
      rec.energy_change_j += rotational_energy(j) - erot_j0;
    }
    for (auto* o : observers_)
      if (o->wants_collisions()) o->on_collision(rec);
  }
  schedule<Ends>(i);
  schedule<Ends>(j);
  if (params_.validate != Validation::Off) validate_after_event(i, j);
}

template <int D>
detail::WallHit<D> Engine<D>::wall_hit(std::uint32_t i) {
  Particle& p = parts_[i];
  detail::WallHit<D> h{p, {}, now_, diam(i) / 2, g_, ids_[i], stats_};
  h.c.v = &p.v;
  h.c.m = mass(i);
  if (rough()) {
    h.c.w = &omega_[i];
    h.c.R = h.radius;
    h.c.I = inertia(i);
  }
  return h;
}

template <int D>
void Engine<D>::refile(std::uint32_t i) {
  const std::uint32_t cell = grid_.cell_of(parts_[i].x);
  if (cell != slots_[i].cell) {
    grid_.remove(parts_, slots_, i);
    grid_.insert(parts_, slots_, i, cell);
  }
}

// The wall executes the contact (boundary.hpp); what every wall collision shares follows here:
// counters, the energy injected by the wall, the collision record, rescheduling.
template <int D>
template <class Ends, class Wall>
void Engine<D>::execute_wall(std::uint32_t i, const Wall& wall) {
  advance(i);
  detail::WallHit<D> hit = wall_hit(i);
  const double erot0 = rotational_energy(i);  // before the law (a thermal wall redraws omega)
  if (wall_tc_) hit.c.recent = now_ - t_last_[i] < params_.tc;
  const detail::WallOutcome outcome = wall.collide(hit);
  if (outcome == detail::WallOutcome::Receding) {
    ++stats_.receding_walls;
    schedule<Ends>(i);
    return;
  }
  if (outcome == detail::WallOutcome::Moved) refile(i);
  Particle& p = parts_[i];
  const double m = hit.c.m;
  const Vec<D>& v0 = hit.v0;
  ++p.count;
  if (track_times_) t_last_[i] = now_;
  ++stats_.wall_collisions;
  stats_.wall_elastic_by_tc += hit.c.elastic_by_tc;
  double e = 0;
  for (int k = 0; k < D; ++k) e += p.v[k] * p.v[k] - v0[k] * v0[k];
  const double de_rot = rough() ? rotational_energy(i) - erot0 : 0.0;
  stats_.wall_energy_input += 0.5 * m * e + de_rot;
  if (collision_observers_) {
    CollisionRecord<D> rec;
    rec.time = absolute(now_);
    rec.i = ids_[i];
    rec.j = kWall;
    rec.position_i = p.x;
    rec.branch[hit.c.axis] = hit.c.sign * hit.radius;
    for (int k = 0; k < D; ++k) rec.impulse[k] = m * (p.v[k] - v0[k]);
    rec.energy_change_i = 0.5 * m * e + de_rot;  // energy injected by the wall in this collision
    for (auto* o : observers_)
      if (o->wants_collisions()) o->on_collision(rec);
  }
  schedule<Ends>(i);
  if (params_.validate != Validation::Off) validate_after_event(i, kNil);
}

template <int D>
template <class Ends>
void Engine<D>::execute_cell(std::uint32_t i, int axis, int up) {
  auto c = grid_.coords(slots_[i].cell);
  Particle& p = parts_[i];
  if (up) {
    if (++c[axis] == grid_.n(axis)) {
      c[axis] = 0;
      p.x[axis] -= grid_.length(axis);  // periodic wrap: shifting the reference point shifts the path
    }
  } else {
    if (c[axis] == 0) {
      c[axis] = grid_.n(axis) - 1;
      p.x[axis] += grid_.length(axis);
    } else {
      --c[axis];
    }
  }
  const std::uint32_t cell = grid_.index(c);
  grid_.remove(parts_, slots_, i);
  grid_.insert(parts_, slots_, i, cell);
  ++stats_.cell_crossings;
  schedule<Ends>(i, axis, up);
  if (params_.validate == Validation::Full) validate_after_event(i, kNil);
}

// ---------------------------------------------------------------- run control

template <int D>
template <class Stop>
void Engine<D>::run_loop(double& t_end, Stop stop) {
  bounds_.visit([&](auto& ends) { run_events<std::decay_t<decltype(ends)>>(t_end, stop); });
}

template <int D>
template <class Ends, class Stop>
void Engine<D>::run_events(double& t_end, Stop stop) {
  interrupted_ = false;
  while (true) {
    const EventQueue::Entry top = queue_.top();
    if (next_sample_ <= t_end && next_sample_ <= top.time) {
      sample(next_sample_);
      continue;
    }
    if (top.time > t_end || stop()) break;
    now_ = top.time;
    const auto ahead = queue_.likely_next();
    prefetch_ahead(ahead);
    execute<Ends>(top.id);
    prefetch_ahead_partners(ahead);
    if (stats_.events >= next_reorder_) {
      reorder();
      next_reorder_ = stats_.events + reorder_period();
    }
    if (now_ >= kOriginSpan) t_end = static_cast<double>(t_end - move_origin());
    if (stats_.events % kCheckEvery == 0) {
      if (gw::interrupted()) {
        interrupted_ = true;
        return;
      }
      if (progress_) progress_->update(time(), stats_.events);
    }
  }
}

template <int D>
void Engine<D>::run_until(double t) {
  if (!(t >= time())) throw Error("particles: run_until into the past (or NaN)");
  double t_end = relative(t);
  run_loop(t_end, [] { return false; });
  if (interrupted_) return;
  now_ = t_end;
  // time() is t afterwards (callers loop on it): the relative end can be an ulp low.
  while (time() < t) now_ = std::nextafter(now_, flight::kNever);
}

template <int D>
void Engine<D>::run_for_events(std::uint64_t n) {
  const std::uint64_t target = stats_.events + n;
  double t_end = flight::kNever;
  run_loop(t_end, [&] { return stats_.events >= target; });
}

template <int D>
long double Engine<D>::move_origin() {
  // Every time is moved in extended precision and rounded once; infinite times stay infinite.
  const double quanta = std::floor(now_ / quantum_);
  const long double shift = static_cast<long double>(quanta) * quantum_;
  auto move = [shift](double& t) { t = static_cast<double>(t - shift); };
  for (auto& p : parts_) move(p.t);
  for (auto& s : slots_) move(s.event.time);
  for (auto& t : t_last_) move(t);
  std::vector<double> times = queue_.times();
  for (auto& t : times) move(t);
  const auto memory = allocating();  // the rebuild may resize the queue's buckets
  queue_.rebuild(times);  // the order is that of the times, which moving keeps
  move(pressure_t0_);
  move(now_);
  origin_quanta_ += static_cast<std::int64_t>(quanta);
  next_sample_ = next_sample_time();
  return shift;
}

template <int D>
double Engine<D>::next_sample_time() const {
  if (!(params_.sample_interval > 0)) return flight::kNever;
  const long double t = static_cast<long double>(params_.first_sample) +
                        static_cast<long double>(stats_.samples) * params_.sample_interval;
  return static_cast<double>(t - origin());
}

// ---------------------------------------------------------------- sampling and observables

template <int D>
BoxView<D> Engine<D>::box() const {
  BoxView<D> b;
  b.lo = params_.lo;
  b.hi = params_.hi;
  if (open_top_) b.hi[D - 1] = std::numeric_limits<double>::infinity();
  b.periodic = grid_.periodic();
  b.floor_z = floor_height();
  b.gravity = g_;
  return b;
}

template <int D>
void Engine<D>::fill_snapshot(double t) {
  const std::size_t N = parts_.size();
  if (snap_x_.size() != N) {
    snap_x_.resize(N);
    snap_v_.resize(N);
    snap_d_.resize(N);
    snap_m_.resize(N);
  }
  if (rough()) snap_w_.resize(N * kSpin<D>);
  for (std::uint32_t i = 0; i < N; ++i) {
    Vec<D> x, v;
    predict(parts_[i], t, x, v);
    for (int k = 0; k < D; ++k)  // report periodic coordinates inside the box
      if (grid_.periodic(k)) {
        if (x[k] >= params_.hi[k]) x[k] -= grid_.length(k);
        if (x[k] < params_.lo[k]) x[k] += grid_.length(k);
      }
    const std::uint32_t id = ids_[i];
    snap_x_[id] = x;
    snap_v_[id] = v;
    snap_d_[id] = diam(i);
    snap_m_[id] = mass(i);
    if (rough())
      for (int a = 0; a < kSpin<D>; ++a) snap_w_[id * kSpin<D> + a] = omega_[i][a];
  }
}

template <int D>
Snapshot<D> Engine<D>::snapshot() {
  fill_snapshot(now_);
  return snapshot_view(now_);
}

template <int D>
Snapshot<D> Engine<D>::snapshot_view(double t) const {
  Snapshot<D> s;
  s.time = absolute(t);
  s.events = stats_.events;
  s.box = box();
  s.position = snap_x_;
  s.velocity = snap_v_;
  s.diameter = snap_d_;
  s.mass = snap_m_;
  s.angular_velocity = snap_w_;
  s.drive_phase = bounds_.motion().phase(t);
  return s;
}

template <int D>
TimeSeriesRow<D> Engine<D>::measure() {
  fill_snapshot(now_);
  TimeSeriesRow<D> row;
  row.time = time();
  row.events = stats_.events;
  row.pair_collisions = stats_.pair_collisions;
  row.wall_collisions = stats_.wall_collisions;
  double M = 0;
  for (std::size_t i = 0; i < snap_x_.size(); ++i) {
    const double m = snap_m_[i];
    M += m;
    for (int k = 0; k < D; ++k) {
      row.centre_of_mass[k] += m * snap_x_[i][k];
      row.momentum[k] += m * snap_v_[i][k];
      row.kinetic_energy_dir[k] += 0.5 * m * snap_v_[i][k] * snap_v_[i][k];
    }
  }
  for (int k = 0; k < D; ++k) {
    row.centre_of_mass[k] /= M;
    row.kinetic_energy += row.kinetic_energy_dir[k];
  }
  row.rough = rough();
  for (std::uint32_t i = 0; i < omega_.size(); ++i) row.rotational_energy += rotational_energy(i);
  return row;
}

template <int D>
void Engine<D>::sample(double t) {
  now_ = t;  // harmless: events are only computed while executing events
  series_.push_back(measure());  // measure() fills the snapshot buffers at t
  ++stats_.samples;
  if (!observers_.empty()) {
    const Snapshot<D> s = snapshot_view(t);
    for (auto* o : observers_) o->on_sample(s);
  }
  next_sample_ = next_sample_time();
}

template <int D>
PressureTensor<D> Engine<D>::pressure() const {
  PressureTensor<D> P;
  std::array<double, D * D> kin = kin_;
  for (std::uint32_t i = 0; i < parts_.size(); ++i)  // pending flights up to now
    add_flight_flux(parts_[i], now_ - parts_[i].t, mass(i), kin);
  double V = 1;
  for (int k = 0; k < D; ++k) V *= grid_.length(k);
  if (open_top_) V = std::numeric_limits<double>::quiet_NaN();
  P.volume = V;
  P.duration = now_ - pressure_t0_;
  const double norm = 1.0 / (V * P.duration);
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) {
      P.kinetic[a * D + b] = kin[std::min(a, b) * D + std::max(a, b)] * norm;
      P.collisional[a * D + b] = vir_[a * D + b] * norm;
    }
  return P;
}

template <int D>
void Engine<D>::reset_pressure() {
  // Subtract the flights from each particle's local time up to now, so that the integrals
  // accumulated by later advances start exactly at now.
  kin_.fill(0);
  vir_.fill(0);
  for (std::uint32_t i = 0; i < parts_.size(); ++i)
    add_flight_flux(parts_[i], now_ - parts_[i].t, -mass(i), kin_);
  pressure_t0_ = now_;
}

// ---------------------------------------------------------------- locality

template <int D>
std::uint64_t Engine<D>::reorder_period() const {
  // Default 16 N: a reordering costs ~270 instructions and ~12 cache misses per particle, and in
  // 16 N events (~9 collisions per particle) the gas hardly loses locality: cachegrind at
  // N = 1e5 counted 6 % fewer L2 misses and 1 % fewer instructions per event than with 4 N.
  if (params_.reorder_interval < 0) return ~0ull;
  if (params_.reorder_interval == 0) return 16 * static_cast<std::uint64_t>(parts_.size());
  return static_cast<std::uint64_t>(params_.reorder_interval);
}

template <int D>
void Engine<D>::reorder() {
  // New order: the cells along the Morton curve, the particles of each cell together, so that a
  // pair scan reads few distinct memory regions. O(N + cells) once the curve exists.
  const std::size_t N = parts_.size();
  std::vector<std::uint32_t> order;  // new index -> old index
  order.reserve(N);
  auto& head = grid_.head();
  for (const std::uint32_t cell : grid_.morton_order())
    for (std::uint32_t j = head[cell]; j != kNil; j = parts_[j].next) order.push_back(j);
  std::vector<std::uint32_t> inv(N);  // old index -> new index
  for (std::uint32_t n = 0; n < N; ++n) inv[order[n]] = n;
  auto permute = [&](auto& arr) {
    auto tmp = arr;
    for (std::uint32_t n = 0; n < N; ++n) arr[n] = tmp[order[n]];
  };
  std::vector<double> times(N);  // queued time of each particle, new order
  for (std::uint32_t n = 0; n < N; ++n) times[n] = queue_.time_of(order[n]);
  permute(parts_);
  permute(slots_);
  permute(t_last_);
  permute(ids_);
  if (poly_d_) permute(diam_);
  if (poly_m_) permute(mass_);
  if (rough()) permute(omega_);
  for (auto& e : slots_)
    if (e.event.type == kPair) e.event.partner = inv[e.event.partner];
  // Ties in the queue are broken by index, which just changed: rebuild it (O(N)).
  const auto memory = allocating();
  queue_.rebuild(times);
  std::fill(head.begin(), head.end(), kNil);
  for (std::uint32_t n = static_cast<std::uint32_t>(N); n-- > 0;) grid_.insert(parts_, slots_, n, slots_[n].cell);
  ++stats_.reorders;
}

// ---------------------------------------------------------------- validation

template <int D>
void Engine<D>::check_particle(std::uint32_t i, double tol) const {
  Vec<D> xi, vi;
  predict(parts_[i], now_, xi, vi);
  // Overlaps first, scanning the neighbours of the cell the particle is actually in: a particle
  // moved onto another one (a damaged checkpoint) is reported as the overlap it is, not as
  // being outside the cell it was filed under.
  const auto c_here = grid_.coords(grid_.cell_of(xi));
  std::array<int, D> o{};
  for (int k = 0; k < D; ++k) o[k] = -1;
  while (true) {
    std::array<long, D> q{};
    bool ok = true;
    for (int k = 0; k < D; ++k) {
      q[k] = static_cast<long>(c_here[k]) + o[k];
      if (q[k] < 0 || q[k] >= static_cast<long>(grid_.n(k))) {
        if (!grid_.periodic(k)) ok = false;
        q[k] = (q[k] + grid_.n(k)) % grid_.n(k);
      }
    }
    if (ok) {
      std::uint32_t cell = 0, stride = 1;
      for (int k = 0; k < D; ++k) {
        cell += static_cast<std::uint32_t>(q[k]) * stride;
        stride *= grid_.n(k);
      }
      for (std::uint32_t j = grid_.head()[cell]; j != kNil; j = parts_[j].next) {
        if (j == i) continue;
        Vec<D> xj, vj;
        predict(parts_[j], now_, xj, vj);
        double r2 = 0;
        for (int k = 0; k < D; ++k) {
          double d = xi[k] - xj[k];
          if (grid_.periodic(k)) d -= grid_.length(k) * std::round(d / grid_.length(k));
          r2 += d * d;
        }
        const double sigma = (diam(i) + diam(j)) / 2;
        if (std::sqrt(r2) < sigma * (1 - tol))
          throw Error("particles: overlap of particles " + std::to_string(ids_[i]) + " and " +
                      std::to_string(ids_[j]) + " by " + std::to_string(1 - std::sqrt(r2) / sigma) +
                      " at t = " + std::to_string(time()));
      }
    }
    int k = 0;
    while (k < D && ++o[k] > 1) o[k++] = -1;
    if (k == D) break;
  }
  const auto c = grid_.coords(slots_[i].cell);
  for (int k = 0; k < D; ++k) {
    const double lo = params_.lo[k] + c[k] * grid_.side(k);
    const bool unbounded = k == D - 1 && open_top_ && c[k] == grid_.n(k) - 1;
    // A moving end of z moves beyond the grid's end row (which is unbounded on that side).
    const bool below_ok = k == D - 1 && c[k] == 0 && bounds_.moving(0);
    const bool above_ok = k == D - 1 && c[k] == grid_.n(k) - 1 && bounds_.moving(1);
    const double slack = 1e-9 * grid_.side(k);
    if ((xi[k] < lo - slack && !below_ok) || (!unbounded && !above_ok && xi[k] > lo + grid_.side(k) + slack))
      throw Error("particles: particle " + std::to_string(ids_[i]) + " outside its cell along " +
                  axis_name<D>(k) + " at t = " + std::to_string(time()));
  }
  bounds_.check(ids_[i], xi, vi, diam(i), now_, tol, time());
}

template <int D>
void Engine<D>::check_state(double tolerance) const {
  std::vector<std::uint32_t> seen(parts_.size(), 0);
  for (std::uint32_t cell = 0; cell < grid_.size(); ++cell)
    for (std::uint32_t j = grid_.head()[cell]; j != kNil; j = parts_[j].next) {
      if (slots_[j].cell != cell) throw Error("particles: cell list inconsistent");
      ++seen[j];
    }
  for (auto s : seen)
    if (s != 1) throw Error("particles: particle missing from the cell lists");
  for (std::uint32_t i = 0; i < parts_.size(); ++i) check_particle(i, tolerance);
  if (queue_.size() == parts_.size() && !queue_.check())
    throw Error("particles: event queue inconsistent");
}

template <int D>
void Engine<D>::validate_after_event(std::uint32_t i, std::uint32_t j) {
  if (params_.validate == Validation::Full) {
    check_state();
    return;
  }
  check_particle(i, 1e-9);
  if (j != kNil) check_particle(j, 1e-9);
}

template <int D>
double Engine<D>::bytes_per_particle() const {
  const double N = static_cast<double>(parts_.size());
  double b = sizeof(Particle) + sizeof(EventSlot) + sizeof(double) /*t_last*/ + 4 /*ids*/ +
             static_cast<double>(queue_.bytes()) / N;
  if (poly_d_) b += 8;
  if (poly_m_) b += 8;
  if (rough()) b += sizeof(Spin<D>);
  b += static_cast<double>(grid_.size() + grid_.morton_order_size()) * 4.0 / N;
  return b;
}

template <int D>
double Engine<D>::rotational_energy(std::uint32_t i) const {
  if (!rough()) return 0.0;
  double w2 = 0;
  for (int a = 0; a < kSpin<D>; ++a) w2 += omega_[i][a] * omega_[i][a];
  return 0.5 * inertia(i) * w2;
}

template class Engine<2>;
template class Engine<3>;

}  // namespace gw::particles
