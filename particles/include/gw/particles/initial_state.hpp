#pragma once
// Initial conditions: a perturbed simple-cubic (square) lattice, reproducible from the seed.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gw/particles/params.hpp"

namespace gw::particles {

/// Side of a periodic cube (square) holding N unit spheres (disks) at the given packing.
template <int D>
double periodic_box_side(std::size_t N, double packing);

/// Volume of a D-sphere of diameter d.
template <int D>
double particle_volume(double d = 1.0);

/// N unit particles on a perturbed lattice with Gaussian velocities at temperature T
/// (T = m <v^2>/D exactly after rescaling; zero total momentum when every axis is periodic).
/// Without gravity the lattice fills the whole box uniformly (packing is then N v / V and the
/// argument is only checked for consistency, 0 = do not check). With gravity the lattice fills
/// the box from the floor up at the given packing: lateral spacing as close as possible to
/// (v/packing)^(1/D), vertical spacing so that the bed has exactly that packing. Throws
/// gw::InputError if the packing cannot be reached without overlaps. Random numbers: philox
/// keyed on (seed, particle index).
template <int D>
InitialState<D> perturbed_lattice(const SystemParams<D>& params, std::size_t N, double packing,
                                  double temperature);

/// Throws gw::InputError naming `source` and the first particle (by index) whose position,
/// velocity or angular velocity is not finite (NaN or infinite).
template <int D>
void require_finite(const InitialState<D>& state, const std::string& source);

}  // namespace gw::particles
