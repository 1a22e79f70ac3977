// Full-length validation runs (ctest -L long).
#include <gtest/gtest.h>

#include "eos_runs.hpp"

using namespace gw::particles::test;

TEST(EquationOfStateLong, CarnahanStarling3D) {
  for (double phi : {0.1, 0.3, 0.45}) check_eos<3>(phi, 2000, 2e6);
}
TEST(EquationOfStateLong, Henderson2D) {
  for (double phi : {0.1, 0.3, 0.45}) check_eos<2>(phi, 2000, 2e6);
}
