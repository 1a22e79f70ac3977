#pragma once
// Collision laws (the interaction part). A law receives the partners' states at contact and
// changes their velocities; it never computes times (that is free_flight.hpp). Adding a law
// (velocity-dependent restitution, rough spheres with angular velocities, ...) means deriving
// from PairLaw / WallLaw; the scheduler is untouched.
#include <array>
#include <cmath>
#include <cstdint>

#include "gw/particles/observer.hpp"

namespace gw::particles {

/// The two partners of a pair collision at contact. n is the unit vector from j to i.
template <int D>
struct PairContact {
  Vec<D> n{};
  Vec<D>* v_i = nullptr;
  Vec<D>* v_j = nullptr;
  double m_i = 1, m_j = 1;
  double since_i = 0, since_j = 0;  // time since each partner's previous collision
  // Rough particles only (nullptr / unused for smooth ones): angular velocities, radii and
  // moments of inertia of the partners.
  Spin<D>* w_i = nullptr;
  Spin<D>* w_j = nullptr;
  double R_i = 0.5, R_j = 0.5;
  double I_i = 0, I_j = 0;
  // Outputs filled by the law:
  bool elastic_by_tc = false, elastic_by_vmin = false;
  bool sliding = false;  // rough: the Coulomb (sliding) branch was taken
};

template <int D>
class PairLaw {
 public:
  virtual ~PairLaw() = default;
  /// Changes *v_i, *v_j. Precondition: approaching, (v_i - v_j).n < 0.
  virtual void collide(PairContact<D>& c) const = 0;
  /// Whether collide() reads since_i / since_j (the TC model). The engine keeps each particle's
  /// last collision time only for laws that do: one cache line fewer per partner and event.
  virtual bool uses_collision_times() const { return true; }
};

namespace detail {
/// Smooth collision with normal restitution r_of(|v_n|), after the collapse guards: elastic if
/// either partner collided less than tc ago (TC model) or |v_n| < v_min (cut-off).
template <int D, class RestitutionOf>
void collide_smooth(PairContact<D>& c, double tc, double v_min, RestitutionOf r_of) {
  Vec<D>& vi = *c.v_i;
  Vec<D>& vj = *c.v_j;
  double vn = 0;
  for (int a = 0; a < D; ++a) vn += (vi[a] - vj[a]) * c.n[a];
  double r = 1.0;
  if (tc > 0 && (c.since_i < tc || c.since_j < tc)) {
    c.elastic_by_tc = r_of(-vn) != 1.0;
  } else if (v_min > 0 && -vn < v_min) {
    c.elastic_by_vmin = r_of(-vn) != 1.0;
  } else {
    r = r_of(-vn);
  }
  // Impulse on i: -(1 + r) mu vn n, mu the reduced mass.
  const double mu = c.m_i * c.m_j / (c.m_i + c.m_j);
  const double J = -(1.0 + r) * mu * vn;
  for (int a = 0; a < D; ++a) {
    vi[a] += J / c.m_i * c.n[a];
    vj[a] -= J / c.m_j * c.n[a];
  }
}
}  // namespace detail

/// Constant normal restitution r, eq. (1.1), with the TC model and the velocity cut-off.
template <int D>
class SmoothPairLaw final : public PairLaw<D> {
 public:
  SmoothPairLaw(double r, double tc, double v_min) : r_(r), tc_(tc), v_min_(v_min) {}
  void collide(PairContact<D>& c) const override {
    const double r = r_;
    detail::collide_smooth(c, tc_, v_min_, [r](double) { return r; });
  }
  bool uses_collision_times() const override { return tc_ > 0; }

