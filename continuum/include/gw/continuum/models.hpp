#pragma once
// The continuum's bottom-wall conditions as a model registry (gw/common/model.hpp). A case's
// drive selects the row: a thermal drive the "thermal" wall (or, with continuum.wall =
// "temperature-jump", the "temperature-jump" one), a vibration drive the "vibrating" one. (The
// closure sets have their registry in gw/continuum/closure.hpp.)
#include <functional>
#include <string>

#include "gw/common/model.hpp"
#include "gw/continuum/steady.hpp"

namespace gw::continuum {

/// Sets the bottom-wall part of the steady parameters from the row's values (case units).
using BottomWallFactory = std::function<void(const model::Values&, SteadyParams&)>;
model::Registry<BottomWallFactory>& bottom_walls();

/// The moving floor of a vibration drive through its row, moving-floor-<shape> (shape "sine" or
/// "biparabolic", the particle engine's drive.shape names): amplitude A, angular frequency w,
/// restitution of particle-floor collisions. gw::InputError names an unknown shape.
void set_moving_floor(SteadyParams& s, const std::string& shape, double amplitude, double frequency,
                      double floor_restitution);

}  // namespace gw::continuum
