// consumer CASE_FILE: loads a case through the installed config library and solves its steady
// continuum bed with the installed continuum library; prints the density and temperature at the wall.
#include <cstdio>
#include <exception>

#include "gw/compare/setup.hpp"
#include "gw/config/case.hpp"
#include "gw/continuum/steady.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  try {
    const auto c = gw::config::load_case(argv[1]);
    const auto sol = gw::continuum::solve_steady(gw::compare::steady_params(c, c.continuum.closures.front()));
    std::printf("%s: wall density %.6g, wall temperature %.6g\n", c.info.name.c_str(), sol.wall_density,
                sol.wall_temperature);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