 private:
  double r_, tc_, v_min_;
};

/// Velocity-dependent normal restitution of thesis ch. 3, v the relative normal speed:
///   r(v) = 1 - (1 - r0) (v/v0)^(1/5)  for v <= v0,
///   r(v) = r0 (v/v0)^(-1/4)           for v >= v0,
/// continuous at v0 (r = r0), r -> 1 for v -> 0. The TC model and the cut-off apply as for the
/// constant law (they make a collision elastic).
template <int D>
class VelocityDependentPairLaw final : public PairLaw<D> {
 public:
  VelocityDependentPairLaw(double r0, double v0, double tc, double v_min)
      : r0_(r0), v0_(v0), tc_(tc), v_min_(v_min) {}
  static double restitution(double v, double r0, double v0) {
    const double x = v / v0;
    return x <= 1.0 ? 1.0 - (1.0 - r0) * std::pow(x, 0.2) : r0 * std::pow(x, -0.25);
  }
  double restitution(double v) const { return restitution(v, r0_, v0_); }
  void collide(PairContact<D>& c) const override {
    const double r0 = r0_, v0 = v0_;
    detail::collide_smooth(c, tc_, v_min_, [r0, v0](double v) { return restitution(v, r0, v0); });
  }
  bool uses_collision_times() const override { return tc_ > 0; }

