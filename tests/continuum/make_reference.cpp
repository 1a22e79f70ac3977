// Regenerates data/reference/continuum/rivas2015_leidenfrost.txt (run from the repository root or
// pass the output path). Deliberate use only: the regression test compares against this file.
#include <cstdio>
#include <exception>

#include "gw/common/atomic_file.hpp"
#include "regression_reference.hpp"

int main(int argc, char** argv) {
  namespace rg = gw::continuum::regression;
  const std::string path = argc > 1 ? argv[1] : rg::kReferencePath;
  try {
    std::vector<gw::continuum::SteadySolution> sols;
    for (double T0 : rg::kTemperatures) sols.push_back(gw::continuum::solve_steady(rg::params(T0)));
    gw::write_text_atomically(path, rg::format(sols));
    std::printf("wrote %s\n", path.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "continuum_make_reference: %s\n", e.what());
    return 1;
  }
  return 0;
}
