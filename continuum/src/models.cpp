#include "gw/continuum/models.hpp"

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
  return r;
}

}  // namespace

model::Registry<BottomWallFactory>& bottom_walls() {
  static model::Registry<BottomWallFactory> r = make_bottom_walls();
  return r;
}

}  // namespace gw::continuum