 private:
  double r0_, v0_, tc_, v_min_;
};

/// Parameters of the tangential part of the Walton three-parameter model (docs/particles.md,
/// "Rough particles"): tangential restitution beta0 in [-1, 1] of the sticking branch, static
/// friction mu_s (decides the branch) and dynamic friction mu_d (sliding impulse).
struct WaltonTangential {
  double beta0 = -1.0;
  double mu_s = 0.0;
  double mu_d = 0.0;
  /// Whether the tangential part takes energy: not for beta0 = -1 (perfectly smooth) or mu_s = 0.
  bool dissipates() const { return beta0 > -1.0 && mu_s > 0.0; }
};

namespace detail {
/// w x n: the contact-point velocity of a unit lever arm along n (2D: w is the out-of-plane
/// component, w x n = w (-n_1, n_0)).
template <int D>
Vec<D> spin_cross(const Spin<D>& w, const Vec<D>& n) {
  if constexpr (D == 3)
    return {w[1] * n[2] - w[2] * n[1], w[2] * n[0] - w[0] * n[2], w[0] * n[1] - w[1] * n[0]};
  else
    return {-w[0] * n[1], w[0] * n[0]};
}
/// n x J: the angular impulse of J applied at a unit lever arm along n (2D: out-of-plane part).
template <int D>
Spin<D> cross_spin(const Vec<D>& n, const Vec<D>& J) {
  if constexpr (D == 3)
    return {n[1] * J[2] - n[2] * J[1], n[2] * J[0] - n[0] * J[2], n[0] * J[1] - n[1] * J[0]};
  else
    return {n[0] * J[1] - n[1] * J[0]};
}

/// Tangential impulse of the Walton model for the tangential contact velocity g_t, the normal
/// impulse Jn >= 0 and the tangential effective mass mu_t (g_t changes by J_t / mu_t).
/// Sticking, g_t' = -beta0 g_t, needs |J_t| = (1 + beta0) mu_t |g_t|; it is taken when that is
/// <= mu_s Jn, otherwise the contact slides with |J_t| = mu_d Jn against g_t. With mu_s = mu_d
/// both branches give the same impulse at the threshold (continuity).
/// beta0 = -1 or mu_s = 0 give J_t = 0 exactly (signed zeros: v + J_t / m == v bit for bit).
template <int D>
Vec<D> walton_tangential(const Vec<D>& gt, double Jn, double mu_t, const WaltonTangential& p,
                         bool& sliding) {
  double g2 = 0;
  for (int a = 0; a < D; ++a) g2 += gt[a] * gt[a];
  Vec<D> Jt{};
  sliding = false;
  if (g2 == 0) return Jt;
  const double g = std::sqrt(g2);
  const double stick = (1.0 + p.beta0) * mu_t;  // |J_t| / |g_t| when sticking
  if (stick * g <= p.mu_s * Jn) {
    for (int a = 0; a < D; ++a) Jt[a] = -stick * gt[a];
  } else {
    sliding = true;
    const double s = p.mu_d * Jn / g;
    for (int a = 0; a < D; ++a) Jt[a] = -s * gt[a];
  }
  return Jt;
}

/// Rough (Walton) pair collision. n points from j to i; the contact point is r_i - R_i n =
/// r_j + R_j n, so the relative contact velocity is g = v_i - v_j - (R_i w_i + R_j w_j) x n.
/// An impulse J on i (-J on j) at the contact changes w_i by -(R_i/I_i) n x J and w_j by
/// -(R_j/I_j) n x J; hence g_n changes by J_n / mu and g_t by J_t / mu_t with
/// 1/mu = 1/m_i + 1/m_j and 1/mu_t = 1/mu + R_i^2/I_i + R_j^2/I_j.
/// The normal part is computed exactly as in collide_smooth (same operations), so a rough law
/// without tangential impulse reproduces the smooth one bit for bit. A collision made elastic by
/// the TC model or the velocity cut-off is smooth and elastic: e_n = 1 and no tangential impulse,
/// so it conserves the total (translational + rotational) energy.
template <int D, class RestitutionOf>
void collide_rough(PairContact<D>& c, double tc, double v_min, RestitutionOf r_of,
                   const WaltonTangential& tan) {
  Vec<D>& vi = *c.v_i;
  Vec<D>& vj = *c.v_j;
  double vn = 0;
  for (int a = 0; a < D; ++a) vn += (vi[a] - vj[a]) * c.n[a];
  // A collision is dissipative unless e_n = 1 and the tangential part is switched off.
  const bool dissipative = tan.dissipates();
  double r = 1.0;
  bool tangential = false;
  if (tc > 0 && (c.since_i < tc || c.since_j < tc)) {
    c.elastic_by_tc = r_of(-vn) != 1.0 || dissipative;
  } else if (v_min > 0 && -vn < v_min) {
    c.elastic_by_vmin = r_of(-vn) != 1.0 || dissipative;
  } else {
    r = r_of(-vn);
    tangential = true;
  }
  Vec<D> gt{};
  if (tangential) {
    Spin<D> w{};
    for (int a = 0; a < kSpin<D>; ++a) w[a] = c.R_i * (*c.w_i)[a] + c.R_j * (*c.w_j)[a];
    const Vec<D> wn = spin_cross<D>(w, c.n);
    for (int a = 0; a < D; ++a) gt[a] = vi[a] - vj[a] - wn[a] - vn * c.n[a];
  }
  const double mu = c.m_i * c.m_j / (c.m_i + c.m_j);
  const double J = -(1.0 + r) * mu * vn;
  for (int a = 0; a < D; ++a) {
    vi[a] += J / c.m_i * c.n[a];
    vj[a] -= J / c.m_j * c.n[a];
  }
  if (!tangential) return;
  const double mu_t = 1.0 / (1.0 / c.m_i + 1.0 / c.m_j + c.R_i * c.R_i / c.I_i + c.R_j * c.R_j / c.I_j);
  const Vec<D> Jt = walton_tangential<D>(gt, J, mu_t, tan, c.sliding);
  for (int a = 0; a < D; ++a) {
    vi[a] += Jt[a] / c.m_i;
    vj[a] -= Jt[a] / c.m_j;
  }
  const Spin<D> L = cross_spin<D>(c.n, Jt);
  for (int a = 0; a < kSpin<D>; ++a) {
    (*c.w_i)[a] -= c.R_i / c.I_i * L[a];
    (*c.w_j)[a] -= c.R_j / c.I_j * L[a];
  }
}
}  // namespace detail

/// Rough spheres (D = 3) or disks (D = 2): Walton three-parameter model (normal restitution
/// e_n, constant or velocity dependent; tangential restitution beta0; Coulomb friction), with
/// the TC model and the velocity cut-off (both make the collision smooth and elastic). Needs
/// the omega pointers, radii and moments of inertia in the contact.
template <int D>
class RoughPairLaw final : public PairLaw<D> {
 public:
  /// Constant normal restitution e_n.
  RoughPairLaw(double e_n, WaltonTangential tan, double tc, double v_min)
      : e_(e_n), tan_(tan), tc_(tc), v_min_(v_min) {}
  /// Velocity-dependent normal restitution of ch. 3 (see VelocityDependentPairLaw).
  RoughPairLaw(double r0, double v0, WaltonTangential tan, double tc, double v_min)
      : velocity_dependent_(true), r0_(r0), v0_(v0), tan_(tan), tc_(tc), v_min_(v_min) {}
  void collide(PairContact<D>& c) const override {
    if (velocity_dependent_) {
      const double r0 = r0_, v0 = v0_;
      detail::collide_rough(
          c, tc_, v_min_, [r0, v0](double v) { return VelocityDependentPairLaw<D>::restitution(v, r0, v0); },
          tan_);
    } else {
      const double e = e_;
      detail::collide_rough(c, tc_, v_min_, [e](double) { return e; }, tan_);
    }
  }
  bool uses_collision_times() const override { return tc_ > 0; }

