// Steady 1D Leidenfrost solver: finite volumes in the mass coordinate, KINSOL Newton (banded
// difference-quotient Jacobian, line search), continuation in the restitution. See steady.hpp.
#include "gw/continuum/steady.hpp"

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "column_fields.hpp"
#include "solver_common.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"

namespace gw::continuum {
namespace {

std::string flag_name(int flag) {
  char* name = KINGetReturnFlagName(flag);
  std::string out = name ? name : "?";
  std::free(name);
  return out;
}

std::string describe(const SteadyParams& p) {
  std::ostringstream os;
  os << "closure=" << p.closure << " D=" << p.dimension << " d=" << p.diameter << " m=" << p.mass
     << " g=" << p.gravity << " N=" << p.filling << " r=" << p.restitution;
  if (p.bottom == BottomWall::thermal)
    os << " thermal wall T0=" << p.T0;
  else if (p.bottom == BottomWall::moving_floor)
    os << " moving floor " << (p.floor.shape == FloorShape::sine ? "sine" : "biparabolic") << " A=" << p.floor.amplitude
       << " w=" << p.floor.frequency << " e_floor=" << p.floor.restitution;
  else if (p.bottom == BottomWall::temperature_jump)
    os << " temperature-jump wall T0=" << p.T0 << " c=" << p.jump_coefficient;
  else
    os << " vibrating wall u=" << p.wall_velocity;
  os << " cells=" << p.cells;
  return os.str();
}

void validate(const SteadyParams& p) {
  auto bad = [&](const std::string& key, double v, const std::string& why) {
    std::ostringstream os;
    os << "steady solver: " << key << " = " << v << " " << why << " (" << describe(p) << ")";
    throw gw::InputError(os.str());
  };
  if (p.dimension != 2 && p.dimension != 3) bad("dimension", p.dimension, "must be 2 or 3");
  if (!(p.gravity > 0.0) || !std::isfinite(p.gravity)) bad("gravity", p.gravity, "must be > 0");
  if (!(p.filling > 0.0) || !std::isfinite(p.filling)) bad("filling", p.filling, "must be > 0");
  if (p.cells < 4 || p.cells > 10000000) bad("cells", p.cells, "must be in [4, 1e7]");
  if (!(p.grid_stretch >= 0.0 && p.grid_stretch < 1.0)) bad("grid_stretch", p.grid_stretch, "must be in [0, 1)");
  if (!(p.tolerance > 0.0 && p.tolerance < 1e-3)) bad("tolerance", p.tolerance, "must be in (0, 1e-3)");
  if (p.bottom == BottomWall::moving_floor) {
    if (!(p.floor.amplitude > 0.0) || !std::isfinite(p.floor.amplitude)) bad("amplitude", p.floor.amplitude, "must be > 0");
    if (!(p.floor.frequency > 0.0) || !std::isfinite(p.floor.frequency)) bad("frequency", p.floor.frequency, "must be > 0");
    if (!(p.floor.restitution > 0.0 && p.floor.restitution <= 1.0))
      bad("floor_restitution", p.floor.restitution, "must be in (0, 1]");
    if (p.restitution >= 1.0)
      bad("restitution", p.restitution, "must be < 1 with a moving floor (no steady state without dissipation)");
  } else if (p.bottom != BottomWall::vibrating) {
    if (!(p.T0 > 0.0) || !std::isfinite(p.T0)) bad("T0", p.T0, "must be > 0");
    if (p.bottom == BottomWall::temperature_jump && !(p.jump_coefficient >= 0.0 && std::isfinite(p.jump_coefficient)))
      bad("jump_coefficient", p.jump_coefficient, "must be >= 0");
  } else {
    if (!(p.wall_velocity > 0.0) || !std::isfinite(p.wall_velocity))
      bad("wall_velocity", p.wall_velocity, "must be > 0");
    if (p.restitution >= 1.0)
      bad("restitution", p.restitution, "must be < 1 with a vibrating wall (no steady state without dissipation)");
  }
}

std::vector<double> make_faces(double N, int M, double beta) {
  std::vector<double> f(M + 1);
  for (int k = 0; k <= M; ++k) {
    const double x = static_cast<double>(k) / M;
    f[k] = N * ((1.0 - beta) * x + beta * x * x * (3.0 - 2.0 * x));
  }
  f[0] = 0.0;
  f[M] = N;
  return f;
}

/// The discrete problem at one restitution value.
struct Problem {
  std::shared_ptr<const Closure> closure;
  SteadyParams prm;
  double mg = 1.0, N = 1.0;
  int M = 0;
  bool vibrating = false;
  /// Temperature-jump wall: the gas temperature at the wall T_w is unknown M.
  bool jump = false;
  std::vector<double> sf, sc;  // faces, centres
  std::int64_t evaluations = 0;

  bool wall_unknown() const { return vibrating || jump; }
  /// Lower bandwidth of the Jacobian: the jump's wall gradient reaches two cells back.
  int lower_band() const { return jump ? 2 : 1; }
  int unknowns() const { return wall_unknown() ? M + 1 : M; }
  /// Unknowns are u = ln(T / Tref): the elastic state u = 0 is then exactly T = T0.
  double Tref = 1.0;
  double temp(double ui) const { return Tref * std::exp(ui); }
  double wall_T(const double* u) const { return wall_unknown() ? temp(u[M]) : prm.T0; }
  /// The jump wall: T_w = T0 + c ell dT/dz = T0 - L dT/dsigma with L = c (n ell)_w (d_n: dL/dn_w),
  /// dT/dsigma at the wall from the quadratic through T_w and the two cells beside the wall:
  /// dT/dsigma = w[0] T_w + w[1] T_{M-1} + w[2] T_{M-2}. The wall face's heat flux uses the same
  /// one-sided gradient (of T and of the node densities): the jump takes the gradient at the wall
  /// itself, and the two-point difference of the Dirichlet wall (the gradient half a cell up)
  /// would leave the jump, and with it the whole profile, first order.
  Deriv jump_depth(const Density& rho_w) const {
    const Deriv L = wall_mass_free_path(*closure, rho_w);
    return Deriv{prm.jump_coefficient * L.value, prm.jump_coefficient * L.d_n, 0.0};
  }
  std::array<double, 3> wall_gradient_weights() const {
    const double a = N - sc[M - 1], b = N - sc[M - 2];
    return {1.0 / a + 1.0 / b, -b / (a * (b - a)), a / (b * (b - a))};
  }

