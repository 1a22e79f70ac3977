#include "gw/compare/setup.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gw/common/error.hpp"
#include "gw/particles/initial_state.hpp"

namespace gw::compare {

namespace {

[[noreturn]] void unsupported(const config::Case& c, const std::string& key, std::string_view value,
                              const std::string& why) {
  throw InputError("case '" + c.info.name + "': key '" + key + "' = \"" + std::string(value) + "\": " + why);
}

particles::WallSpec lateral_wall(const config::Case& c, std::size_t axis) {
  particles::WallSpec w;
  switch (c.system.lateral_boundary.at(axis)) {
    case config::Boundary::periodic: w.kind = particles::WallKind::Periodic; break;
    case config::Boundary::elastic: w.kind = particles::WallKind::Elastic; break;
    case config::Boundary::dissipative:
      w.kind = particles::WallKind::Dissipative;
      w.restitution = c.system.wall_restitution;
      break;
  }
  return w;
}

particles::WallSpec floor_wall(const config::Case& c) {
  particles::WallSpec w;
  switch (c.drive.type) {
    case config::DriveType::thermal:
      w.kind = particles::WallKind::Thermal;
      w.temperature = c.drive.temperature;
      break;
    case config::DriveType::none:
      w.kind = c.collision.wall_restitution_floor < 1.0 ? particles::WallKind::Dissipative
                                                        : particles::WallKind::Elastic;
      w.restitution = c.collision.wall_restitution_floor;
      break;
    case config::DriveType::vibration:
      unsupported(c, "drive.type", "vibration",
                  "vibrated floors are not implemented in the particle engine yet (issue 4)");
  }
  return w;
}

}  // namespace

template <int D>
particles::SystemParams<D> particle_params(const config::Case& c) {
  if (c.system.dimension != D) throw Error("particle_params: case dimension does not match the engine");
  if (c.collision.model != config::CollisionModel::constant) {
    unsupported(c, "collision.model", config::to_string(c.collision.model),
                "only the constant-restitution model is implemented in the particle engine yet (issue 4)");
  }
  if (c.system.diameter != 1.0 || c.system.mass != 1.0) {
    unsupported(c, "system.diameter", std::to_string(c.system.diameter),
                "the particle side runs in particle units (d = m = 1); rescale the case instead");
  }
  particles::SystemParams<D> p;
  for (int a = 0; a < D - 1; ++a) {
    p.lo[a] = 0.0;
    p.hi[a] = c.system.lateral_size.at(a);
    p.walls[a][0] = p.walls[a][1] = lateral_wall(c, a);
  }
  p.lo[D - 1] = 0.0;
  p.walls[D - 1][0] = floor_wall(c);
  if (c.system.top == config::Top::open) {
    p.hi[D - 1] = std::numeric_limits<double>::infinity();
    p.walls[D - 1][1].kind = particles::WallKind::Open;
  } else {
    p.hi[D - 1] = c.system.height;
    p.walls[D - 1][1].kind = particles::WallKind::Elastic;
  }
  p.gravity = c.system.gravity;
  p.restitution = c.collision.restitution;
  p.tc = c.collision.tc;
  p.v_min = c.collision.v_min;
  p.wall_v_min = c.collision.v_min;
  p.sample_interval = c.run.sample_interval;
  p.seed = c.run.seed;
  return p;
}

template <int D>
particles::InitialState<D> initial_state(const config::Case& c, const particles::SystemParams<D>& p) {
  if (c.initial.type == config::InitialType::file) {
    unsupported(c, "initial.type", "file", "reading an initial state from H5MD is not implemented yet");
  }
  return particles::perturbed_lattice<D>(p, static_cast<std::size_t>(c.system.n_particles), c.initial.packing,
                                         c.initial.temperature);
}

continuum::ClosureParams closure_params(const config::Case& c) {
  continuum::ClosureParams cp;
  cp.dimension = c.system.dimension;
  cp.diameter = c.system.diameter;
  cp.mass = c.system.mass;
  cp.restitution = c.continuum.restitution;
  cp.prandtl = c.continuum.prandtl;
  return cp;
}

continuum::SteadyParams steady_params(const config::Case& c, const std::string& closure) {
  continuum::SteadyParams s;
  s.dimension = c.system.dimension;
  s.diameter = c.system.diameter;
  s.mass = c.system.mass;
  s.gravity = c.system.gravity;
  // N per unit base length (2D) or area (3D), from the actual particle count.
  s.filling = static_cast<double>(c.system.n_particles) / c.system.base_area();
  s.restitution = c.continuum.restitution;
  s.closure = closure;
  s.prandtl = c.continuum.prandtl;
  s.cells = c.continuum.cells;
  switch (c.drive.type) {
    case config::DriveType::thermal:
      s.bottom = continuum::BottomWall::thermal;
      s.T0 = c.drive.temperature;
      break;
    case config::DriveType::vibration:
      s.bottom = continuum::BottomWall::vibrating;
      s.wall_velocity = c.drive.amplitude * c.drive.frequency;
      break;
    case config::DriveType::none:
      unsupported(c, "drive.type", "none", "a continuum steady state needs an energy source at the floor");
  }
  return s;
}

coarsegrain::Options coarsegrain_options(const config::Case& c, double z_max, const continuum::Closure* eos) {
  coarsegrain::Options o;
  o.coordinates = coarsegrain::Coordinates::Z;
  switch (c.coarsegrain.kernel) {
    case config::Kernel::heaviside: o.kernel = coarsegrain::KernelType::Heaviside; break;
    case config::Kernel::lucy: o.kernel = coarsegrain::KernelType::Lucy; break;
    case config::Kernel::gauss: o.kernel = coarsegrain::KernelType::Gauss; break;
  }
  o.bin = c.coarsegrain.bin_width;
  o.width = c.coarsegrain.width;
  o.z_min = 0.0;
  o.z_max = z_max;
  if (c.coarsegrain.blocks > 0) {
    // A fixed number of blocks over the averaging window instead of the autocorrelation rule.
    const double samples = c.run.duration / c.run.sample_interval;
    o.block_length = std::max<std::int64_t>(1, static_cast<std::int64_t>(samples / c.coarsegrain.blocks));
  }
  if (eos) {
    o.sound_speed_squared = [eos](double n, double T) {
      if (!(n > 0) || !(T > 0) || n >= eos->n_max()) return std::numeric_limits<double>::quiet_NaN();
      return eos->sound_speed_squared(n, T).value;
    };
    o.eos_name = eos->name();
  }
  return o;
}

template particles::SystemParams<2> particle_params<2>(const config::Case&);
template particles::SystemParams<3> particle_params<3>(const config::Case&);
template particles::InitialState<2> initial_state<2>(const config::Case&, const particles::SystemParams<2>&);
template particles::InitialState<3> initial_state<3>(const config::Case&, const particles::SystemParams<3>&);

}  // namespace gw::compare
