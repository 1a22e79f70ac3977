#pragma once
// Test helpers: owned particle state that hands out Snapshot views, a tiny H5MD writer, and
// small utilities shared by the coarsegrain tests.
#include <hdf5.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/particles/observer.hpp"

namespace cgtest {

template <int D>
struct State {
  std::vector<gw::particles::Vec<D>> r, v;
  std::vector<double> d, m;
  gw::particles::BoxView<D> box;
  double time = 0.0;
  double phase = 0.0;

  std::size_t size() const { return r.size(); }
  void add(const gw::particles::Vec<D>& ri, const gw::particles::Vec<D>& vi, double di = 1.0,
           double mi = 1.0) {
    r.push_back(ri);
    v.push_back(vi);
    d.push_back(di);
    m.push_back(mi);
  }
  gw::particles::Snapshot<D> snapshot() const {
    gw::particles::Snapshot<D> s;
    s.time = time;
    s.box = box;
    s.position = r;
    s.velocity = v;
    s.diameter = d;
    s.mass = m;
    s.drive_phase = phase;
    return s;
  }
};

/// Box [0, Lx] x ... with periodic horizontal directions and an open top.
template <int D>
gw::particles::BoxView<D> open_box(double L) {
  gw::particles::BoxView<D> b;
  for (int a = 0; a < D; ++a) {
    b.lo[static_cast<std::size_t>(a)] = 0.0;
    b.hi[static_cast<std::size_t>(a)] = L;
    b.periodic[static_cast<std::size_t>(a)] = a < D - 1;
  }
  b.hi[D - 1] = INFINITY;
  return b;
}

/// Random particles with centres uniform in [0, L)^(D-1) x [zlo, zhi) and Gaussian velocities.
template <int D>
State<D> random_state(std::size_t n, double L, double zlo, double zhi, std::uint64_t seed,
                      double vscale = 1.0, bool random_masses = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> G(0.0, vscale);
  State<D> s;
  s.box = open_box<D>(L);
  for (std::size_t i = 0; i < n; ++i) {
    gw::particles::Vec<D> r{}, v{};
    for (int a = 0; a < D - 1; ++a) r[static_cast<std::size_t>(a)] = L * U(rng);
    r[D - 1] = zlo + (zhi - zlo) * U(rng);
    for (auto& c : v) c = G(rng) + 0.3;
    s.add(r, v, 1.0, random_masses ? 0.5 + U(rng) : 1.0);
  }
  return s;
}

/// Writes frames as H5MD (/particles/all/{position,velocity}/{step,time,value}, box with
/// dimension, boundary, edges) the way the engine's trajectory writer is expected to.
template <int D>
void write_h5md(const std::string& path, const std::vector<State<D>>& frames) {
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hsize_t F = frames.size(), N = frames.front().size();
  auto write = [&](const std::string& name, int rank, const hsize_t* dims, const void* data,
                   hid_t type) {
    hid_t sp = H5Screate_simple(rank, dims, nullptr);
    hid_t ds = H5Dcreate2(f, name.c_str(), type, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(ds);
    H5Sclose(sp);
  };
  std::vector<double> pos, vel, time;
  std::vector<std::int64_t> step;
  for (std::size_t k = 0; k < F; ++k) {
    for (std::size_t i = 0; i < N; ++i)
      for (int a = 0; a < D; ++a) {
        pos.push_back(frames[k].r[i][static_cast<std::size_t>(a)]);
        vel.push_back(frames[k].v[i][static_cast<std::size_t>(a)]);
      }
    time.push_back(frames[k].time);
    step.push_back(static_cast<std::int64_t>(k));
  }
  const hsize_t d3[3] = {F, N, static_cast<hsize_t>(D)}, d1[1] = {F}, dn[1] = {N};
  for (const char* grp : {"position", "velocity"}) {
    const std::string b = std::string("/particles/all/") + grp;
    write(b + "/value", 3, d3, std::string(grp) == "position" ? pos.data() : vel.data(), H5T_NATIVE_DOUBLE);
    write(b + "/time", 1, d1, time.data(), H5T_NATIVE_DOUBLE);
    write(b + "/step", 1, d1, step.data(), H5T_NATIVE_INT64);
  }
  write("/particles/all/mass", 1, dn, frames.front().m.data(), H5T_NATIVE_DOUBLE);
  write("/particles/all/diameter", 1, dn, frames.front().d.data(), H5T_NATIVE_DOUBLE);
  std::vector<double> phase;
  for (const auto& fr : frames) phase.push_back(fr.phase);
  write("/observables/drive_phase/value", 1, d1, phase.data(), H5T_NATIVE_DOUBLE);
  hid_t box = H5Gcreate2(f, "/particles/all/box", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  {
    const hsize_t one = 1, dd = static_cast<hsize_t>(D);
    hid_t sp = H5Screate_simple(1, &one, nullptr);
    const int dim = D;
    hid_t at = H5Acreate2(box, "dimension", H5T_NATIVE_INT, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(at, H5T_NATIVE_INT, &dim);
    H5Aclose(at);
    H5Sclose(sp);
    sp = H5Screate_simple(1, &dd, nullptr);
    hid_t st = H5Tcopy(H5T_C_S1);
    H5Tset_size(st, 8);
    std::vector<char> bnd(8 * D, '\0');
    const auto& b = frames.front().box;
    for (int a = 0; a < D; ++a) {
      const std::string s = b.periodic[static_cast<std::size_t>(a)] ? "periodic" : "none";
      std::copy(s.begin(), s.end(), bnd.begin() + 8 * a);
    }
    at = H5Acreate2(box, "boundary", st, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(at, st, bnd.data());
    H5Aclose(at);
    H5Tclose(st);
    std::vector<double> edges(D);
    for (int a = 0; a < D; ++a) edges[static_cast<std::size_t>(a)] = b.hi[static_cast<std::size_t>(a)] - b.lo[static_cast<std::size_t>(a)];
    hid_t ds = H5Dcreate2(box, "edges", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges.data());
    H5Dclose(ds);
    H5Sclose(sp);
  }
  H5Gclose(box);
  H5Pclose(lcpl);
  H5Fclose(f);
}

/// Integral of a field over the grid: sum of value x cell volume.
inline double integral(const gw::fields::FieldSet& fs, const std::string& name) {
  const auto& f = fs.at(name);
  const double V = std::get<double>(fs.metadata.at("coarse_graining.cell_volume"));
  double s = 0.0;
  for (double v : f.value) s += v * V;
  return s;
}

}  // namespace cgtest
