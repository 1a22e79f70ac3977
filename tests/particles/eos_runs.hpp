#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "helpers.hpp"

namespace gw::particles::test {

/// Z = p / (n T) from the collision virial in `blocks` blocks of equal time, after melting.
/// Asserts a block standard error below 0.3% and |Z / Z_EOS - 1| < 1%.
template <int D>
void check_eos(double phi, std::size_t N, double collisions, int blocks = 20) {
  auto p = periodic_box<D>(periodic_box_side<D>(N, phi));
  p.seed = 3;
  Simulation<D> sim(p, perturbed_lattice(p, N, phi, 1.0));
  sim.run_for_events(50 * N);  // melt the lattice (~25 collisions per particle)
  const double n = double(N) / std::pow(periodic_box_side<D>(N, phi), D);
  const double T = 1.0;  // elastic: exact, perturbed_lattice rescales to T
  // Block duration from the measured collision rate of the melting run.
  const double rate = double(sim.stats().pair_collisions) / sim.time();
  const double block = collisions / blocks / rate;
  std::vector<double> Z;
  for (int b = 0; b < blocks; ++b) {
    sim.reset_pressure();
    sim.run_until(sim.time() + block);
    Z.push_back(sim.pressure().scalar() / (n * T));
  }
  double mean = 0, var = 0;
  for (double z : Z) mean += z / blocks;
  for (double z : Z) var += (z - mean) * (z - mean) / (blocks - 1);
  const double sem = std::sqrt(var / blocks);
  const double Zeos = D == 2 ? henderson_Z(phi) : carnahan_starling_Z(phi);
  EXPECT_LT(sem / mean, 0.003) << "Z = " << mean << " +- " << sem;
  EXPECT_NEAR(mean / Zeos, 1.0, 0.01) << "Z = " << mean << " +- " << sem << ", EOS " << Zeos;
  EXPECT_EQ(sim.stats().overlapped_pairs, 0u);
}

}  // namespace gw::particles::test
