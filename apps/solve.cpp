// solve: the continuum side of a case alone, one field file per closure set.
//
//   solve --case leidenfrost                 # native grid of the steady solver
//   solve --case leidenfrost --bin 1         # cell averages on a uniform grid of 1 d bins
#include <cmath>
#include <iostream>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/output_lock.hpp"
#include "gw/common/provenance.hpp"
#include "gw/compare/setup.hpp"
#include "gw/config/cli.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/fields/field_set.hpp"

int main(int argc, char** argv) {
  gw::fields::quiet_hdf5_errors();  // our messages name the file; the library stack buries them
  CLI::App app{"Solve the steady 1D granular hydrodynamics of a case for each of its closure sets.", "solve"};
  gw::config::CommonOptions common;
  common.case_name = "leidenfrost";
  gw::config::add_common_options(app, common);
  double bin = 0.0;
  app.add_option("--bin", bin, "write cell averages on a uniform grid of this spacing (0 = native grid)")
      ->check(gw::config::non_negative_number());

  return gw::config::run_main(app, argc, argv, [&]() -> int {
    const auto c = common.load_case();
    const std::filesystem::path dir = std::filesystem::path(common.output) / c.info.name;
    gw::ensure_writable_directory(dir);
    const gw::OutputLock lock(dir);
    for (const auto& closure : c.continuum.closures) {
      const auto sol = gw::continuum::solve_steady(gw::compare::steady_params(c, closure));
      gw::fields::FieldSet fs;
      if (bin > 0) {
        const double top = sol.z_of_sigma(1e-5 * sol.sigma_faces.back());
        // A grid far finer than the solution's own (a few hundred cells) is a typo, and a huge
        // one would end in std::bad_alloc: refuse it.
        constexpr double kMaxBins = 1e6;
        if (!(std::ceil(top / bin) <= kMaxBins))
          throw gw::InputError(fmt::format("--bin {:g}: {:.3g} bins over the bed's height {:.4g} (at most {:g})", bin,
                                           std::ceil(top / bin), top, kMaxBins));
        const auto cells = static_cast<std::size_t>(std::ceil(top / bin));
        fs = sol.fields(gw::fields::Grid::uniform_1d(0.0, static_cast<double>(cells) * bin, cells));
      } else {
        fs = sol.native_fields();
      }
      fs.provenance = gw::make_provenance("continuum", "solve");
      fs.provenance.case_name = c.info.name;
      fs.provenance.case_toml = gw::config::to_toml(c);
      fs.provenance.seed = c.run.seed;
      fs.provenance.command_line = gw::join_command_line(argc, argv);
      const auto file = dir / ("continuum-" + closure + ".h5");
      gw::fields::write(fs, file.string());
      std::cout << fmt::format("{}: closure {}: n(0) = {:.6g}, T(top) = {:.6g}, wall heat flux = {:.6g}, "
                               "{} Newton iterations, {:.3g} s -> {}\n",
                               c.info.name, closure, sol.wall_density, sol.top_temperature(),
                               sol.wall_heat_flux, sol.stats.newton_iterations, sol.stats.seconds,
                               file.string());
    }
    return 0;
  });
}
