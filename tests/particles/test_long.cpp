// Full-length validation runs (ctest -L long): larger systems and 4x the statistics of the CI
// equation-of-state checks (finite-size effects and the EOS accuracy itself become visible).
#include <gtest/gtest.h>

#include "eos_runs.hpp"

using namespace gw::particles::test;

TEST(EquationOfStateLong, CarnahanStarling3D) {
  for (double phi : {0.1, 0.3, 0.45}) check_eos<3>(phi, 4000, 4e6);
}
TEST(EquationOfStateLong, Henderson2D) {
  for (double phi : {0.1, 0.3, 0.45}) check_eos<2>(phi, 4000, 4e6);
}
