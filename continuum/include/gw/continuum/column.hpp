#pragma once
// What the steady and the dynamic solver both return about the solved column: the native profiles
// and the wall/bed balances. Each solution class says in which order its native arrays run.
#include <memory>
#include <vector>

#include "gw/continuum/closure.hpp"

namespace gw::continuum {

struct ColumnProfile {
  std::vector<double> sigma_faces;  // M + 1 mass coordinate of the faces (0 at the top, N at the wall)
  /// Cell values; the order (top to wall or wall to top) is the solution class's.
  std::vector<double> sigma, z, n, phi, T, p, nT, heat_flux, dissipation, sound_speed, mach;
  double wall_heat_flux = 0.0;     // q into the bed at the wall
  double total_dissipation = 0.0;  // sum over cells of int I dz (= wall heat flux when steady)

  const Closure& closure() const { return *closure_; }

  std::shared_ptr<const Closure> closure_;
};

}  // namespace gw::continuum
