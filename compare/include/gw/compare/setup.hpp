#pragma once
// The one place where a Case becomes module parameters (engine, coarse-graining, continuum).
// Module libraries never see a Case; keeping the mapping here keeps the dependency one-way.
#include <string>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/closure.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/particles/params.hpp"

namespace gw::compare {

/// Engine parameters for the case. Throws gw::InputError for settings the engine does not
/// support yet (naming the key), e.g. a vibrated floor or rough particles.
template <int D>
particles::SystemParams<D> particle_params(const config::Case& c);

/// The initial state: a perturbed lattice bed (or an H5MD file, not supported yet).
template <int D>
particles::InitialState<D> initial_state(const config::Case& c, const particles::SystemParams<D>& p);

/// Continuum steady-state parameters for one closure set.
continuum::SteadyParams steady_params(const config::Case& c, const std::string& closure);

/// Closure parameters (for equations of state used on the particle side too).
continuum::ClosureParams closure_params(const config::Case& c);

/// Coarse-graining onto a z profile [0, z_max] with the case's kernel, sound speed from `eos`.
coarsegrain::Options coarsegrain_options(const config::Case& c, double z_max, const continuum::Closure* eos);

}  // namespace gw::compare
