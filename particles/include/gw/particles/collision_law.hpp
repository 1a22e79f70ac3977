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
  // Outputs filled by the law:
  bool elastic_by_tc = false, elastic_by_vmin = false;
};

template <int D>
class PairLaw {
 public:
  virtual ~PairLaw() = default;
  /// Changes *v_i, *v_j. Precondition: approaching, (v_i - v_j).n < 0.
  virtual void collide(PairContact<D>& c) const = 0;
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

 private:
  double r0_, v0_, tc_, v_min_;
};

/// Four uniform numbers in (0, 1) from philox keyed on (seed, particle id, particle counter).
struct WallRandom {
  std::array<double, 4> u{};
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
  bool speed_floor_applied = false;   // output: outgoing speed raised to avoid a stall
};

template <int D>
class WallLaw {
 public:
  virtual ~WallLaw() = default;
  virtual bool needs_random() const { return false; }
  /// Precondition: approaching, sign * v[axis] < 0.
  virtual void collide(WallContact<D>& c) const = 0;
};

/// Specular (r_w = 1) or dissipative (r_w < 1, elastic below v_min) wall.
template <int D>
class ReflectingWall final : public WallLaw<D> {
 public:
  ReflectingWall(double r_w, double v_min) : r_(r_w), v_min_(v_min) {}
  void collide(WallContact<D>& c) const override {
    double& vn = (*c.v)[c.axis];
    const double speed = std::fabs(vn);
    const double r = (r_ < 1.0 && speed >= v_min_) ? r_ : 1.0;
    vn = c.sign * r * speed;
  }

 private:
  double r_, v_min_;
};

/// Full thermal wall at temperature T0: outgoing normal speed from the flux-weighted (Rayleigh)
/// distribution v_n = sqrt(-2 (T0/m) ln u), tangential components Gaussian with variance T0/m
/// (Box-Muller). This leaves the gas at the wall at T0 (a plain Gaussian normal draw would not).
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
  }

 private:
  double T0_;
};

}  // namespace gw::particles
