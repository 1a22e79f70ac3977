// Event-driven engine: scheduling, event execution, cells, sampling (docs/particles.md).
#include "engine.hpp"

#include <Random123/philox.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <string>
#include <type_traits>

#include "gw/common/error.hpp"
#include "gw/common/progress.hpp"
#include "gw/particles/free_flight.hpp"
#include "gw/particles/initial_state.hpp"
#include "wide_scan.hpp"

namespace gw::particles {

namespace {

constexpr std::uint32_t kNil = 0xffffffffu;
// Tag in the philox counter that separates the thermal-wall stream from other streams.
constexpr std::uint64_t kWallStream = 0x57414c4cull;
// Relative overlap below which a contact counts as exact (round-off of the contact time).
constexpr double kOverlapRepairTol = 1e-10;
// Interrupt flag and progress line are checked every this many events.
constexpr std::uint64_t kCheckEvery = 10000;
// Penetration of a vibrated floor (in d) beyond which a floor collision counts as a repair.
constexpr double kFloorRepairTol = 1e-9;
// The time origin moves forward once the relative time reaches this: round-off stays that of
// times below it (ulp 1.4e-14), and the O(N) move is rare next to the events in between.
constexpr double kOriginSpan = 64.0;

// The vertical (gravity) axis is z in 2D as in 3D, as everywhere else in the workbench.
template <int D>
std::string axis_name(int k) { return k == D - 1 ? "z" : std::string(1, "xy"[k]); }

// The cell of each entry of a pair scan's first level: entry k (nb.head[k]) is in cell k of nb;
// the entries past `cells` are padding.
template <class T, std::size_t N>
constexpr std::array<T, N> first_level_cells(int cells) {
  std::array<T, N> a{};
  for (int k = 0; k < cells; ++k) a[static_cast<std::size_t>(k)] = static_cast<T>(k);
  return a;
}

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
  for (int k = 0; k < D; ++k) {
    const auto& w = params_.walls[k];
    periodic_[k] = w[0].kind == WallKind::Periodic;
    if ((w[0].kind == WallKind::Periodic) != (w[1].kind == WallKind::Periodic))
      throw InputError("particles: axis " + axis_name<D>(k) + " must be periodic at both ends or neither");
    if (w[0].kind == WallKind::Open || (w[1].kind == WallKind::Open && k != D - 1))
      throw InputError("particles: only the top (upper z) may be open");
    for (int s = 0; s < 2; ++s) {
      if (w[s].kind == WallKind::Dissipative && !(w[s].restitution >= 0 && w[s].restitution <= 1))
        throw InputError("particles: wall restitution must lie in [0, 1]");
      if (w[s].kind == WallKind::Thermal && !(w[s].temperature > 0))
        throw InputError("particles: thermal wall temperature must be positive");
    }
  }
  open_top_ = params_.walls[D - 1][1].kind == WallKind::Open;
  if (params_.gravity > 0 && params_.walls[D - 1][0].kind == WallKind::Dissipative &&
      params_.walls[D - 1][0].restitution < 1 && !(params_.wall_v_min > 0))
    throw InputError("particles: a dissipative floor under gravity needs wall_v_min > 0 (e.g. 1e-3): "
                     "otherwise a particle coming to rest on it bounces infinitely often (inelastic collapse)");
  if (g_ != 0 && periodic_[D - 1]) throw InputError("particles: gravity needs walls in z, not periodic");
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
  if (params_.drive.shape != DriveShape::None) {
    const WallKind f = params_.walls[D - 1][0].kind;
    if (f != WallKind::Elastic && f != WallKind::Dissipative)
      throw InputError("particles: the floor of a vibrated box must be elastic or dissipative");
    const WallKind l = params_.walls[D - 1][1].kind;
    if (!open_top_ && l != WallKind::Elastic && l != WallKind::Dissipative)
      throw InputError("particles: the lid of a vibrated box must be open, elastic or dissipative");
  }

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
  setup_stencils();
  setup_drive();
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
  if (floor_.active() && params_.sample_phase >= 0) {
    // Stroboscopic sampling: move the first sample to the requested drive phase.
    if (!(params_.sample_phase < vibration::kTwoPi))
      throw InputError("particles: sample_phase must lie in [0, 2 pi)");
    const double w = floor_.frequency();
    const double n = std::ceil((w * params_.first_sample - params_.sample_phase) / vibration::kTwoPi);
    params_.first_sample = (vibration::kTwoPi * n + params_.sample_phase) / w;
  }
  next_sample_ = next_sample_time();
  next_reorder_ = reorder_period();
  queue_.reset(N);
  for (std::uint32_t i = 0; i < N; ++i) schedule(i);
  queue_.retune();  // bucket width from the first real event times (reset() had all at 0)
}

template <int D>
Engine<D>::~Engine() = default;

template <int D>
void Engine<D>::setup_drive() {
  floor_ = vibration::FloorMotion(params_.drive.shape, params_.drive.amplitude, params_.drive.frequency);
  // Whole drive periods: the floor's phase is w times the relative time, exactly.
  quantum_ = floor_.active() ? floor_.period() : 1.0;
  floor_rows_ = 1;
  moving_lid_ = floor_.active() && !open_top_;
  if (floor_.active()) {
    // A particle centre can reach the floor (at most A above its rest level) only from the rows
    // whose lower face lies below A + d_max / 2; the lid (at least A below its rest level) only
    // from as many rows at the top. The grid stays fixed in the lab frame: the bottom row is
    // unbounded below, the top row (of a closed box) unbounded above.
    const double rows = std::ceil((floor_.amplitude() + dmax_ / 2) / h_[D - 1]);
    floor_rows_ = static_cast<std::uint32_t>(std::clamp(rows, 1.0, static_cast<double>(n_[D - 1])));
  }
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
  track_times_ = pair_law_->uses_collision_times();
  // A rough wall acts on rotation; beta_w = -1 or mu_w = 0 is a smooth wall (rotation untouched).
  auto reflecting = [&](const WallSpec& w, double r_w, double v_min) -> std::unique_ptr<WallLaw<D>> {
    if (params_.rough && w.tangential_restitution > -1 && w.friction > 0)
      return std::make_unique<RoughWall<D>>(r_w, WaltonTangential{w.tangential_restitution, w.friction, w.friction},
                                            v_min);
    return std::make_unique<ReflectingWall<D>>(r_w, v_min);
  };
  for (int k = 0; k < D; ++k)
    for (int s = 0; s < 2; ++s) {
      const WallSpec& w = params_.walls[k][s];
      switch (w.kind) {
        case WallKind::Elastic:
          wall_law_[k][s] = reflecting(w, 1.0, 0.0);
          break;
        case WallKind::Dissipative:
          wall_law_[k][s] = reflecting(w, w.restitution, params_.wall_v_min);
          break;
        case WallKind::Thermal:
          wall_law_[k][s] = std::make_unique<ThermalWall<D>>(w.temperature);
          break;
        default:
          wall_law_[k][s].reset();
      }
    }
}

template <int D>
void Engine<D>::set_pair_law(std::unique_ptr<PairLaw<D>> law) {
  if (!law) throw Error("particles: null pair law");
  // Times kept by the old law are stale if it kept none: the new one starts without history.
  if (law->uses_collision_times() && !track_times_) t_last_.assign(parts_.size(), -flight::kNever);
  pair_law_ = std::move(law);
  track_times_ = pair_law_->uses_collision_times();
}

template <int D>
void Engine<D>::add_observer(Observer<D>* observer) {
  observers_.push_back(observer);
  collision_observers_ = collision_observers_ || observer->wants_collisions();
}

// ---------------------------------------------------------------- cells

template <int D>
void Engine<D>::setup_cells(const InitialState<D>& init) {
  const double side = dmax_ * (1.0 + 1e-9);  // strictly larger than any contact distance
  double ztop = 0;
  for (const auto& x : init.position) ztop = std::max(ztop, x[D - 1] - params_.lo[D - 1]);
  for (int k = 0; k < D; ++k) {
    if (k == D - 1 && open_top_) {
      const double top = params_.grid_top > 0 ? params_.grid_top - params_.lo[k]
                                              : 2 * ztop + 4 * dmax_;
      const auto bounded = static_cast<std::uint32_t>(std::max(1.0, std::ceil(top / side)));
      n_[k] = bounded + 1;  // + the unbounded top row
      h_[k] = side;
      L_[k] = flight::kNever;
      continue;
    }
    L_[k] = params_.hi[k] - params_.lo[k];
    if (!(L_[k] >= dmax_))
      throw InputError("particles: box length along " + axis_name<D>(k) + " = " + std::to_string(L_[k]) +
                       " is smaller than the largest diameter");
    n_[k] = static_cast<std::uint32_t>(std::max(1.0, std::floor(L_[k] / side)));
    if (periodic_[k] && n_[k] < 3)
      throw InputError("particles: periodic axis " + axis_name<D>(k) + " needs at least 3 cells (length >= " +
                       std::to_string(3 * side) + ")");
    h_[k] = L_[k] / n_[k];
  }
  std::uint64_t ncell = 1;
  for (int k = 0; k < D; ++k) ncell *= n_[k];
  if (ncell >= kNil) throw InputError("particles: too many cells");
  head_.assign(ncell, kNil);
  for (std::uint32_t i = 0; i < parts_.size(); ++i) {
    auto& x = parts_[i].x;
    const double r = diam(i) / 2;
    for (int k = 0; k < D; ++k) {
      if (periodic_[k]) {
        x[k] = params_.lo[k] + std::fmod(x[k] - params_.lo[k], L_[k]);
        if (x[k] < params_.lo[k]) x[k] += L_[k];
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
    slots_[i].cell = cell_of(x);
    cell_insert(i, slots_[i].cell);
  }
}

template <int D>
std::uint32_t Engine<D>::cell_of(const Vec<D>& x) const {
  std::uint32_t c = 0, stride = 1;
  for (int k = 0; k < D; ++k) {
    double f = std::floor((x[k] - params_.lo[k]) / h_[k]);
    f = std::clamp(f, 0.0, static_cast<double>(n_[k] - 1));
    c += static_cast<std::uint32_t>(f) * stride;
    stride *= n_[k];
  }
  return c;
}

template <int D>
std::array<std::uint32_t, D> Engine<D>::coords(std::uint32_t cell) const {
  // Quotients by reciprocal multiplication (an integer division is ~15 cycles of latency on the
  // scheduling path); the product can be off by one near exact multiples, which the two
  // comparisons correct.
  std::array<std::uint32_t, D> c{};
  std::uint64_t rest = cell;
  for (int k = 0; k < D - 1; ++k) {
    auto q = static_cast<std::uint64_t>(static_cast<double>(rest) * inv_n_[k]);
    if (q * n_[k] > rest) --q;
    else if ((q + 1) * n_[k] <= rest) ++q;
    c[k] = static_cast<std::uint32_t>(rest - q * n_[k]);
    rest = q;
  }
  c[D - 1] = static_cast<std::uint32_t>(rest);
  return c;
}

template <int D>
void Engine<D>::setup_stencils() {
  for (int k = 0; k < D; ++k) inv_n_[k] = 1.0 / n_[k];
  // Offset of the cell at o (each component in -1..1) from the centre cell.
  auto offset = [&](const std::array<int, D>& o) {
    std::int64_t off = 0, stride = 1;
    for (int k = 0; k < D; ++k) {
      off += o[k] * stride;
      stride *= n_[k];
    }
    return off;
  };
  std::array<int, 2 * D> filled{};
  for (int m = 0; m < kStencil; ++m) {
    std::array<int, D> o{};
    for (int k = 0, r = m; k < D; ++k, r /= 3) o[k] = r % 3 - 1;
    stencil_[static_cast<std::size_t>(m)] = offset(o);
    for (int k = 0; k < D; ++k)
      if (o[k] != 0) {
        const int layer = 2 * k + (o[k] > 0);
        layer_stencil_[static_cast<std::size_t>(layer)][static_cast<std::size_t>(filled[layer]++)] = offset(o);
      }
  }
  // The scan that walks them (3D: a particle record is one 8-double line, see scan_pairs_wide).
#if GW_WIDE_SCAN
  wide_scan_ = D == 3 && detail::wide_scan_supported() && !std::getenv("GW_PORTABLE_SCAN");
#endif
}

template <int D>
void Engine<D>::cell_insert(std::uint32_t i, std::uint32_t cell) {
  const std::uint32_t h = head_[cell];
  parts_[i].next = h;
  slots_[i].cell_prev = kNil;
  if (h != kNil) slots_[h].cell_prev = i;
  head_[cell] = i;
  slots_[i].cell = cell;
}

template <int D>
void Engine<D>::cell_remove(std::uint32_t i) {
  const std::uint32_t p = slots_[i].cell_prev, n = parts_[i].next;
  if (p != kNil)
    parts_[p].next = n;
  else
    head_[slots_[i].cell] = n;
  if (n != kNil) slots_[n].cell_prev = p;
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
void Engine<D>::schedule(std::uint32_t i, int layer_axis, int layer_up) {
  const Particle& p = parts_[i];
  Vec<D> xi, vi;
  predict(p, now_, xi, vi);
  const std::uint32_t cell = slots_[i].cell;
  const auto c = coords(cell);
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

  // Cell crossings and walls.
  for (int k = 0; k < D; ++k) {
    const double a = (k == D - 1) ? g_ : 0.0;
    const double lo = params_.lo[k] + c[k] * h_[k];
    const bool top_row = c[k] == n_[k] - 1;
    if (a == 0 && (c[k] > 0 || periodic_[k]) && (!top_row || periodic_[k])) {
      // Free flight between two crossing faces: the face ahead is the one the velocity points
      // to. Branch-free, since the sign of v is unpredictable; the same values as time_down /
      // time_up (v = 0 gives inf or NaN, neither of which is taken).
      const bool up = vi[k] >= 0;
      const double ahead[2] = {xi[k] - lo, lo + h_[k] - xi[k]};  // indexed: no jump
      const double t = now_ + std::max(ahead[up], 0.0) / std::fabs(vi[k]);
      // Arithmetic selects: GCC turns `earlier ? a : b` here into a jump, which the random
      // order of the three crossing times mispredicts.
      const int earlier = t < cross_t;
      cross = static_cast<std::uint8_t>(cross + earlier * (2 * k + up - cross));
      cross_t = std::min(cross_t, t);  // = earlier ? t : cross_t (minsd)
      continue;
    }
    if (c[k] > 0 || periodic_[k]) {
      const double t = now_ + flight::time_down(xi[k] - lo, vi[k], a);
      if (t < cross_t) cross_t = t, cross = static_cast<std::uint8_t>(2 * k);
    } else if (!(k == D - 1 && floor_.active())) {  // a vibrated floor is scheduled below
      const double t = now_ + flight::time_down(xi[k] - ri - params_.lo[k], vi[k], a);
      if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * k);
    }
    if (!top_row || periodic_[k]) {
      const double t = now_ + flight::time_up(lo + h_[k] - xi[k], vi[k], a);
      if (t < cross_t) cross_t = t, cross = static_cast<std::uint8_t>(2 * k + 1);
    } else if (!(k == D - 1 && (open_top_ || moving_lid_))) {  // a moving lid is scheduled below
      const double t = now_ + flight::time_up(params_.hi[k] - ri - xi[k], vi[k], a);
      if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * k + 1);
    }
  }

  Neighbours nb;
  gather_neighbours(cell, c, layer_axis, layer_up, nb);
  if (wide_scan_) scan_pairs_wide(i, xi, vi, nb, ev);
  else scan_pairs(i, xi, vi, nb, ev);

  if (floor_.active() && c[D - 1] < floor_rows_) {
    // Vibrated floor, searched only up to the earliest other event: any later contact is found
    // again when that event reschedules this particle (walls are rescheduled at every call).
    const double horizon = std::min(ev.time, cross_t);
    const double t = floor_.first_contact(now_, xi[D - 1] - ri - params_.lo[D - 1], vi[D - 1], g_, horizon,
                                          &root_stats_);
    if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * (D - 1));
  }
  if (moving_lid_ && c[D - 1] + floor_rows_ >= n_[D - 1]) {
    // The lid of a closed vibrated box (same rows from the top, same horizon rule).
    const double horizon = std::min(ev.time, cross_t);
    const double t = floor_.first_contact(now_, xi[D - 1] + ri - params_.hi[D - 1], vi[D - 1], g_, horizon,
                                          &root_stats_, vibration::MovingWall::Lid);
    if (t < ev.time) ev.time = t, ev.type = kWallEvent, ev.partner = static_cast<std::uint32_t>(2 * (D - 1) + 1);
  }
  ev.cross = cross;
  ev.crossing_first = cross_t < ev.time;
  slots_[i].event = ev;
  queue_.update(i, ev.crossing_first ? cross_t : ev.time);
}

// The cell lists are walked level by level: first the head of every non-empty cell, then every
// second member, and so on. The loads of one level do not depend on each other, so their (often
// missing) particle lines are in flight together, and no branch depends on a list's length.
// Candidates go two at a time through the lanes of one vector register (the same operations in
// the same order as one at a time, so the same bits), each reduced without a branch to what its
// contact time needs. Kept for the root are the approaching ones that do not miss (disc > 0,
// the test of pair_time) and whose lower bound on the contact time, gap / (2 |b|)
// (sqrt(disc) <= |b|), is below the best pair or wall event so far (never pruned against the
// crossing, so the kept best stays exact across crossings): about 3 of the 26 candidates per event
// in the gas at packing 0.3. The choice is the least time, the first found on a tie, which
// pruning cannot change.
template <int D>
void Engine<D>::scan_pairs(std::uint32_t i, const Vec<D>& xi, const Vec<D>& vi, Neighbours& nb,
                               Event& ev) const {
  const double ri = diam(i) / 2;
  struct Root {
    double b, r2, w2;
    std::uint32_t j;
  };
  using v2 = double __attribute__((vector_size(16)));  // GCC/Clang vector: SSE2 on any x86-64
  std::array<Root, kStencil + 1> roots;                // + 1 everywhere: room for the padding
  // The levels in turn: particle indices (the first level is nb.head) and the cell in nb (image
  // shift) of each one's list.
  static constexpr auto kFirstLevelCells = first_level_cells<std::uint8_t, kStencil + 1>(kStencil);
  std::array<std::uint32_t, kStencil + 1> ids_a, ids_b;
  std::array<std::array<std::uint8_t, kStencil + 1>, 2> cells;
  cells[0] = kFirstLevelCells;
  std::uint32_t* level = nb.head.data();
  std::uint32_t* next = ids_a.data();
  int n_level = nb.count;
  for (int k = 0; k < n_level; ++k) __builtin_prefetch(&parts_[level[k]]);
  // `gravity` and `shifted` are compile-time flags: the gravity-free gas pays nothing for the
  // quadratic terms of the partner's prediction and an interior cell nothing for image shifts.
  auto walk = [&](auto gravity, auto shifted) {
    for (int cur = 0; n_level > 0; cur ^= 1) {
      auto& level_cell = cells[static_cast<std::size_t>(cur)];
      auto& next_cell = cells[static_cast<std::size_t>(cur ^ 1)];
      // An odd level is padded with i itself, which is never kept (j != i) and has no successor.
      level[n_level] = i;
      level_cell[static_cast<std::size_t>(n_level)] = 0;
      const double horizon = ev.time - now_;
      int n_next = 0, n_roots = 0;
      for (int m = 0; m < n_level; m += 2) {
        const std::uint32_t j0 = level[m], j1 = level[m + 1];
        const Particle& q0 = parts_[j0];
        const Particle& q1 = parts_[j1];
        const std::uint32_t n0 = q0.next, n1 = q1.next;
        // The next level's lines start loading now (an end of list prefetches a line at hand).
        __builtin_prefetch(&parts_[n0 != kNil ? n0 : j0]);
        __builtin_prefetch(&parts_[n1 != kNil ? n1 : j1]);
        next[n_next] = n0;
        next_cell[static_cast<std::size_t>(n_next)] = level_cell[static_cast<std::size_t>(m)];
        n_next += n0 != kNil;
        next[n_next] = n1;
        next_cell[static_cast<std::size_t>(n_next)] = level_cell[static_cast<std::size_t>(m + 1)];
        n_next += (n1 != kNil) & (m + 1 < n_level);
        const v2 dt = now_ - v2{q0.t, q1.t};
        v2 b = {0, 0}, r2 = {0, 0}, w2 = {0, 0};
        for (int k = 0; k < D; ++k) {
          const v2 v = {q0.v[k], q1.v[k]};
          v2 xj = v2{q0.x[k], q1.x[k]} + v * dt;
          if constexpr (decltype(shifted)::value)
            xj += v2{nb.shift[level_cell[static_cast<std::size_t>(m)]][k],
                     nb.shift[level_cell[static_cast<std::size_t>(m + 1)]][k]};
          v2 vj = v;
          if constexpr (decltype(gravity)::value) {
            if (k == D - 1) {
              xj -= 0.5 * g_ * dt * dt;
              vj -= g_ * dt;
            }
          }
          const v2 r = xi[k] - xj, w = vi[k] - vj;
          b += r * w;
          r2 += r * r;
          w2 += w * w;
        }
        const v2 sigma = poly_d_ ? v2{ri + diam(j0) / 2, ri + diam(j1) / 2} : v2{d0_, d0_};
        const v2 gap = r2 - sigma * sigma;
        const auto hit = (gap <= 0) | (b * b - w2 * gap > 0);  // as pair_time decides a miss
        const auto far = (gap > 0) & (gap >= -2 * b * horizon);
        const auto keep = (b < 0) & hit & ~far;  // lanes: 0 or -1
        roots[static_cast<std::size_t>(n_roots)] = Root{b[0], r2[0], w2[0], j0};
        n_roots += static_cast<int>(keep[0] & (j0 != i));
        roots[static_cast<std::size_t>(n_roots)] = Root{b[1], r2[1], w2[1], j1};
        n_roots += static_cast<int>(keep[1] & (j1 != i));
      }
      for (int m = 0; m < n_roots; ++m) {
        const Root& a = roots[static_cast<std::size_t>(m)];
        const double sigma = poly_d_ ? ri + diam(a.j) / 2 : d0_;
        const double gap = a.r2 - sigma * sigma;
        if (gap > 0 && gap >= -2 * a.b * (ev.time - now_)) continue;  // the best improved since
        const double t = now_ + flight::pair_time(a.b, a.r2, a.w2, sigma);
        if (t < ev.time) ev.time = t, ev.type = kPair, ev.partner = a.j, ev.partner_count = parts_[a.j].count;
      }
      n_level = n_next;
      level = next;
      next = next == ids_a.data() ? ids_b.data() : ids_a.data();
    }
  };
  if (g_ != 0) {
    if (nb.shifted) walk(std::true_type{}, std::true_type{});
    else walk(std::true_type{}, std::false_type{});
  } else {
    if (nb.shifted) walk(std::false_type{}, std::true_type{});
    else walk(std::false_type{}, std::false_type{});
  }
}

// The same scan (3D) with each level filtered eight candidates at a time (detail::wide_scan_level,
// AVX-512): the same candidates in the same order, the same kept pairs, pruned against the best
// event at the start of each level; their contact times come computed from the lanes (the same
// operations as flight::pair_time), so only the comparisons with the best are left here, each
// with the prune against the best as it improves, as in scan_pairs.
template <int D>
void Engine<D>::scan_pairs_wide(std::uint32_t i, const Vec<D>& xi, const Vec<D>& vi, const Neighbours& nb,
                                    Event& ev) const {
  // The record layout the transpose in wide_scan_avx512.cpp reads: x, v, t, counter, link.
  static_assert(D != 3 || (sizeof(Particle) == 64 && alignof(Particle) == 64 && offsetof(Particle, x) == 0 &&
                           offsetof(Particle, v) == 24 && offsetof(Particle, t) == 48 &&
                           offsetof(Particle, count) == 56 && offsetof(Particle, next) == 60));
  static constexpr int kRoom = kStencil + 8;  // a level holds at most kStencil entries; + 8: whole stores
  static constexpr auto kFirstLevelCells = first_level_cells<std::uint32_t, kRoom>(kStencil);
  std::array<std::array<std::uint32_t, kRoom>, 2> ids, cells;
  std::array<double, kRoom> t, gap, b;
  std::array<std::uint32_t, kRoom> js;
  const double ri = diam(i) / 2;
  detail::WideScan s;
  s.parts = reinterpret_cast<const double*>(parts_.data());
  s.xi = xi.data();
  s.vi = vi.data();
  s.now = now_;
  s.g = g_;
  s.d0 = d0_;
  s.ri = ri;
  s.diam = poly_d_ ? diam_.data() : nullptr;
  s.shift = nb.shifted ? nb.shift[0].data() : nullptr;
  s.self = i;
  const std::uint32_t* level = nb.head.data();
  const std::uint32_t* level_cell = kFirstLevelCells.data();
  int n_level = nb.count;
  for (int k = 0; k < n_level; ++k) __builtin_prefetch(&parts_[level[k]]);
  for (std::size_t cur = 0; n_level > 0; cur ^= 1) {
    s.horizon = ev.time - now_;
    detail::WideLevel out{t.data(), gap.data(), b.data(), js.data(), ids[cur].data(), cells[cur].data()};
    const int n_roots = detail::wide_scan_level(s, level, level_cell, n_level, out);
    for (int m = 0; m < out.n_next; ++m) __builtin_prefetch(&parts_[out.next[m]]);
    for (std::size_t m = 0; m < static_cast<std::size_t>(n_roots); ++m) {
      if (gap[m] > 0 && gap[m] >= -2 * b[m] * (ev.time - now_)) continue;  // the best improved since
      if (t[m] < ev.time) ev.time = t[m], ev.type = kPair, ev.partner = js[m], ev.partner_count = parts_[js[m]].count;
    }
    level = out.next;
    level_cell = out.next_cell;
    n_level = out.n_next;
  }
}

template <int D>
void Engine<D>::prefetch_heads(std::uint32_t cell) const {
  // Rows of 3 consecutive cells along x, a line each mostly; only for an interior cell, whose
  // stencil stays inside head_ (a boundary cell, a few per cent, is left to its scan).
  const auto c = coords(cell);
  for (int k = 0; k < D; ++k)
    if (c[k] == 0 || c[k] + 1 >= n_[k]) return;
  for (std::size_t m = 0; m < kStencil; m += 3) __builtin_prefetch(head_.data() + cell + stencil_[m]);
}

template <int D>
void Engine<D>::gather_neighbours(std::uint32_t cell, const std::array<std::uint32_t, D>& c, int layer_axis,
                                      int layer_up, Neighbours& nb) const {
  bool interior = true;
  for (int k = 0; k < D; ++k) interior = interior && c[k] > 0 && c[k] + 1 < n_[k];
  if (interior) {
    nb.shifted = false;
    // A local count (not nb.count, which the stores to nb.head could alias) keeps the loop to
    // a load, a store and an add per cell.
    auto take = [&](const auto& stencil) {
      int count = 0;
      const std::uint32_t* heads = head_.data() + cell;
      for (const std::int64_t off : stencil) {
        const std::uint32_t h = heads[off];
        nb.head[static_cast<std::size_t>(count)] = h;
        count += h != kNil;
      }
      nb.count = count;
    };
    if (layer_axis >= 0)
      take(layer_stencil_[static_cast<std::size_t>(2 * layer_axis + layer_up)]);
    else
      take(stencil_);
    return;
  }
  nb.count = 0;
  // Near the box edge: neighbour coordinates per axis, wrapped with an image shift across a
  // periodic boundary and dropped across a wall (or above the unbounded top row).
  nb.shifted = true;
  std::array<int, D> cnt{};
  std::array<std::array<std::uint32_t, 3>, D> nc{};
  std::array<std::array<double, 3>, D> sh{};
  std::uint32_t stride = 1;
  for (int k = 0; k < D; ++k) {
    const int o_lo = (k == layer_axis) ? (layer_up ? 1 : -1) : -1;
    const int o_hi = (k == layer_axis) ? o_lo : 1;
    for (int o = o_lo; o <= o_hi; ++o) {
      long q = static_cast<long>(c[k]) + o;
      double shift = 0;
      if (q < 0 || q >= static_cast<long>(n_[k])) {
        if (!periodic_[k]) continue;
        shift = q < 0 ? -L_[k] : L_[k];
        q = q < 0 ? q + n_[k] : q - n_[k];
      }
      nc[k][cnt[k]] = static_cast<std::uint32_t>(q) * stride;
      sh[k][cnt[k]] = shift;
      ++cnt[k];
    }
    stride *= n_[k];
  }
  auto add = [&](std::uint32_t index, const Vec<D>& shift) {
    const std::uint32_t h = head_[index];
    nb.head[nb.count] = h;
    nb.shift[nb.count] = shift;
    nb.count += h != kNil;
  };
  if constexpr (D == 2) {
    for (int a = 0; a < cnt[0]; ++a)
      for (int b = 0; b < cnt[1]; ++b) add(nc[0][a] + nc[1][b], {sh[0][a], sh[1][b]});
  } else {
    for (int a = 0; a < cnt[0]; ++a)
      for (int b = 0; b < cnt[1]; ++b)
        for (int d = 0; d < cnt[2]; ++d) add(nc[0][a] + nc[1][b] + nc[2][d], {sh[0][a], sh[1][b], sh[2][d]});
  }
}

// ---------------------------------------------------------------- execution

template <int D>
void Engine<D>::execute(std::uint32_t i) {
  const Event ev = slots_[i].event;
  ++stats_.events;
  if (ev.crossing_first) {
    execute_cell(i, ev.cross / 2, ev.cross % 2);
  } else if (ev.type == kPair) {
    // The list heads of i's neighbour cells (both cases below end in a full scan of them) and
    // the partner's other lines (needed when it is rescheduled, after i's scan) load meanwhile.
    prefetch_heads(slots_[i].cell);
    const std::uint32_t j = ev.partner;
    __builtin_prefetch(&slots_[j]);
    if (track_times_) __builtin_prefetch(&t_last_[j]);
    queue_.prefetch(j);
    if (parts_[j].count != ev.partner_count) {
      ++stats_.stale_events;
      schedule(i);
    } else {
      execute_pair(i, ev.partner);
    }
  } else if (ev.type == kWallEvent && ev.partner / 2 == D - 1 && floor_.active()) {
    execute_moving_wall(i, static_cast<int>(ev.partner % 2));  // vibrated floor or lid
  } else if (ev.type == kWallEvent) {
    execute_wall(i, static_cast<int>(ev.partner / 2), static_cast<int>(ev.partner % 2));
  } else {
    throw Error("particles: internal error, particle without event");
  }
}

template <int D>
void Engine<D>::execute_pair(std::uint32_t i, std::uint32_t j) {
  prefetch_heads(slots_[j].cell);  // for j's scan, after i's
  advance(i);
  advance(j);
  Particle& pi = parts_[i];
  Particle& pj = parts_[j];
  Vec<D> r{};
  double r2 = 0, vn = 0;
  for (int k = 0; k < D; ++k) {
    double d = pi.x[k] - pj.x[k];
    if (periodic_[k]) {
      if (d > 0.5 * L_[k]) d -= L_[k];
      if (d < -0.5 * L_[k]) d += L_[k];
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
    schedule(i);
    schedule(j);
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
  schedule(i);
  schedule(j);
  if (params_.validate != Validation::Off) validate_after_event(i, j);
}

template <int D>
void Engine<D>::execute_wall(std::uint32_t i, int axis, int side) {
  advance(i);
  Particle& p = parts_[i];
  const int sign = side == 0 ? 1 : -1;  // inward normal
  if (!(sign * p.v[axis] < 0)) {
    ++stats_.receding_walls;
    schedule(i);
    return;
  }
  const WallLaw<D>& law = *wall_law_[axis][side];
  WallRandom rnd;
  WallContact<D> c;
  c.axis = axis;
  c.sign = sign;
  c.v = &p.v;
  c.m = mass(i);
  double erot0 = 0;
  if (rough()) {
    c.w = &omega_[i];
    c.R = diam(i) / 2;
    c.I = inertia(i);
    erot0 = rotational_energy(i);
  }
  if (law.needs_random()) {
    // Philox keyed on (seed, particle id), counter (particle's collision count, stream).
    r123::Philox4x64 gen;
    const r123::Philox4x64::key_type key = {{params_.seed, ids_[i]}};
    const r123::Philox4x64::ctr_type ctr = {{p.count, kWallStream, 0, 0}};
    const auto out = gen(ctr, key);
    for (int k = 0; k < 4; ++k)  // 53 random bits, midpoint rule: strictly inside (0, 1)
      rnd.u[k] = (static_cast<double>(out.v[k] >> 11) + 0.5) * 0x1p-53;
    if (rough()) {  // a second block for the angular velocity (smooth streams are unchanged)
      const r123::Philox4x64::ctr_type ctr2 = {{p.count, kWallStream, 1, 0}};
      const auto out2 = gen(ctr2, key);
      for (int k = 0; k < 4; ++k) rnd.u_spin[k] = (static_cast<double>(out2.v[k] >> 11) + 0.5) * 0x1p-53;
    }
    c.random = &rnd;
  }
  const Vec<D> v0 = p.v;
  // A side wall of a vibrated box moves along z, tangentially to itself: a rough wall acts on
  // the velocity relative to it (the smooth laws are frame independent and skip this).
  const double u_w = floor_.active() && axis != D - 1 && law.uses_tangential_velocity() ? floor_.velocity(now_) : 0.0;
  if (u_w != 0) p.v[D - 1] -= u_w;
  law.collide(c);
  if (u_w != 0) p.v[D - 1] += u_w;
  if (!(sign * p.v[axis] > 0)) {
    // A zero outgoing speed would make the particle hit the wall again at once, forever.
    p.v[axis] = sign * 1e-12;
    ++stats_.wall_speed_floor;
  }
  finish_wall_collision(i, axis, sign, v0, erot0);
}

// Collision with the vibrated floor (side 0) or the lid moving with it (side 1): the wall law
// acts on the velocity relative to the wall (infinitely massive), v_n' = u_w - r_w (v_n - u_w).
template <int D>
void Engine<D>::execute_moving_wall(std::uint32_t i, int side) {
  constexpr int z = D - 1;
  advance(i);
  Particle& p = parts_[i];
  const int sign = side == 0 ? 1 : -1;  // inward normal
  const double u_w = floor_.velocity(now_);
  const double v_rel = p.v[z] - u_w;
  if (sign * v_rel > 0) {
    ++stats_.receding_walls;
    schedule(i);
    return;
  }
  const double m = mass(i), r = diam(i) / 2;
  const double wall_z = (side == 0 ? params_.lo[z] : params_.hi[z]) + floor_.position(now_);
  const double gap = sign * (p.x[z] - wall_z) - r;
  // A contact is only resolved to ulp(now) times the speeds involved (now is relative, below
  // kOriginSpan plus an event's flight). The sine search accepts contacts with gaps in
  // [-tol, tol] (see vibration.cpp).
  const double allowed = kFloorRepairTol + 2 * floor_.contact_tolerance(now_, v_rel);
  if (gap < -allowed) {
    // Found beyond the wall (never expected): move back to contact, book the potential energy
    // gained as wall input so the energy balance stays exact, and count it.
    ++stats_.floor_repairs;
    stats_.max_floor_penetration = std::max(stats_.max_floor_penetration, -gap);
    const double dz = -sign * gap;
    p.x[z] += dz;
    stats_.wall_energy_input += m * g_ * dz;
    const std::uint32_t cell = cell_of(p.x);
    if (cell != slots_[i].cell) {
      cell_remove(i);
      cell_insert(i, cell);
    }
  }
  const Vec<D> v0 = p.v;
  WallContact<D> c;
  c.axis = z;
  c.sign = sign;
  c.v = &p.v;
  c.m = m;
  double erot0 = 0;
  if (rough()) {
    c.w = &omega_[i];
    c.R = r;
    c.I = inertia(i);
    erot0 = rotational_energy(i);
  }
  p.v[z] = v_rel;  // the law acts in the wall's frame (it moves only along z)
  wall_law_[z][side]->collide(c);
  if (!(sign * p.v[z] > 0)) {
    // Leaving with the wall's velocity would make the particle hit it again at once, forever.
    p.v[z] = sign * 1e-12;
    ++stats_.wall_speed_floor;
  }
  p.v[z] += u_w;
  finish_wall_collision(i, z, sign, v0, erot0);
}

// Common end of every wall collision of i (fixed or moving wall on `axis`, inward normal `sign`;
// v0, erot0: velocity and rotational energy before): counters, energy injected by the wall,
// collision record, rescheduling.
template <int D>
void Engine<D>::finish_wall_collision(std::uint32_t i, int axis, int sign, const Vec<D>& v0, double erot0) {
  Particle& p = parts_[i];
  const double m = mass(i);
  ++p.count;
  if (track_times_) t_last_[i] = now_;
  ++stats_.wall_collisions;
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
    rec.branch[axis] = sign * diam(i) / 2;
    for (int k = 0; k < D; ++k) rec.impulse[k] = m * (p.v[k] - v0[k]);
    rec.energy_change_i = 0.5 * m * e + de_rot;  // energy injected by the wall in this collision
    for (auto* o : observers_)
      if (o->wants_collisions()) o->on_collision(rec);
  }
  schedule(i);
  if (params_.validate != Validation::Off) validate_after_event(i, kNil);
}

template <int D>
void Engine<D>::execute_cell(std::uint32_t i, int axis, int up) {
  auto c = coords(slots_[i].cell);
  Particle& p = parts_[i];
  if (up) {
    if (++c[axis] == n_[axis]) {
      c[axis] = 0;
      p.x[axis] -= L_[axis];  // periodic wrap: shifting the reference point shifts the path
    }
  } else {
    if (c[axis] == 0) {
      c[axis] = n_[axis] - 1;
      p.x[axis] += L_[axis];
    } else {
      --c[axis];
    }
  }
  std::uint32_t cell = 0, stride = 1;
  for (int k = 0; k < D; ++k) {
    cell += c[k] * stride;
    stride *= n_[k];
  }
  cell_remove(i);
  cell_insert(i, cell);
  ++stats_.cell_crossings;
  schedule(i, axis, up);
  if (params_.validate == Validation::Full) validate_after_event(i, kNil);
}

// ---------------------------------------------------------------- run control

template <int D>
template <class Stop>
void Engine<D>::run_loop(double& t_end, Stop stop) {
  interrupted_ = false;
  while (true) {
    const EventQueue::Entry top = queue_.top();
    if (next_sample_ <= t_end && next_sample_ <= top.time) {
      sample(next_sample_);
      continue;
    }
    if (top.time > t_end || stop()) break;
    now_ = top.time;
    // The next event's particle, event slot and queue node (mostly missing lines) load
    // while this event executes, for each of the queue's guesses: one of them is right unless
    // this event schedules an earlier one.
    const auto ahead = queue_.likely_next();
    for (const std::uint32_t a : ahead)
      if (a != EventQueue::kNil) {
        __builtin_prefetch(&parts_[a]);
        __builtin_prefetch(&slots_[a]);
        queue_.prefetch(a);
      }
    execute(top.id);
    for (const std::uint32_t a : ahead)
      if (a != EventQueue::kNil) {
        // Its lines have arrived by now: the partner of a pair event starts loading too (its
        // counter is the first thing the event reads), and the queue nodes its update unlinks.
        const Event& e = slots_[a].event;
        if (e.type == kPair && !e.crossing_first) {
          __builtin_prefetch(&parts_[e.partner]);
          queue_.prefetch(e.partner);
        }
        queue_.prefetch_links(a);
      }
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
  b.periodic = periodic_;
  b.floor_z = params_.lo[D - 1] + floor_.position(now_);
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
      if (periodic_[k]) {
        if (x[k] >= params_.hi[k]) x[k] -= L_[k];
        if (x[k] < params_.lo[k]) x[k] += L_[k];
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
  Snapshot<D> s;
  s.time = time();
  s.events = stats_.events;
  s.box = box();
  s.position = snap_x_;
  s.velocity = snap_v_;
  s.diameter = snap_d_;
  s.mass = snap_m_;
  s.angular_velocity = snap_w_;
  s.drive_phase = floor_.phase(now_);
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
    Snapshot<D> s;
    s.time = absolute(t);
    s.events = stats_.events;
    s.box = box();
    s.position = snap_x_;
    s.velocity = snap_v_;
    s.diameter = snap_d_;
    s.mass = snap_m_;
    s.angular_velocity = snap_w_;
    s.drive_phase = floor_.phase(t);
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
  for (int k = 0; k < D; ++k) V *= L_[k];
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
void Engine<D>::setup_curve() {
  // Morton (Z-order) key of the cell coordinates: neighbouring cells get nearby positions.
  auto spread = [](std::uint64_t v) {
    std::uint64_t r = 0;
    for (int b = 0; b < 21; ++b) r |= ((v >> b) & 1ull) << (D * b);
    return r;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(head_.size());
  for (std::uint32_t cell = 0; cell < head_.size(); ++cell) {
    const auto c = coords(cell);
    std::uint64_t m = 0;
    for (int k = 0; k < D; ++k) m |= spread(c[k]) << k;
    key[cell] = {m, cell};
  }
  std::sort(key.begin(), key.end());
  curve_.resize(key.size());
  for (std::size_t n = 0; n < key.size(); ++n) curve_[n] = key[n].second;
}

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
  if (curve_.empty()) setup_curve();
  std::vector<std::uint32_t> order;  // new index -> old index
  order.reserve(N);
  for (const std::uint32_t cell : curve_)
    for (std::uint32_t j = head_[cell]; j != kNil; j = parts_[j].next) order.push_back(j);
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
  queue_.rebuild(times);
  std::fill(head_.begin(), head_.end(), kNil);
  for (std::uint32_t n = static_cast<std::uint32_t>(N); n-- > 0;) cell_insert(n, slots_[n].cell);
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
  const auto c_here = coords(cell_of(xi));
  std::array<int, D> o{};
  for (int k = 0; k < D; ++k) o[k] = -1;
  while (true) {
    std::array<long, D> q{};
    bool ok = true;
    for (int k = 0; k < D; ++k) {
      q[k] = static_cast<long>(c_here[k]) + o[k];
      if (q[k] < 0 || q[k] >= static_cast<long>(n_[k])) {
        if (!periodic_[k]) ok = false;
        q[k] = (q[k] + n_[k]) % n_[k];
      }
    }
    if (ok) {
      std::uint32_t cell = 0, stride = 1;
      for (int k = 0; k < D; ++k) {
        cell += static_cast<std::uint32_t>(q[k]) * stride;
        stride *= n_[k];
      }
      for (std::uint32_t j = head_[cell]; j != kNil; j = parts_[j].next) {
        if (j == i) continue;
        Vec<D> xj, vj;
        predict(parts_[j], now_, xj, vj);
        double r2 = 0;
        for (int k = 0; k < D; ++k) {
          double d = xi[k] - xj[k];
          if (periodic_[k]) d -= L_[k] * std::round(d / L_[k]);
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
  const auto c = coords(slots_[i].cell);
  for (int k = 0; k < D; ++k) {
    const double lo = params_.lo[k] + c[k] * h_[k];
    const bool unbounded = k == D - 1 && open_top_ && c[k] == n_[k] - 1;
    const bool below_ok = k == D - 1 && floor_.active() && c[k] == 0;  // the floor moves below lo
    const bool above_ok = k == D - 1 && moving_lid_ && c[k] == n_[k] - 1;  // the lid moves above hi
    const double slack = 1e-9 * h_[k];
    if ((xi[k] < lo - slack && !below_ok) || (!unbounded && !above_ok && xi[k] > lo + h_[k] + slack))
      throw Error("particles: particle " + std::to_string(ids_[i]) + " outside its cell along " +
                  axis_name<D>(k) + " at t = " + std::to_string(time()));
  }
  if (floor_.active()) {
    const double gap = xi[D - 1] - diam(i) / 2 - (params_.lo[D - 1] + floor_.position(now_));
    const double u = vi[D - 1] - floor_.velocity(now_);
    if (gap < -(tol * diam(i) + 2 * floor_.contact_tolerance(now_, u)))
      throw Error("particles: particle " + std::to_string(ids_[i]) + " below the vibrated floor by " +
                  std::to_string(-gap) + " at t = " + std::to_string(time()));
  }
  if (moving_lid_) {
    const double gap = lid_height() - (xi[D - 1] + diam(i) / 2);
    const double u = vi[D - 1] - floor_.velocity(now_);
    if (gap < -(tol * diam(i) + 2 * floor_.contact_tolerance(now_, u)))
      throw Error("particles: particle " + std::to_string(ids_[i]) + " above the vibrated lid by " +
                  std::to_string(-gap) + " at t = " + std::to_string(time()));
  }
}

template <int D>
void Engine<D>::check_state(double tolerance) const {
  std::vector<std::uint32_t> seen(parts_.size(), 0);
  for (std::uint32_t cell = 0; cell < head_.size(); ++cell)
    for (std::uint32_t j = head_[cell]; j != kNil; j = parts_[j].next) {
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
  b += static_cast<double>(head_.size() + curve_.size()) * 4.0 / N;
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
