#include "gw/coarsegrain/h5md.hpp"

#include <vector>

#include "gw/common/error.hpp"
#include "gw/fields/h5md.hpp"

namespace gw::coarsegrain {

template <int D>
std::int64_t feed_h5md(const std::string& path, particles::Observer<D>& obs, const H5mdOptions& opt) {
  if (opt.stride < 1 || opt.first_frame < 0) throw InputError(path + ": stride must be >= 1 and first_frame >= 0");
  const fields::h5md::Reader r(path, opt.particles_group);
  const auto dims = r.shape("position", D);
  if (r.shape("velocity", D) != dims) throw InputError(path + ": position and velocity shapes differ");
  const auto F = static_cast<std::size_t>(dims[0]), N = static_cast<std::size_t>(dims[1]);
  const std::vector<double> time = r.times("position");
  if (time.size() != F)
    throw InputError(path + ": position/time has " + std::to_string(time.size()) + " entries for " +
                     std::to_string(F) + " frames");
  const fields::h5md::Box box = r.box(D);
  const std::vector<double> phase = r.observable("drive_phase", F);
  const std::vector<double> floor = r.observable("floor_z", F);

  particles::Snapshot<D> s;
  for (std::size_t a = 0; a < static_cast<std::size_t>(D); ++a) {
    s.box.lo[a] = box.offset[a];
    s.box.hi[a] = box.offset[a] + box.edges[a];
    s.box.periodic[a] = box.boundary[a] == "periodic";
  }
  s.box.gravity = opt.gravity;
  // The snapshot views these arrays (as the engine's views its own): they live through the loop.
  const std::vector<double> mass = r.per_particle("mass", N).value_or(std::vector<double>(N, opt.mass));
  const std::vector<double> diameter = r.per_particle("diameter", N).value_or(std::vector<double>(N, opt.diameter));
  s.mass = mass;
  s.diameter = diameter;
  std::vector<particles::Vec<D>> P(N), V(N);
  std::int64_t fed = 0;
  for (auto f = static_cast<std::size_t>(opt.first_frame); f < F; f += static_cast<std::size_t>(opt.stride)) {
    const std::vector<double> x = r.frame("position", static_cast<long>(f), D);
    const std::vector<double> v = r.frame("velocity", static_cast<long>(f), D);
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t a = 0; a < static_cast<std::size_t>(D); ++a) {
        P[i][a] = x[i * D + a];
        V[i][a] = v[i * D + a];
      }
    s.time = time[f];
    s.position = P;
    s.velocity = V;
    s.drive_phase = phase.empty() ? 0.0 : phase[f];
    s.box.floor_z = floor.empty() ? s.box.lo[D - 1] : floor[f];
    obs.on_sample(s);
    ++fed;
  }
  return fed;
}

template std::int64_t feed_h5md<2>(const std::string&, particles::Observer<2>&, const H5mdOptions&);
template std::int64_t feed_h5md<3>(const std::string&, particles::Observer<3>&, const H5mdOptions&);

}  // namespace gw::coarsegrain
