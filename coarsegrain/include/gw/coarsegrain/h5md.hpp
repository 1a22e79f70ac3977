#pragma once
// Offline mode: feed the frames of an H5MD 1.1 trajectory to any Observer (usually a
// CoarseGrainer), exactly as the engine would call on_sample during a run. Read through the
// workbench's H5MD reader (gw/fields/h5md.hpp, which gives the layout): position and velocity
// [frames][N][D] with their times, the box, optional mass and diameter (defaults below), and the
// optional observables drive_phase and floor_z.
// Collisions are not read: offline fields have zero collisional parts (metadata says so).
#include <cstdint>
#include <string>

#include "gw/particles/observer.hpp"

namespace gw::coarsegrain {

struct H5mdOptions {
  std::string particles_group = "all";
  double diameter = 1.0;  // used when /particles/<g>/diameter is absent
  double mass = 1.0;      // used when /particles/<g>/mass is absent
  double gravity = 1.0;
  std::int64_t first_frame = 0;
  std::int64_t stride = 1;
};

/// Calls obs.on_sample for frames first_frame, first_frame + stride, ...; returns the number of
/// frames fed. Throws gw::InputError naming the file and object on missing or inconsistent data.
template <int D>
std::int64_t feed_h5md(const std::string& path, particles::Observer<D>& obs,
                       const H5mdOptions& opt = {});

extern template std::int64_t feed_h5md<2>(const std::string&, particles::Observer<2>&, const H5mdOptions&);
extern template std::int64_t feed_h5md<3>(const std::string&, particles::Observer<3>&, const H5mdOptions&);

}  // namespace gw::coarsegrain