  /// n kappa and n mu at (sigma, T): q = -kappa dT/dz - mu dn/dz = n kappa dT/dsigma + n mu dn/dsigma.
  struct Conductance {
    double kappa, mu;
  };
  Conductance conductance(double s, double T) const {
    const Density rho = closure->density_from_pressure(mg * s, T);
    return Conductance{rho.n * closure->conductivity(rho, T).value,
                       rho.n * closure->density_heat_flux_coefficient(rho, T).value};
  }
  /// Density of a cell centre (or of the wall, k = M) on the hydrostatic pressure m g sigma.
  double node_density(double s, double T) const { return closure->density_from_pressure(mg * s, T).n; }
  /// Energy injected by the vibrating wall, (5.29): J = n u^2 sqrt(2 m T).
  double injection(double Tw) const {
    if (prm.bottom == BottomWall::moving_floor) {
      // Period average of the collision heat (floor.hpp) at p = m g N; where the inelastic floor
      // takes more than the drive gives (hot gas, <Q> <= 0) the smallest positive value keeps the
      // logarithmic wall balance defined and on the side "the floor cannot sustain this Tw".
      const double J = mean_floor_heat(prm.floor, mg * N, Tw, prm.mass);
      return J > 0.0 ? J : std::numeric_limits<double>::min();
    }
    const Density rho = closure->density_from_pressure(mg * N, Tw);
    const double u = prm.wall_velocity;
    return rho.n * u * u * std::sqrt(2.0 * prm.mass * Tw);
  }

  /// Face fluxes q[0..M], conductances G[0..M] (n kappa / h), sources S[0..M-1].
  void fluxes(const double* u, std::vector<double>& q, std::vector<double>& G, std::vector<double>& S) const {
    q.assign(M + 1, 0.0);
    G.assign(M + 1, 0.0);
    S.assign(M, 0.0);
    for (int k = 1; k <= M; ++k) {
      const double Tl = temp(u[k - 1]);
      const double Tr = (k == M) ? wall_T(u) : temp(u[k]);
      const double s = sf[k];
      const double Tf = (k == M) ? Tr : 0.5 * (Tl + Tr);
      const double h = ((k == M) ? N : sc[k]) - sc[k - 1];
      const Conductance c = conductance(s, Tf);
      G[k] = c.kappa / h;
      q[k] = G[k] * (Tr - Tl);
      // Density-gradient term from the node densities on either side (second order like dT).
      if (c.mu != 0.0) q[k] += c.mu / h * (node_density((k == M) ? N : sc[k], Tr) - node_density(sc[k - 1], Tl));
      if (k == M && jump) {
        const auto w = wall_gradient_weights();
        const double T2 = temp(u[M - 2]);
        q[k] = c.kappa * (w[0] * Tr + w[1] * Tl + w[2] * T2);
        if (c.mu != 0.0)
          q[k] += c.mu * (w[0] * node_density(N, Tr) + w[1] * node_density(sc[M - 1], Tl) +
                          w[2] * node_density(sc[M - 2], T2));
      }
    }
    for (int i = 0; i < M; ++i) {
      const double T = temp(u[i]);
      const Density rho = closure->density_from_pressure(mg * sc[i], T);
      S[i] = closure->dissipation(rho, T).value / rho.n * (sf[i + 1] - sf[i]);
    }
  }

  std::int64_t jacobians = 0;
  /// Analytic band Jacobian of residual() (thermal and temperature-jump walls).
  bool jacobian(const double* u, SUNMatrix J) const;