 private:
  bool velocity_dependent_ = false;
  double e_ = 1.0, r0_ = 1.0, v0_ = 1.0;
  WaltonTangential tan_;
  double tc_, v_min_;
};

/// Four uniform numbers in (0, 1) from philox keyed on (seed, particle id, particle counter).
struct WallRandom {
  std::array<double, 4> u{};
  std::array<double, 4> u_spin{};  // a second block, drawn only for rough particles
};

/// A particle hitting a wall with unit inward normal along `axis` (sign +1 for the lower wall,
/// -1 for the upper one).
template <int D>
struct WallContact {
  int axis = 0;
  int sign = 1;
  Vec<D>* v = nullptr;
  double m = 1;
  const WallRandom* random = nullptr;  // only for laws that need it
  // Rough particles only: angular velocity (nullptr for smooth), radius, moment of inertia.
  Spin<D>* w = nullptr;
  double R = 0.5, I = 0;
  // Input: the TC model at walls finds the particle's previous collision less than tc ago, so a
  // dissipative law acts elastically (and smoothly: no tangential impulse), as for pairs.
  bool recent = false;
  bool sliding = false;               // output (rough walls): the Coulomb branch was taken
  bool speed_floor_applied = false;   // output: outgoing speed raised to avoid a stall
  bool elastic_by_tc = false;         // output: a dissipative collision made elastic by `recent`
};

template <int D>
class WallLaw {
 public:
  virtual ~WallLaw() = default;
  virtual bool needs_random() const { return false; }
  /// Whether the law depends on the tangential velocity of the wall (rough walls): then a side
  /// wall of a vibrated box is applied in the frame moving with it.
  virtual bool uses_tangential_velocity() const { return false; }
  /// Precondition: approaching, sign * v[axis] < 0.
  virtual void collide(WallContact<D>& c) const = 0;
};

/// Specular (r_w = 1) or dissipative (r_w < 1, elastic below v_min or with c.recent) wall.
template <int D>
class ReflectingWall final : public WallLaw<D> {
 public:
  ReflectingWall(double r_w, double v_min) : r_(r_w), v_min_(v_min) {}
  void collide(WallContact<D>& c) const override {
    double& vn = (*c.v)[c.axis];
    const double speed = std::fabs(vn);
    // The TC model first, as for pairs: it counts whether or not the cut-off would apply.
    c.elastic_by_tc = c.recent && r_ < 1.0;
    const double r = (r_ < 1.0 && !c.recent && speed >= v_min_) ? r_ : 1.0;
    vn = c.sign * r * speed;
  }

