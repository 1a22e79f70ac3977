// Full-length validation runs (ctest -L long): larger systems and 4x the statistics of the CI
// equation-of-state checks (finite-size effects and the EOS accuracy itself become visible).
#include <gtest/gtest.h>

#include <cstdio>

#include "eos_runs.hpp"
#include "time_origin.hpp"

using namespace gw::particles;
using namespace gw::particles::test;

TEST(EquationOfStateLong, CarnahanStarling3D) {
  for (double phi : {0.1, 0.3, 0.45}) check_eos<3>(phi, 4000, 4e6);
}
TEST(EquationOfStateLong, Henderson2D) {
  for (double phi : {0.1, 0.3, 0.45}) check_eos<2>(phi, 4000, 4e6);
}

// The elastic-atmosphere column run for real to t = 1e6 (about 5.5e8 events, 3 minutes): the
// numerical repairs stay below 1e-6 per event in every decade of time, as at the start.
TEST(TimeOriginLong, RepairsStayRareToOneMillion) {
  auto p = elastic_atmosphere();
  Simulation<2> sim(p, perturbed_lattice(p, 60, 0.3, 30.0));
  std::uint64_t events = 0, fixed = 0;
  for (const double t : {1e3, 1e4, 1e5, 1e6}) {
    sim.run_until(t);
    const auto& st = sim.stats();
    const double rate = static_cast<double>(repairs(st) - fixed) / static_cast<double>(st.events - events);
    std::printf("up to t = %.0e: %llu events, %llu repairs, %.3g per event\n", t,
                static_cast<unsigned long long>(st.events - events),
                static_cast<unsigned long long>(repairs(st) - fixed), rate);
    EXPECT_LT(rate, 1e-6) << "up to t = " << t;
    events = st.events;
    fixed = repairs(st);
  }
}