  /// Scaled residuals: cell energy balance over (G_left + G_right) T, a relative temperature.
  bool residual(const double* u, double* R) {
    ++evaluations;
    for (int i = 0; i < unknowns(); ++i)
      if (!std::isfinite(u[i]) || u[i] > 700.0 || u[i] < -700.0) return false;
    std::vector<double> q, G, S;
    try {
      fluxes(u, q, G, S);
    } catch (const gw::Error&) {
      return false;
    }
    for (int i = 0; i < M; ++i) {
      const double T = temp(u[i]);
      // Scaled by the conductances times T: R is a relative temperature correction, smooth in u
      // (scaling by the fluxes themselves is singular at the elastic state and stalls the line search).
      R[i] = (q[i + 1] - q[i] - S[i]) / ((G[i] + G[i + 1]) * T);
    }
    if (vibrating) {
      const double Tw = wall_T(u);
      const double J = injection(Tw);
      R[M] = (q[M] - J) / (G[M] * Tw + J);
    }
    if (jump) {
      // (T_w - T0 + L dT/dsigma) / ((1 + L w0) T_w): a relative temperature correction.
      const double Tw = wall_T(u);
      const auto w = wall_gradient_weights();
      double L = 0.0;
      try {
        L = jump_depth(closure->density_from_pressure(mg * N, Tw)).value;
      } catch (const gw::Error&) {
        return false;
      }
      const double grad = w[0] * Tw + w[1] * temp(u[M - 1]) + w[2] * temp(u[M - 2]);
      R[M] = (Tw - prm.T0 + L * grad) / ((1.0 + L * w[0]) * Tw);
    }
    for (int i = 0; i < unknowns(); ++i)
      if (!std::isfinite(R[i])) return false;
    return true;
  }
};

/// Analytic Jacobian of Problem::residual (thermal wall) in the tridiagonal band, from the
/// closures' analytic derivatives; dn/dT at fixed p = -p_T/p_n.
bool Problem::jacobian(const double* u, SUNMatrix J) const {
  const Closure& c = *closure;
  const double Tw = wall_T(u);
  double dqW = 0.0, dGw = 0.0, dqLL = 0.0;  // jump wall: dq_M/dT_w, dG_M/dT_w, dq_M/dT_{M-2}
  std::vector<double> T(M), q(M + 1, 0.0), G(M + 1, 0.0), dGdTb(M + 1, 0.0), dS(M, 0.0), S(M, 0.0);
  std::vector<double> dqL(M + 1, 0.0), dqR(M + 1, 0.0);  // dq_k/dT_left, dq_k/dT_right
  std::vector<double> nn(M + 1), dnn(M + 1, 0.0);  // node densities (k = M: the wall) and dn/dT at fixed p
  for (int i = 0; i < M; ++i) T[i] = temp(u[i]);
  for (int i = 0; i <= M; ++i) {
    const bool wall = i == M;
    const double Ti = wall ? Tw : T[i];
    const Density rho = c.density_from_pressure(mg * (wall ? N : sc[i]), Ti);
    const Deriv pr = c.pressure(rho, Ti);
    nn[i] = rho.n;
    if (!wall || jump) dnn[i] = -pr.d_T / pr.d_n;
  }
  for (int k = 1; k <= M; ++k) {
    const bool wall = k == M;
    const double Tl = T[k - 1], Tr = wall ? Tw : T[k];
    const double Tf = wall ? Tr : 0.5 * (Tl + Tr);
    const double h = (wall ? N : sc[k]) - sc[k - 1];
    const Density rho = c.density_from_pressure(mg * sf[k], Tf);
    const Deriv pr = c.pressure(rho, Tf);
    const Deriv ka = c.conductivity(rho, Tf);
    const double dndT = -pr.d_T / pr.d_n;
    G[k] = rho.n * ka.value / h;
    dGdTb[k] = wall ? 0.0 : (ka.value * dndT + rho.n * (ka.d_n * dndT + ka.d_T)) / h;
    q[k] = G[k] * (Tr - Tl);
    // Interior faces: dG/dT_left = dG/dT_right = dG/dTbar / 2.
    dqL[k] = -G[k] + 0.5 * dGdTb[k] * (Tr - Tl);
    dqR[k] = wall ? 0.0 : G[k] + 0.5 * dGdTb[k] * (Tr - Tl);
    // Density-gradient term B (n_right - n_left), B = n mu / h, with the same face average.
    const Deriv mu = c.density_heat_flux_coefficient(rho, Tf);
    if (mu.value != 0.0 || mu.d_n != 0.0 || mu.d_T != 0.0) {
      const double B = rho.n * mu.value / h;
      const double dBdTb = wall ? 0.0 : (mu.value * dndT + rho.n * (mu.d_n * dndT + mu.d_T)) / h;
      const double dn = nn[k] - nn[k - 1];
      q[k] += B * dn;
      dqL[k] += 0.5 * dBdTb * dn - B * dnn[k - 1];
      if (!wall) dqR[k] += 0.5 * dBdTb * dn + B * dnn[k];
    }
    // The jump wall's face: q_M = (n kappa)_w g_T + (n mu)_w g_n with the one-sided gradients
    // g = w0 X_w + w1 X_{M-1} + w2 X_{M-2}; (n kappa)_w and (n mu)_w depend on T_w in full.
    if (wall && jump) {
      const auto w = wall_gradient_weights();
      const double nk = rho.n * ka.value, dnk = ka.value * dndT + rho.n * (ka.d_n * dndT + ka.d_T);
      const double nm = rho.n * mu.value, dnm = mu.value * dndT + rho.n * (mu.d_n * dndT + mu.d_T);
      const double gT = w[0] * Tr + w[1] * Tl + w[2] * T[M - 2];
      const double gn = w[0] * nn[M] + w[1] * nn[M - 1] + w[2] * nn[M - 2];
      dGw = dnk / h;
      q[k] = nk * gT + nm * gn;
      dqW = dnk * gT + nk * w[0] + dnm * gn + nm * w[0] * dnn[M];
      dqL[k] = nk * w[1] + nm * w[1] * dnn[M - 1];
      dqLL = nk * w[2] + nm * w[2] * dnn[M - 2];
    }
  }
  for (int i = 0; i < M; ++i) {
    const Density rho = c.density_from_pressure(mg * sc[i], T[i]);
    const Deriv pr = c.pressure(rho, T[i]);
    const Deriv I = c.dissipation(rho, T[i]);
    const double dndT = -pr.d_T / pr.d_n;
    const double ds = sf[i + 1] - sf[i];
    S[i] = I.value / rho.n * ds;
    dS[i] = ((I.d_n * dndT + I.d_T) / rho.n - I.value * dndT / (rho.n * rho.n)) * ds;
  }
  SUNMatZero(J);
  for (int i = 0; i < M; ++i) {
    const double D = (G[i] + G[i + 1]) * T[i];
    const double R = (q[i + 1] - q[i] - S[i]) / D;
    const double gL_i = 0.5 * dGdTb[i];          // dG_i/dT_{i-1} = dG_i/dT_i (0 for i = 0)
    const double gL_ip = 0.5 * dGdTb[i + 1];     // dG_{i+1}/dT_i = dG_{i+1}/dT_{i+1} (0 at the wall)
    // d/dT_i
    const double dN_ii = dqL[i + 1] - (i > 0 ? dqR[i] : 0.0) - dS[i];
    const double dD_ii = (gL_i + gL_ip) * T[i] + (G[i] + G[i + 1]);
    SM_ELEMENT_B(J, i, i) = (dN_ii - R * dD_ii) / D * T[i];
    if (i > 0) {
      const double dN = -dqL[i] + (jump && i == M - 1 ? dqLL : 0.0);
      const double dD = gL_i * T[i];
      SM_ELEMENT_B(J, i, i - 1) = (dN - R * dD) / D * T[i - 1];
    }
    if (i + 1 < M) {
      const double dN = dqR[i + 1];
      const double dD = gL_ip * T[i];
      SM_ELEMENT_B(J, i, i + 1) = (dN - R * dD) / D * T[i + 1];
    } else if (jump) {
      SM_ELEMENT_B(J, i, M) = (dqW - R * dGw * T[i]) / D * Tw;
    }
  }
  if (jump) {
    // R_M = A / Dn, A = T_w - T0 + L(n_w(T_w)) g, g = w0 T_w + w1 T_{M-1} + w2 T_{M-2},
    // Dn = (1 + L w0) T_w.
    const auto w = wall_gradient_weights();
    const Deriv L = jump_depth(c.density_from_pressure(mg * N, Tw));
    const double dL = L.d_n * dnn[M];
    const double g = w[0] * Tw + w[1] * T[M - 1] + w[2] * T[M - 2];
    const double A = Tw - prm.T0 + L.value * g, Dn = (1.0 + L.value * w[0]) * Tw, R = A / Dn;
    SM_ELEMENT_B(J, M, M - 2) = L.value * w[2] / Dn * T[M - 2];
    SM_ELEMENT_B(J, M, M - 1) = L.value * w[1] / Dn * T[M - 1];
    const double dA = 1.0 + L.value * w[0] + dL * g, dDn = 1.0 + L.value * w[0] + dL * w[0] * Tw;
    SM_ELEMENT_B(J, M, M) = (dA - R * dDn) / Dn * Tw;
  }
  const int nu = unknowns(), lower = lower_band();
  for (int i = 0; i < nu; ++i)
    for (int j = std::max(0, i - lower); j <= std::min(nu - 1, i + 1); ++j)
      if (!std::isfinite(SM_ELEMENT_B(J, i, j))) return false;
  return true;
}

int kinsol_jacobian(N_Vector u, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector) {
  auto* P = static_cast<Problem*>(data);
  ++P->jacobians;
  try {
    return P->jacobian(N_VGetArrayPointer(u), J) ? 0 : 1;
  } catch (const gw::Error&) {
    return 1;
  }
}

int kinsol_residual(N_Vector u, N_Vector f, void* data) {
  auto* P = static_cast<Problem*>(data);
  return P->residual(N_VGetArrayPointer(u), N_VGetArrayPointer(f)) ? 0 : 1;  // 1 = recoverable
}

/// Owns the SUNDIALS objects for one problem size.
class Kinsol {
 public:
  Kinsol(Problem& P) : P_(P), n_(P.unknowns()) {
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw gw::Error("steady solver: SUNContext_Create failed");
    u_ = N_VNew_Serial(n_, ctx_);
    scale_ = N_VNew_Serial(n_, ctx_);
    N_VConst(1.0, scale_);
    mem_ = KINCreate(ctx_);
    J_ = SUNBandMatrix(n_, 1, P.lower_band(), ctx_);
    LS_ = SUNLinSol_Band(u_, J_, ctx_);
    if (!u_ || !scale_ || !mem_ || !J_ || !LS_) throw gw::Error("steady solver: SUNDIALS allocation failed");
    check(KINInit(mem_, kinsol_residual, u_), "KINInit");
    check(KINSetUserData(mem_, &P_), "KINSetUserData");
    check(KINSetLinearSolver(mem_, LS_, J_), "KINSetLinearSolver");
    // Analytic Jacobian for the thermal and temperature-jump walls; the coupled vibrating-wall
    // polish keeps KINSOL's banded difference quotients.
    if (!P.vibrating && P.prm.analytic_jacobian) check(KINSetJacFn(mem_, kinsol_jacobian), "KINSetJacFn");
    check(KINSetErrHandlerFn(mem_, detail::keep_last_error, &last_error_), "KINSetErrHandlerFn");
    check(KINSetFuncNormTol(mem_, P.prm.tolerance), "KINSetFuncNormTol");
    check(KINSetScaledStepTol(mem_, 1e-15), "KINSetScaledStepTol");
    check(KINSetNumMaxIters(mem_, 100), "KINSetNumMaxIters");
    check(KINSetMaxSetupCalls(mem_, 1), "KINSetMaxSetupCalls");  // exact Newton: robust, quadratic
    // A Newton step may change ln T by ~10 in every cell; larger steps are cut by the line search.
    check(KINSetMaxNewtonStep(mem_, 10.0 * std::sqrt(static_cast<double>(n_))), "KINSetMaxNewtonStep");
  }
  ~Kinsol() {
    KINFree(&mem_);
    SUNLinSolFree(LS_);
    SUNMatDestroy(J_);
    N_VDestroy(u_);
    N_VDestroy(scale_);
    SUNContext_Free(&ctx_);
  }
  Kinsol(const Kinsol&) = delete;
  Kinsol& operator=(const Kinsol&) = delete;