 private:
  double r_, v_min_;
};

/// Rough flat wall at rest (or the vibrated floor, in its own frame: it moves only along its
/// normal) for rough particles: Walton model with the wall's e_w, beta_w, mu_s, mu_d (the wall
/// is infinitely massive). With inward normal N the contact point is r - R N, so
/// g = v - R w x N; an impulse J changes v by J/m and w by -(R/I) N x J, hence g_t by J_t/mu_t
/// with 1/mu_t = 1/m + R^2/I. The normal part is that of ReflectingWall (below v_min or with
/// c.recent elastic, then also without tangential impulse).
template <int D>
class RoughWall final : public WallLaw<D> {
 public:
  RoughWall(double e_w, WaltonTangential tan, double v_min) : e_(e_w), tan_(tan), v_min_(v_min) {}
  bool uses_tangential_velocity() const override { return true; }
  void collide(WallContact<D>& c) const override {
    Vec<D>& v = *c.v;
    const double speed = std::fabs(v[c.axis]);
    // A law is dissipative unless e_w = 1 and the tangential part is switched off (as for pairs).
    c.elastic_by_tc = c.recent && (e_ < 1.0 || tan_.dissipates());
    const bool tangential = !c.recent && !(v_min_ > 0 && speed < v_min_);
    const double e = (e_ < 1.0 && tangential) ? e_ : 1.0;
    Vec<D> N{};
    N[c.axis] = c.sign;
    Vec<D> gt{};
    if (tangential) {
      const Vec<D> wn = detail::spin_cross<D>(*c.w, N);
      for (int a = 0; a < D; ++a) gt[a] = a == c.axis ? 0.0 : v[a] - c.R * wn[a];
    }
    v[c.axis] = c.sign * e * speed;
    if (!tangential) return;
    const double Jn = (1.0 + e) * c.m * speed;
    const double mu_t = 1.0 / (1.0 / c.m + c.R * c.R / c.I);
    const Vec<D> Jt = detail::walton_tangential<D>(gt, Jn, mu_t, tan_, c.sliding);
    for (int a = 0; a < D; ++a) v[a] += Jt[a] / c.m;
    const Spin<D> L = detail::cross_spin<D>(N, Jt);
    for (int a = 0; a < kSpin<D>; ++a) (*c.w)[a] -= c.R / c.I * L[a];
  }

 private:
  double e_;
  WaltonTangential tan_;
  double v_min_;
};

/// Full thermal wall at temperature T0: outgoing normal speed from the flux-weighted (Rayleigh)
/// distribution v_n = sqrt(-2 (T0/m) ln u), tangential components Gaussian with variance T0/m
/// (Box-Muller). This leaves the gas at the wall at T0 (a plain Gaussian normal draw would not).
/// Rough particles also leave with a redrawn angular velocity, each component Gaussian with
/// variance T0/I: the wall is a heat bath for every degree of freedom (rotation does not enter
/// the flux weighting, so no Rayleigh factor), and an elastic rough gas on it has T_rot = T0.
template <int D>
class ThermalWall final : public WallLaw<D> {
 public:
  explicit ThermalWall(double T0) : T0_(T0) {}
  bool needs_random() const override { return true; }
  void collide(WallContact<D>& c) const override {
    const double s = std::sqrt(T0_ / c.m);
    const auto& u = c.random->u;
    Vec<D>& v = *c.v;
    v[c.axis] = c.sign * s * std::sqrt(-2.0 * std::log(u[0]));
    const double rho = s * std::sqrt(-2.0 * std::log(u[1]));
    const double phi = 2.0 * 3.14159265358979323846 * u[2];
    const double g[2] = {rho * std::cos(phi), rho * std::sin(phi)};
    int k = 0;
    for (int a = 0; a < D; ++a)
      if (a != c.axis) v[a] = g[k++];
    if (c.w) {
      // Box-Muller pairs from the second block: up to 4 Gaussians, kSpin of them used.
      const double sw = std::sqrt(T0_ / c.I);
      const auto& us = c.random->u_spin;
      double gw[4];
      for (int b = 0; b < 2; ++b) {
        const double rw = sw * std::sqrt(-2.0 * std::log(us[2 * b]));
        const double pw = 2.0 * 3.14159265358979323846 * us[2 * b + 1];
        gw[2 * b] = rw * std::cos(pw);
        gw[2 * b + 1] = rw * std::sin(pw);
      }
      for (int a = 0; a < kSpin<D>; ++a) (*c.w)[a] = gw[a];
    }
  }

 private:
  double T0_;
};

}  // namespace gw::particles
