#pragma once
// Steady 1D granular Leidenfrost state, thesis eqs. (6.9)-(6.12), solved in the mass coordinate.
//
//   sigma(z) = int_z^inf n dz'   (particles above height z per unit base), sigma in [0, N]
//   hydrostatics (6.9a) is exact: p = m g sigma;  n = n(p, T) from the closure's equation of state
//   energy (6.9b): q = n kappa dT/dsigma (upward heat flux, = -kappa dT/dz),  dq/dsigma = I / n
//   top (sigma = 0): q = 0;  wall (sigma = N): T = T0 (thermal wall) or q = J_in (vibrating wall,
//   eq. (5.29) with u = A w: J_in = n u^2 sqrt(2 m T) at the wall).
//   heights z(sigma) = int_sigma^N dsigma'/n; the top piece is an exact isothermal atmosphere.
// Discretisation: cell-centred finite volumes in sigma (second order), unknowns ln T per cell,
// KINSOL Newton with a banded difference-quotient Jacobian and line search; continuation in the
// restitution from the elastic state r = 1 when the direct solve fails.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "gw/continuum/closure.hpp"
#include "gw/continuum/column.hpp"
#include "gw/continuum/floor.hpp"
#include "gw/continuum/wall.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::continuum {

enum class BottomWall {
  thermal,    // T = T0 at the wall (thesis ch. 6)
  vibrating,  // energy-flux condition (5.29), J_in = m n(0) u^3 (2 T(0)/(m u^2))^(1/2), u = A w
  /// A thermal wall at T0 with the kinetic temperature jump of its Knudsen layer: the gas at the
  /// wall is at T_w = T0 + c ell dT/dz (gw/continuum/wall.hpp); T_w is one more unknown.
  temperature_jump,
  // A floor moving with the drive (floor.hpp). The steady solver uses the period average of the
  // collision heat at the gas state of the wall (q = <Q>); the dynamic solver its instant value.
  moving_floor,
};

struct SteadyParams {
  int dimension = 2;
  double diameter = 1.0;
  double mass = 1.0;
  double gravity = 1.0;
  /// N: particles per unit base length (2D) or base area (3D); F layers = N d^(D-1).
  double filling = 12.0;
  double restitution = 0.95;
  std::string closure = "rivas2015";
  double prandtl = 1.0;  // only for closure sets that use it (viscosity is not needed here)
  BottomWall bottom = BottomWall::thermal;
  double T0 = 30.0;             // thermal wall temperature (per degree of freedom), thermal wall only
  double wall_velocity = 0.0;   // u = A w, vibrating wall only
  /// c of T_w = T0 + c ell dT/dz, temperature-jump wall only (kinetic theory: wall.hpp; 0 gives
  /// the Dirichlet solution with T_w as an unknown).
  double jump_coefficient = kTemperatureJumpCoefficient;
  FloorDrive floor;             // moving floor only
  int cells = 1000;
  /// Grid in sigma: faces sigma_k = N s(k/M), s(x) = (1 - beta) x + beta (3x^2 - 2x^3); beta = 0
  /// is uniform, beta -> 1 refines both the dilute top and the wall (end cells (1 - beta) times
  /// the uniform width).
  double grid_stretch = 0.9;
  /// Convergence: max over cells of |q_out - q_in - S| / ((G_in + G_out) T) (G: face conductance
  /// n kappa / h), a relative temperature correction; tight because the heat fluxes can be ~1e-3
  /// of G T in hot nearly isothermal gases and the global balance should hold to ~1e-10.
  double tolerance = 1e-13;
  int max_continuation_steps = 400;
  /// Newton Jacobian from the closures' analytic derivatives (false: KINSOL banded difference
  /// quotients; both give the same solution, the analytic one with ~3x fewer residual calls).
  bool analytic_jacobian = true;
};

struct SteadyStats {
  std::int64_t newton_iterations = 0;      // summed over continuation steps
  std::int64_t residual_evaluations = 0;   // including Jacobian difference quotients
  std::int64_t jacobian_evaluations = 0;   // analytic Jacobians (0 with difference quotients)
  std::int64_t continuation_steps = 0;     // 0 when the direct solve from the elastic guess worked
  std::int64_t failed_attempts = 0;        // KINSOL calls that failed (then step was halved)
  double residual_norm = 0.0;              // final max relative residual (see tolerance)
  double seconds = 0.0;                    // wall time of solve_steady
  std::string kinsol_flag;                 // flag name of the final KINSol call
};

/// A steady profile. Native arrays are at the cell centres of the sigma grid, ordered from the top
/// (sigma ~ 0) to the wall (sigma ~ N).
/// sigma_faces[0] = 0 (top), sigma_faces[M] = N (wall).
class SteadySolution : public ColumnProfile {
 public:
  SteadyParams params;
  SteadyStats stats;
  std::vector<double> heat_flux_faces;  // q at faces; [0] = 0 (top), [M] = wall heat flux

  double wall_temperature = 0.0;
  double wall_density = 0.0;
  double wall_pressure = 0.0;      // = m g N
  /// Temperature of the isothermal atmosphere above the top cell centre (continuation upward).
  double top_temperature() const { return T.front(); }

  /// Bed height: z where the mass above is 1e-16 N (end of the exponential tail; n = 0 above).
  double bed_height() const { return bed_height_; }

  /// Height z(sigma) (z = 0 at the wall, +inf at sigma = 0) and its inverse (sigma(z) = 0 above
  /// bed_height()).
  double z_of_sigma(double s) const;
  double sigma_of_z(double zz) const;
  /// T(sigma): piecewise linear through the cell centres and the wall value, constant above the
  /// top cell centre (zero-flux top).
  double temperature_of_sigma(double s) const;

  /// Fields on a given 1D z grid as cell averages: n = (sigma(z_lo) - sigma(z_hi))/dz exactly,
  /// T density-weighted (= int T dsigma / int dsigma, what a coarse-grained particle bin measures),
  /// nT, pressure, heat flux, dissipation, sound speed and packing fraction volume-averaged.
  /// Cells above the bed get n = 0 and T from the isothermal continuation. Solver statistics and
  /// parameters go to metadata.
  gw::fields::FieldSet fields(const gw::fields::Grid& grid) const;
  /// The same on the native grid (edges at z of the sigma faces; the top cell, which reaches
  /// z = inf, is capped 30 atmosphere scale heights T_top/(m g) above its lower edge).
  gw::fields::FieldSet native_fields() const;

  // Internals used by the solver.
  gw::fields::FieldSet fields_impl(const gw::fields::Grid& grid, const std::vector<double>& sigma_edges) const;
  std::vector<double> node_sigma_, node_z_, node_T_;  // interpolation nodes: centres + wall
  double bed_height_ = std::numeric_limits<double>::infinity();
};

/// Solves the steady state. Throws gw::InputError for invalid parameters and gw::Error (naming the
/// parameters and what KINSOL reported) when it cannot converge; never returns an unconverged
/// profile.
SteadySolution solve_steady(const SteadyParams& params);

namespace detail {
/// For tests: the largest difference between the analytic Newton Jacobian of the steady problem
/// (thermal or temperature-jump wall) at unknowns u = ln(T/T0) (cells top to wall, then ln(T_w/T0)
/// for the jump wall) and central difference quotients of the residual with step `step`,
/// relative to the largest Jacobian entry of its row.
double steady_jacobian_mismatch(const SteadyParams& params, const std::vector<double>& u, double step);
}  // namespace detail

}  // namespace gw::continuum