  /// Runs Newton from u (updated in place on success). Returns the KINSOL flag.
  int solve(std::vector<double>& u, long& iterations) {
    std::copy(u.begin(), u.end(), N_VGetArrayPointer(u_));
    last_error_.clear();
    const int flag = KINSol(mem_, u_, KIN_LINESEARCH, scale_, scale_);
    long nni = 0;
    KINGetNumNonlinSolvIters(mem_, &nni);
    iterations = nni;
    if (flag >= 0) std::copy(N_VGetArrayPointer(u_), N_VGetArrayPointer(u_) + n_, u.begin());
    return flag;
  }
  const std::string& last_error() const { return last_error_; }

 private:
  void check(int flag, const char* what) {
    if (flag != 0) throw gw::Error(std::string("steady solver: ") + what + " failed with flag " + std::to_string(flag));
  }
  Problem& P_;
  sunindextype n_;
  SUNContext ctx_ = nullptr;
  N_Vector u_ = nullptr, scale_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix J_ = nullptr;
  SUNLinearSolver LS_ = nullptr;
  std::string last_error_;
};

double max_abs_residual(Problem& P, const std::vector<double>& u) {
  std::vector<double> R(u.size());
  if (!P.residual(u.data(), R.data())) return std::numeric_limits<double>::infinity();
  double m = 0.0;
  for (double r : R) m = std::max(m, std::abs(r));
  return m;
}

/// The bed ends where the mass above is this fraction of N (the exponential tail beyond holds
/// less than double precision can resolve against N).
constexpr double kTailFraction = 1e-16;

/// Gauss-Legendre nodes/weights on [-1, 1], 8 points.
constexpr double kGLx[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                            0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
constexpr double kGLw[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                            0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

}  // namespace

// ============================================ solve ==============================================

/// Thermal-wall solve at wall temperature P.prm.T0: Newton from `u` if given (warm start), else
/// from the elastic state T = T0, then continuation in eps = 1 - r^2 from the elastic solution.
/// Returns false (never a wrong profile) when everything failed; `why` says what KINSOL saw.
bool solve_thermal(Problem& P, Kinsol& kin, std::vector<double>& u, bool warm, SteadyStats& stats, int& flag,
                   std::string& why) {
  const SteadyParams& prm = P.prm;
  const int nu = P.unknowns();
  auto attempt = [&](double r, std::vector<double>& guess) {
    P.closure = detail::closure_of(prm, r);
    long its = 0;
    flag = kin.solve(guess, its);
    stats.newton_iterations += its;
    if (flag < 0) {
      ++stats.failed_attempts;
      why = flag_name(flag) + " " + kin.last_error();
      return false;
    }
    // Never trust a step-tolerance stop: check the residual ourselves.
    const double res = max_abs_residual(P, guess);
    if (!(res <= prm.tolerance * 10.0)) {
      ++stats.failed_attempts;
      std::ostringstream os;
      os << flag_name(flag) << " but max scaled residual " << res;
      why = os.str();
      return false;
    }
    return true;
  };
  P.Tref = prm.T0;
  std::vector<double> trial = warm ? u : std::vector<double>(nu, 0.0);
  if (attempt(prm.restitution, trial)) {
    u = trial;
    return true;
  }
  const double eps_target = 1.0 - prm.restitution * prm.restitution;
  double eps_done = 0.0;
  std::vector<double> u_done(nu, 0.0), u_prev;
  double eps_prev = -1.0;
  double delta = eps_target / 8.0;
  const double delta_min = 1e-7 * std::max(eps_target, 1e-12);
  std::int64_t steps = 0;
  while (eps_done < eps_target) {
    if (steps >= prm.max_continuation_steps) {
      std::ostringstream os;
      os << "continuation in restitution did not reach r = " << prm.restitution << " within "
         << prm.max_continuation_steps << " steps (reached r = " << std::sqrt(1.0 - eps_done) << "); last: " << why;
      why = os.str();
      return false;
    }
    const double eps_try = std::min(eps_done + delta, eps_target);
    trial = u_done;
    if (eps_prev >= 0.0) {  // secant predictor
      const double w = (eps_try - eps_done) / (eps_done - eps_prev);
      for (int i = 0; i < nu; ++i) trial[i] += w * (u_done[i] - u_prev[i]);
    }
    ++steps;
    ++stats.continuation_steps;
    if (attempt(std::sqrt(1.0 - eps_try), trial)) {
      u_prev = u_done;
      eps_prev = eps_done;
      u_done = trial;
      eps_done = eps_try;
      delta *= 2.0;
    } else {
      delta *= 0.25;
      if (delta < delta_min) {
        std::ostringstream os;
        os << "Newton failed at r = " << std::sqrt(1.0 - eps_try) << " even with continuation step " << delta * 4.0
           << " in 1 - r^2 from r = " << std::sqrt(1.0 - eps_done) << "; KINSOL: " << why;
        why = os.str();
        return false;
      }
    }
  }
  u = u_done;
  P.closure = detail::closure_of(prm, prm.restitution);
  return true;
}

Problem make_problem(const SteadyParams& prm, bool vibrating) {
  Problem P;
  P.prm = prm;
  P.mg = prm.mass * prm.gravity;
  P.N = prm.filling;
  P.M = prm.cells;
  P.vibrating = vibrating;
  P.jump = prm.bottom == BottomWall::temperature_jump;
  P.sf = make_faces(P.N, P.M, prm.grid_stretch);
  P.sc.resize(P.M);
  for (int i = 0; i < P.M; ++i) P.sc[i] = 0.5 * (P.sf[i] + P.sf[i + 1]);
  P.closure = detail::closure_of(prm, prm.restitution);
  return P;
}

SteadySolution solve_steady(const SteadyParams& prm) {
  const auto t_start = std::chrono::steady_clock::now();
  validate(prm);
  (void)detail::closure_of(prm, prm.restitution);  // validates closure name / dimension / r up front

  SteadyStats stats;
  int flag = 0;
  std::string why;
  // The moving floor's period-averaged heat is a flux condition like the vibrating wall's.
  const bool vibrating = prm.bottom == BottomWall::vibrating || prm.bottom == BottomWall::moving_floor;
  Problem P = make_problem(prm, false);
  std::vector<double> u;
  std::unique_ptr<Problem> PV;  // coupled problem (vibrating wall), kept for the assembly below
  double accept = prm.tolerance * 10.0;  // final residual bound
  {
    Kinsol kin(P);
    if (!vibrating) {
      if (!solve_thermal(P, kin, u, false, stats, flag, why))
        throw gw::Error("steady solver: " + why + " (" + describe(prm) + ")");
    } else {
      // Vibrating wall: the wall temperature Tw solves q_wall(Tw) = J_in(Tw) (5.29). q_wall grows
      // with Tw (more dissipation in a hotter bed) while J_in = n_w u^2 sqrt(2 m Tw) falls
      // (n_w ~ 1/Tw), so f(ln Tw) = ln q_wall - ln J_in is increasing: bracket it, then Illinois
      // false position with thermal-wall solves, then one coupled Newton solve with Tw unknown.
      Problem PJ = make_problem(prm, true);
      auto mismatch = [&](double lnTw, bool warm) {
        P.prm.T0 = std::exp(lnTw);
        if (!solve_thermal(P, kin, u, warm, stats, flag, why)) {
          std::ostringstream os;
          os << "steady solver: vibrating wall: thermal solve at trial wall temperature " << P.prm.T0
             << " failed: " << why << " (" << describe(prm) << ")";
          throw gw::Error(os.str());
        }
        std::vector<double> q, G, S;
        P.fluxes(u.data(), q, G, S);
        ++stats.continuation_steps;
        const double fx = std::log(q[P.M]) - std::log(PJ.injection(P.prm.T0));
        gw::log::debug("vibrating wall: Tw = {} q_wall = {} J_in = {}", P.prm.T0, q[P.M], PJ.injection(P.prm.T0));
        if (!std::isfinite(fx)) {
          std::ostringstream os;
          os << "steady solver: vibrating wall: flux balance not finite at trial wall temperature " << P.prm.T0
             << " (q_wall = " << q[P.M] << ", J_in = " << PJ.injection(P.prm.T0) << "; " << describe(prm) << ")";
          throw gw::Error(os.str());
        }
        return fx;
      };
      double x0 = std::log(std::max(prm.mass * prm.wall_velocity * prm.wall_velocity, 1e-6));
      double f0 = mismatch(x0, false);
      double x1 = x0 + (f0 < 0.0 ? 1.0 : -1.0), f1 = mismatch(x1, false);
      const double x_min = std::log(1e-30 * P.mg * prm.diameter), x_max = std::log(1e30 * P.mg * prm.diameter);
      for (int k = 0; f0 * f1 > 0.0; ++k) {
        if (x1 < x_min || x1 > x_max || k > 200) {
          std::ostringstream os;
          os << "steady solver: vibrating wall: no wall temperature in [1e-30, 1e30] m g d balances the injected "
                "power (5.29) and the dissipation; at Tw = "
             << std::exp(x1) << " the ratio q_wall/J_in is " << std::exp(f1)
             << (f1 > 0.0 ? " (> 1: the drive cannot fluidise the bed; increase wall_velocity)" : "") << " ("
             << describe(prm) << ")";
          throw gw::Error(os.str());
        }
        x0 = x1;
        f0 = f1;
        x1 = x0 + (f0 < 0.0 ? 1.0 : -1.0) * std::pow(1.5, k + 1);
        f1 = mismatch(x1, false);
      }
      double xa = x0, fa = f0, xb = x1, fb = f1, x = x1;
      int side = 0;
      for (int it = 0; it < 200; ++it) {
        x = (xa * fb - xb * fa) / (fb - fa);
        const double fx = mismatch(x, true);
        if (std::abs(fx) < 1e-12 || std::abs(xb - xa) < 1e-14) break;
        if (fx * fb > 0.0) {
          xb = x;
          fb = fx;
          if (side == -1) fa *= 0.5;
          side = -1;
        } else {
          xa = x;
          fa = fx;
          if (side == 1) fb *= 0.5;
          side = 1;
        }
      }
      PV = std::make_unique<Problem>(std::move(PJ));
      std::vector<double> uv = u;
      PV->Tref = P.Tref;
      uv.push_back(0.0);
      Kinsol kv(*PV);
      long its = 0;
      // The Illinois iterate already balances the wall flux to ~1e-11 relative; the coupled
      // Newton solve polishes it to `tolerance`. Where round-off in the fluxes keeps the line
      // search from improving further, the unpolished state is kept if its coupled residual is
      // below kVibratingAccept; anything worse is a failure.
      constexpr double kVibratingAccept = 1e-10;
      const std::vector<double> uv0 = uv;
      const double res0 = max_abs_residual(*PV, uv0);
      flag = kv.solve(uv, its);
      stats.newton_iterations += its;
      const double res1 = flag < 0 ? std::numeric_limits<double>::infinity() : max_abs_residual(*PV, uv);
      if (res1 <= prm.tolerance * 10.0) {
        u = uv;
      } else if (std::min(res0, res1) <= kVibratingAccept) {
        u = res1 < res0 ? uv : uv0;
        accept = kVibratingAccept;
        gw::log::debug("vibrating wall: polish stopped at residual {} ({})", std::min(res0, res1), flag_name(flag));
      } else {
        std::ostringstream os;
        os << "steady solver: vibrating wall: coupled Newton solve failed (residual " << std::min(res0, res1)
           << "): " << flag_name(flag) << " " << kv.last_error() << " (" << describe(prm) << ")";
        throw gw::Error(os.str());
      }
    }
  }
  if (PV) {
    const std::int64_t ev = P.evaluations, jv = P.jacobians;
    P = std::move(*PV);
    P.evaluations += ev;
    P.jacobians += jv;
  }
  stats.residual_norm = max_abs_residual(P, u);
  if (!(stats.residual_norm <= accept)) {
    std::ostringstream os;
    os << "steady solver: final residual " << stats.residual_norm << " above tolerance (" << describe(prm) << ")";
    throw gw::Error(os.str());
  }
  stats.kinsol_flag = flag_name(flag);

  // ------------------------------------------------ assemble --------------------------------------
  SteadySolution sol;
  sol.params = prm;
  sol.closure_ = P.closure;
  const Closure& c = *P.closure;
  const int M = P.M;
  std::vector<double> q, G, S;
  P.fluxes(u.data(), q, G, S);
  stats.residual_evaluations = P.evaluations;
  stats.jacobian_evaluations = P.jacobians;
  sol.sigma_faces = P.sf;
  sol.heat_flux_faces = q;
  sol.wall_temperature = P.wall_T(u.data());
  sol.wall_pressure = P.mg * P.N;
  sol.wall_density = c.density_from_pressure(sol.wall_pressure, sol.wall_temperature).n;
  sol.wall_heat_flux = q[M];
  sol.total_dissipation = 0.0;
  for (double s : S) sol.total_dissipation += s;

  sol.node_sigma_ = P.sc;
  sol.node_sigma_.push_back(P.N);
  sol.node_T_.resize(M + 1);
  for (int i = 0; i < M; ++i) sol.node_T_[i] = P.temp(u[i]);
  sol.node_T_[M] = sol.wall_temperature;
  // Heights of the nodes, integrated from the wall (z = 0) upward.
  sol.node_z_.assign(M + 1, 0.0);
  for (int k = M - 1; k >= 0; --k) {
    sol.node_z_[k] = sol.node_z_[k + 1];  // placeholder so z_of_sigma can use node k + 1
    sol.node_z_[k] = sol.z_of_sigma(sol.node_sigma_[k]);
  }

  sol.bed_height_ = sol.z_of_sigma(kTailFraction * P.N);
  sol.sigma = P.sc;
  sol.z.assign(sol.node_z_.begin(), sol.node_z_.begin() + M);
  const double v = c.packing_fraction(1.0);
  for (int i = 0; i < M; ++i) {
    const double T = sol.node_T_[i];
    const Density rho = c.density_from_pressure(P.mg * P.sc[i], T);
    sol.T.push_back(T);
    sol.n.push_back(rho.n);
    sol.phi.push_back(rho.n * v);
    sol.p.push_back(P.mg * P.sc[i]);
    sol.nT.push_back(rho.n * T);
    sol.heat_flux.push_back(0.5 * (q[i] + q[i + 1]));
    sol.dissipation.push_back(c.dissipation(rho, T).value);
    sol.sound_speed.push_back(std::sqrt(c.sound_speed_squared(rho, T).value));
    sol.mach.push_back(0.0);  // static steady state: u = 0
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  sol.stats = stats;
  return sol;
}

// ======================================= solution queries ========================================

double SteadySolution::temperature_of_sigma(double s) const {
  const auto& ns = node_sigma_;
  if (s <= ns.front()) return node_T_.front();
  if (s >= ns.back()) return node_T_.back();
  const auto it = std::upper_bound(ns.begin(), ns.end(), s);
  const std::size_t k = static_cast<std::size_t>(it - ns.begin()) - 1;
  const double w = (s - ns[k]) / (ns[k + 1] - ns[k]);
  return (1.0 - w) * node_T_[k] + w * node_T_[k + 1];
}

double SteadySolution::z_of_sigma(double s) const {
  const Closure& c = *closure_;
  const double mg = params.mass * params.gravity;
  const auto& ns = node_sigma_;
  if (s <= 0.0) return std::numeric_limits<double>::infinity();
  if (s >= ns.back()) return 0.0;
  if (s < ns.front()) {
    // Isothermal atmosphere at T_top: z = z_0 + (Tx/(m g)) [G(n_0) - G(n)], exact.
    const double Tx = node_T_.front();
    const double G0 = c.chemical_potential(c.density_from_pressure(mg * ns.front(), Tx)).value;
    const double G = c.chemical_potential(c.density_from_pressure(mg * s, Tx)).value;
    return node_z_.front() + Tx / mg * (G0 - G);
  }
  const auto it = std::upper_bound(ns.begin(), ns.end(), s);
  const std::size_t k1 = static_cast<std::size_t>(it - ns.begin());  // s < ns[k1]
  const double a = s, b = ns[k1];
  // z(a) - z(b) = int_a^b dsigma/n.  With dp/n = Tx dG + Z dT and Tb a constant:
  //   = (Tb/(m g)) [G(b) - G(a)] + int_a^b [(1/n)(1 - Tb/Tx) + Tb Z Tx'/(m g Tx)] dsigma,
  // exact for isothermal pieces and smooth near the dilute top. Tx' is the piece slope.
  const double Tb = temperature_of_sigma(b);
  const double slope = (node_T_[k1] - node_T_[k1 - 1]) / (ns[k1] - ns[k1 - 1]);
  const double Ga = c.chemical_potential(c.density_from_pressure(mg * a, temperature_of_sigma(a))).value;
  const double Gb = c.chemical_potential(c.density_from_pressure(mg * b, Tb)).value;
  double corr = 0.0;
  if (slope != 0.0) {
    for (int j = 0; j < 8; ++j) {
      const double sj = 0.5 * (a + b) + 0.5 * (b - a) * kGLx[j];
      const double Tx = temperature_of_sigma(sj);
      const Density rho = c.density_from_pressure(mg * sj, Tx);
      const double Z = c.compressibility(rho).value;
      corr += kGLw[j] * ((1.0 / rho.n) * (1.0 - Tb / Tx) + Tb * Z * slope / (mg * Tx));
    }
    corr *= 0.5 * (b - a);
  }
  return node_z_[k1] + Tb / mg * (Gb - Ga) + corr;
}

double SteadySolution::sigma_of_z(double zz) const {
  const Closure& c = *closure_;
  const double mg = params.mass * params.gravity;
  const auto& ns = node_sigma_;
  if (zz <= 0.0) return ns.back();
  if (zz >= bed_height_) return 0.0;
  auto dzds = [&](double s) { return -1.0 / c.density_from_pressure(mg * s, temperature_of_sigma(s)).n; };
  double lo, hi;  // sigma bracket, z(lo) >= zz >= z(hi)
  if (zz >= node_z_.front()) {
    // Atmosphere: Newton in ln sigma, z nearly linear in ln sigma there.
    hi = ns.front();
    lo = hi;
    double zlo = node_z_.front();
    while (zlo < zz) {
      lo = std::max(lo * 1e-3, kTailFraction * params.filling);
      zlo = z_of_sigma(lo);
      if (lo == kTailFraction * params.filling) break;
    }
    double x = std::log(lo), xlo = std::log(lo), xhi = std::log(hi);
    for (int it = 0; it < 200; ++it) {
      const double s = std::exp(x);
      const double f = z_of_sigma(s) - zz;
      if (f > 0.0) xlo = x; else xhi = x;
      const double df = s * dzds(s);
      double xn = x - f / df;
      if (!(xn > xlo && xn < xhi)) xn = 0.5 * (xlo + xhi);
      if (std::abs(xn - x) < 1e-15 * std::max(1.0, std::abs(x)) || xhi - xlo < 1e-15 * std::abs(x)) {
        x = xn;
        break;
      }
      x = xn;
    }
    return std::exp(x);
  }
  // Piece k: node_z_[k] >= zz >= node_z_[k+1] (node_z_ decreasing).
  const auto it = std::lower_bound(node_z_.begin(), node_z_.end(), zz, std::greater<double>());
  std::size_t k1 = static_cast<std::size_t>(it - node_z_.begin());  // node_z_[k1] <= zz
  if (k1 == 0) k1 = 1;
  lo = ns[k1 - 1];
  hi = ns[k1];
  double s = lo + (hi - lo) * (node_z_[k1 - 1] - zz) / (node_z_[k1 - 1] - node_z_[k1]);
  for (int iter = 0; iter < 100; ++iter) {
    const double f = z_of_sigma(s) - zz;
    if (f > 0.0) lo = s; else hi = s;
    double sn = s - f / dzds(s);
    if (!(sn > lo && sn < hi)) sn = 0.5 * (lo + hi);
    if (std::abs(sn - s) <= 1e-15 * s || hi - lo <= 1e-15 * s) {
      s = sn;
      break;
    }
    s = sn;
  }
  return s;
}

gw::fields::FieldSet SteadySolution::fields(const gw::fields::Grid& grid) const {
  if (grid.dimension() != 1) throw gw::Error("steady solution: fields() needs a 1D z grid");
  std::vector<double> sig;
  sig.reserve(grid.z_edges.size());
  for (double ze : grid.z_edges) sig.push_back(sigma_of_z(ze));
  return fields_impl(grid, sig);
}

gw::fields::FieldSet SteadySolution::fields_impl(const gw::fields::Grid& grid, const std::vector<double>& sig) const {
  if (grid.dimension() != 1) throw gw::Error("steady solution: fields() needs a 1D z grid");
  const Closure& c = *closure_;
  const double mg = params.mass * params.gravity;
  const std::size_t nz = grid.nz();
  const double Ttop = node_T_.front();
  const double h_atm = Ttop / mg;  // atmosphere scale height (dilute)
  const double v = c.packing_fraction(1.0);

  // Heat flux q(sigma): linear between faces.
  auto q_of_sigma = [&](double s) {
    const auto& f = sigma_faces;
    if (s <= 0.0) return 0.0;
    if (s >= f.back()) return heat_flux_faces.back();
    const auto it = std::upper_bound(f.begin(), f.end(), s);
    const std::size_t k = static_cast<std::size_t>(it - f.begin()) - 1;
    const double w = (s - f[k]) / (f[k + 1] - f[k]);
    return (1.0 - w) * heat_flux_faces[k] + w * heat_flux_faces[k + 1];
  };
  // int Tx dsigma on [sa, sb]: Tx is piecewise linear in sigma between the nodes -> exact trapezoids.
  auto int_T_dsigma = [&](double sa, double sb) {
    if (sb <= sa) return 0.0;
    std::vector<double> pts{sa};
    for (double s : node_sigma_)
      if (s > sa && s < sb) pts.push_back(s);
    pts.push_back(sb);
    double acc = 0.0;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i)
      acc += 0.5 * (temperature_of_sigma(pts[i]) + temperature_of_sigma(pts[i + 1])) * (pts[i + 1] - pts[i]);
    return acc;
  };

  std::vector<double> vn(nz), vphi(nz), vT(nz), vnT(nz), vp(nz), vq(nz), vI(nz), vc(nz), vM(nz, 0.0);
  for (std::size_t j = 0; j < nz; ++j) {
    const double za = grid.z_edges[j], zb = grid.z_edges[j + 1], dz = zb - za;
    const double sa = sig[j], sb = sig[j + 1];  // sa >= sb
    const double mass = sa - sb;
    vn[j] = mass / dz;
    vphi[j] = v * vn[j];
    const double energy = int_T_dsigma(sb, sa);
    vnT[j] = energy / dz;
    vT[j] = mass > 0.0 ? energy / mass : temperature_of_sigma(sa);
    // Volume averages of p, q, I, c. Below the top node (sigma >= sigma_0) integrate in sigma,
    // int X dz = int X/n dsigma, over pieces split at the nodes (smooth, and exact in z even when
    // a cold bed is thinner than the ulp of z); in the atmosphere above it integrate in z with
    // pieces of half a scale height (exponential decay) up to 100 scale heights.
    double ap = 0, aq = 0, aI = 0, ac = 0;
    auto accumulate = [&](double s, double w_dz) {
      const double Tx = temperature_of_sigma(s);
      const Density rho = c.density_from_pressure(mg * s, Tx);
      ap += w_dz * mg * s;
      aq += w_dz * q_of_sigma(s);
      aI += w_dz * (rho.n > 0.0 ? c.dissipation(rho, Tx).value : 0.0);
      ac += w_dz * std::sqrt(c.sound_speed_squared(rho, Tx).value);
    };
    const double s0 = node_sigma_.front(), z0 = node_z_.front();
    if (sa > s0) {
      const double lo = std::max(sb, s0), hi = sa;
      std::vector<double> br{lo};
      for (double sn : node_sigma_)
        if (sn > lo && sn < hi) br.push_back(sn);
      br.push_back(hi);
      for (std::size_t i = 0; i + 1 < br.size(); ++i) {
        const double a = br[i], b = br[i + 1];
        for (int g = 0; g < 8; ++g) {
          const double sg = 0.5 * (a + b) + 0.5 * (b - a) * kGLx[g];
          const double n_g = c.density_from_pressure(mg * sg, temperature_of_sigma(sg)).n;
          accumulate(sg, 0.5 * (b - a) * kGLw[g] / n_g);
        }
      }
    }
    if (zb > z0) {
      std::vector<double> br{std::max(za, z0)};
      for (int k = 1; k <= 200; ++k) {  // index-stepped: h_atm may be far below the ulp of z
        const double zc = z0 + 0.5 * k * h_atm;
        if (zc >= zb) break;
        if (zc > br.front()) br.push_back(zc);
      }
      br.push_back(zb);
      for (std::size_t i = 0; i + 1 < br.size(); ++i) {
        const double a = br[i], b = br[i + 1];
        if (b <= a) continue;
        for (int g = 0; g < 8; ++g) accumulate(sigma_of_z(0.5 * (a + b) + 0.5 * (b - a) * kGLx[g]), 0.5 * (b - a) * kGLw[g]);
      }
    }
    vp[j] = ap / dz;
    vq[j] = aq / dz;
    vI[j] = aI / dz;
    vc[j] = ac / dz;
  }

  gw::fields::FieldSet fs;
  fs.grid = grid;
  fs.provenance.source = "continuum";
  fs.provenance.program = "gw::continuum::solve_steady";
  detail::add_column_fields(fs, params.dimension,
                            {std::move(vn), std::move(vphi), std::move(vT), std::move(vnT), std::move(vp),
                             std::move(vq), std::move(vI), std::move(vc), std::nullopt, std::move(vM)},
                            {"cell average of n Tx", "cell average of p = m g sigma",
                             "|u|/c; zero in the static steady state"});

  auto& md = fs.metadata;
  md["solver"] = std::string("steady (KINSOL Newton, banded DQ Jacobian, line search)");
  detail::put_column_parameters(md, params);
  md["bottom_wall"] = std::string(params.bottom == BottomWall::thermal            ? "thermal"
                                  : params.bottom == BottomWall::temperature_jump ? "temperature-jump"
                                  : params.bottom == BottomWall::vibrating        ? "vibrating"
                                                                                  : "moving floor (period-averaged)");
  if (params.bottom == BottomWall::moving_floor) {
    md["floor_shape"] = std::string(params.floor.shape == FloorShape::sine ? "sine" : "biparabolic");
    md["floor_amplitude"] = params.floor.amplitude;
    md["floor_frequency"] = params.floor.frequency;
    md["floor_restitution"] = params.floor.restitution;
  } else if (params.bottom != BottomWall::vibrating) {
    md["T0"] = params.T0;
  } else {
    md["wall_velocity"] = params.wall_velocity;
  }
  if (params.bottom == BottomWall::temperature_jump) md["jump_coefficient"] = params.jump_coefficient;
  md["temperature_convention"] = std::string("per degree of freedom: Tx = m <|v-u|^2> / D");
  md["newton_iterations"] = stats.newton_iterations;
  md["residual_evaluations"] = stats.residual_evaluations;
  md["jacobian_evaluations"] = stats.jacobian_evaluations;
  md["continuation_steps"] = stats.continuation_steps;
  md["failed_attempts"] = stats.failed_attempts;
  md["residual_norm"] = stats.residual_norm;
  md["kinsol_flag"] = stats.kinsol_flag;
  md["solve_seconds"] = stats.seconds;
  md["wall_temperature"] = wall_temperature;
  md["wall_density"] = wall_density;
  md["wall_pressure"] = wall_pressure;
  md["wall_heat_flux"] = wall_heat_flux;
  md["total_dissipation"] = total_dissipation;
  md["top_temperature"] = top_temperature();
  md["bed_height"] = bed_height_;
  return fs;
}

namespace detail {

double steady_jacobian_mismatch(const SteadyParams& params, const std::vector<double>& u, double step) {
  validate(params);
  if (params.bottom == BottomWall::vibrating || params.bottom == BottomWall::moving_floor)
    throw gw::InputError("steady_jacobian_mismatch: no analytic Jacobian for a flux wall (vibrating, moving floor)");
  Problem P = make_problem(params, false);
  P.Tref = params.T0;
  const int n = P.unknowns();
  if (static_cast<int>(u.size()) != n) throw gw::InputError("steady_jacobian_mismatch: u has the wrong size");
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw gw::Error("steady_jacobian_mismatch: SUNContext_Create failed");
  const int lower = P.lower_band();
  SUNMatrix J = SUNBandMatrix(n, 1, lower, ctx);
  const bool ok = P.jacobian(u.data(), J);
  std::vector<std::vector<double>> fd(n, std::vector<double>(n, 0.0));
  std::vector<double> up = u, Rp(n), Rm(n);
  bool ok_fd = true;
  for (int j = 0; j < n; ++j) {
    up[j] = u[j] + step;
    ok_fd = ok_fd && P.residual(up.data(), Rp.data());
    up[j] = u[j] - step;
    ok_fd = ok_fd && P.residual(up.data(), Rm.data());
    up[j] = u[j];
    for (int i = 0; i < n; ++i) fd[i][j] = (Rp[i] - Rm[i]) / (2.0 * step);
  }
  double worst = 0.0;
  for (int i = 0; ok && ok_fd && i < n; ++i) {
    double scale = 0.0;
    for (int j = std::max(0, i - lower); j <= std::min(n - 1, i + 1); ++j)
      scale = std::max(scale, std::abs(SM_ELEMENT_B(J, i, j)));
    for (int j = 0; j < n; ++j) {
      const double a = (j >= i - lower && j <= i + 1) ? SM_ELEMENT_B(J, i, j) : 0.0;
      worst = std::max(worst, std::abs(a - fd[i][j]) / scale);
    }
  }
  SUNMatDestroy(J);
  SUNContext_Free(&ctx);
  if (!ok || !ok_fd) throw gw::Error("steady_jacobian_mismatch: Jacobian or residual not finite at u");
  return worst;
}

}  // namespace detail

gw::fields::FieldSet SteadySolution::native_fields() const {
  gw::fields::Grid g;
  std::vector<double> sig;
  const std::size_t M = sigma_faces.size() - 1;
  for (std::size_t k = M; k >= 1; --k) {
    g.z_edges.push_back(k == M ? 0.0 : z_of_sigma(sigma_faces[k]));
    sig.push_back(sigma_faces[k]);
  }
  const double mg = params.mass * params.gravity;
  g.z_edges.push_back(g.z_edges.back() + 30.0 * top_temperature() / mg);
  sig.push_back(sigma_of_z(g.z_edges.back()));
  return fields_impl(g, sig);
}

}  // namespace gw::continuum
