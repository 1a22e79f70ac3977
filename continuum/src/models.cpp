#include "gw/continuum/models.hpp"

#include <string>
#include <utility>

namespace gw::continuum {

namespace {

model::Registry<BottomWallFactory> make_bottom_walls() {
  model::Registry<BottomWallFactory> r("continuum bottom wall", "drive.type");
  r.add({"thermal", "the gas takes the wall temperature, T(0) = T0 (thesis ch. 6)", "docs/models/bottom-walls/thermal.md",
         {model::parameter("T0", model::energy, model::positive(), "wall temperature")},
         [](const model::Values& v, SteadyParams& s) {
           s.bottom = BottomWall::thermal;
           s.T0 = v.at("T0");
         }});
  r.add({"temperature-jump",
         "a thermal wall at T0 with the kinetic temperature jump of its Knudsen layer, T(0) = T0 + c ell dT/dz "
         "(Smoluchowski; c = 2.127 for hard spheres at a diffuse wall, Sone, Ohwada and Aoki 1989; ell the Enskog "
         "mean free path at the wall)",
         "docs/models/bottom-walls/temperature-jump.md",
         {model::parameter("T0", model::energy, model::positive(), "wall temperature")},
         [](const model::Values& v, SteadyParams& s) {
           s.bottom = BottomWall::temperature_jump;
           s.T0 = v.at("T0");
           s.jump_coefficient = kTemperatureJumpCoefficient;
         }});
  r.add({"vibrating",
         "energy flux of a wall vibrating at velocity amplitude u = A w into the gas at the wall, eq. (5.29)",
         "docs/models/bottom-walls/vibrating.md",
         {model::parameter("wall_velocity", model::velocity, model::positive(), "velocity amplitude u = A w of the floor")},
         [](const model::Values& v, SteadyParams& s) {
           s.bottom = BottomWall::vibrating;
           s.wall_velocity = v.at("wall_velocity");
         }});
  // A floor moving with the drive: the dynamic solver takes the particle-floor collision fluxes at
  // each instant, the steady solver their period average (gw/continuum/floor.hpp).
  for (const auto& [name, shape] : {std::pair{"moving-floor-sine", FloorShape::sine},
                                    std::pair{"moving-floor-biparabolic", FloorShape::biparabolic}}) {
    r.add({name,
           std::string("floor moving as the drive (") + (shape == FloorShape::sine ? "sine" : "bi-parabolic") +
               "); collision fluxes of a half-Maxwellian gas on the moving floor",
           std::string("docs/models/bottom-walls/") + name + ".md",
           {model::parameter("amplitude", model::length, model::positive(), "floor amplitude A"),
            model::parameter("frequency", model::Dimensions{0, 0, -1}, model::positive(), "angular frequency w"),
            model::parameter("floor_restitution", model::dimensionless, model::Range{0.0, 1.0, true, false},
                             "restitution of particle-floor collisions, relative to the floor")},
           [shape](const model::Values& v, SteadyParams& s) {
             s.bottom = BottomWall::moving_floor;
             s.floor = FloorDrive{shape, v.at("amplitude"), v.at("frequency"), v.at("floor_restitution")};
             s.wall_velocity = s.floor.velocity_amplitude();  // the velocity scale (start of the wall-temperature search)
           }});
  }
  return r;
}

}  // namespace

model::Registry<BottomWallFactory>& bottom_walls() {
  static model::Registry<BottomWallFactory> r = make_bottom_walls();
  return r;
}

void set_moving_floor(SteadyParams& s, const std::string& shape, double amplitude, double frequency,
                      double floor_restitution) {
  bottom_walls()
      .at("moving-floor-" + shape)
      .make({{"amplitude", amplitude}, {"frequency", frequency}, {"floor_restitution", floor_restitution}}, s);
}

}  // namespace gw::continuum
