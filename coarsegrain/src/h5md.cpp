#include "gw/coarsegrain/h5md.hpp"

#include <hdf5.h>

#include <cmath>
#include <limits>
#include <vector>

#include "gw/common/error.hpp"

namespace gw::coarsegrain {

namespace {

/// RAII for one HDF5 identifier.
class Id {
 public:
  Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() {
    if (id_ >= 0) closer_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw Error("H5MD file '" + path_ + "': " + what);
  }
  bool exists(hid_t loc, const std::string& name) const {
    // check each component so intermediate groups may be missing
    std::string partial;
    std::size_t pos = 0;
    while (pos != std::string::npos) {
      const std::size_t next = name.find('/', pos + 1);
      partial = name.substr(0, next);
      if (!partial.empty() && partial != "/" && H5Lexists(loc, partial.c_str(), H5P_DEFAULT) <= 0)
        return false;
      pos = next;
    }
    return true;
  }
  /// Reads a whole double dataset; returns its dimensions.
  std::vector<double> read_all(hid_t loc, const std::string& name, std::vector<hsize_t>& dims) const {
    Id ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.ok()) fail("cannot open dataset " + name);
    Id sp(H5Dget_space(ds.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(sp.get());
    dims.assign(static_cast<std::size_t>(std::max(rank, 0)), 0);
    if (rank > 0) H5Sget_simple_extent_dims(sp.get(), dims.data(), nullptr);
    std::size_t n = 1;
    for (auto d : dims) n *= d;
    std::vector<double> v(n);
    if (n > 0 && H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail("cannot read dataset " + name);
    return v;
  }
  /// Reads frame `f` of a [frames][N][D] dataset into out (N*D doubles).
  void read_frame(hid_t ds, hsize_t f, hsize_t N, hsize_t D, std::vector<double>& out,
                  const std::string& name) const {
    Id sp(H5Dget_space(ds), H5Sclose);
    const hsize_t start[3] = {f, 0, 0}, count[3] = {1, N, D};
    if (H5Sselect_hyperslab(sp.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0)
      fail("cannot select frame of " + name);
    Id mem(H5Screate_simple(3, count, nullptr), H5Sclose);
    out.resize(N * D);
    if (H5Dread(ds, H5T_NATIVE_DOUBLE, mem.get(), sp.get(), H5P_DEFAULT, out.data()) < 0)
      fail("cannot read frame " + std::to_string(f) + " of " + name);
  }
  std::vector<double> double_attr_or_dataset(hid_t group, const std::string& name,
                                             const std::string& where) const {
    if (H5Aexists(group, name.c_str()) > 0) {
      Id at(H5Aopen(group, name.c_str(), H5P_DEFAULT), H5Aclose);
      Id sp(H5Aget_space(at.get()), H5Sclose);
      const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp.get()));
      std::vector<double> v(n);
      if (H5Aread(at.get(), H5T_NATIVE_DOUBLE, v.data()) < 0) fail("cannot read " + where + "/" + name);
      return v;
    }
    if (H5Lexists(group, name.c_str(), H5P_DEFAULT) > 0) {
      std::vector<hsize_t> dims;
      return read_all(group, name, dims);
    }
    fail("missing " + where + "/" + name);
  }
  std::vector<std::string> string_array_attr(hid_t obj, const std::string& name, const std::string& where) const {
    Id at(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
    if (!at.ok()) fail("missing attribute " + where + "@" + name);
    Id type(H5Aget_type(at.get()), H5Tclose);
    Id sp(H5Aget_space(at.get()), H5Sclose);
    const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp.get()));
    std::vector<std::string> out;
    if (H5Tis_variable_str(type.get()) > 0) {
      std::vector<char*> buf(n, nullptr);
      Id mt(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mt.get(), H5T_VARIABLE);
      if (H5Aread(at.get(), mt.get(), buf.data()) < 0) fail("cannot read " + where + "@" + name);
      for (char* c : buf) out.emplace_back(c ? c : "");
      H5Dvlen_reclaim(mt.get(), sp.get(), H5P_DEFAULT, buf.data());
    } else {
      const std::size_t len = H5Tget_size(type.get());
      std::vector<char> buf(n * len + 1, '\0');
      Id mt(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mt.get(), len);
      if (H5Aread(at.get(), mt.get(), buf.data()) < 0) fail("cannot read " + where + "@" + name);
      for (std::size_t i = 0; i < n; ++i) {
        std::string s(&buf[i * len], len);
        s = s.substr(0, s.find('\0'));
        out.push_back(s);
      }
    }
    return out;
  }

 private:
  std::string path_;
};

/// Per-particle constant: dataset [N], a scalar dataset, or absent (default).
std::vector<double> per_particle(const Reader& r, hid_t file, const std::string& name, std::size_t N,
                                 double fallback) {
  if (!r.exists(file, name)) return std::vector<double>(N, fallback);
  std::vector<hsize_t> dims;
  std::vector<double> v = r.read_all(file, name, dims);
  if (v.size() == 1) return std::vector<double>(N, v[0]);
  if (v.size() != N) r.fail(name + " has " + std::to_string(v.size()) + " values for " + std::to_string(N) + " particles");
  return v;
}

}  // namespace

template <int D>
std::int64_t feed_h5md(const std::string& path, particles::Observer<D>& obs, const H5mdOptions& opt) {
  Reader r(path);
  H5E_auto2_t old_func = nullptr;
  void* old_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  struct Restore {
    H5E_auto2_t f;
    void* d;
    ~Restore() { H5Eset_auto2(H5E_DEFAULT, f, d); }
  } restore{old_func, old_data};

  if (H5Fis_hdf5(path.c_str()) <= 0) r.fail("missing, unreadable or not HDF5");
  Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) r.fail("cannot open");
  const std::string base = "/particles/" + opt.particles_group;
  const std::string pos_name = base + "/position/value", vel_name = base + "/velocity/value";
  for (const auto& n : {pos_name, vel_name, base + "/position/time", base + "/box"})
    if (!r.exists(file.get(), n)) r.fail("missing " + n);
  Id pos(H5Dopen2(file.get(), pos_name.c_str(), H5P_DEFAULT), H5Dclose);
  Id vel(H5Dopen2(file.get(), vel_name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!pos.ok() || !vel.ok()) r.fail("cannot open position/velocity value");
  auto dims_of = [&](hid_t ds, const std::string& name) {
    Id sp(H5Dget_space(ds), H5Sclose);
    hsize_t d[3] = {0, 0, 0};
    if (H5Sget_simple_extent_ndims(sp.get()) != 3) r.fail(name + " must have shape [frames][N][D]");
    H5Sget_simple_extent_dims(sp.get(), d, nullptr);
    return std::array<hsize_t, 3>{d[0], d[1], d[2]};
  };
  const auto pd = dims_of(pos.get(), pos_name), vd = dims_of(vel.get(), vel_name);
  if (pd != vd) r.fail("position and velocity shapes differ");
  if (pd[2] != static_cast<hsize_t>(D))
    r.fail("spatial dimension " + std::to_string(pd[2]) + " but " + std::to_string(D) + " expected");
  const hsize_t F = pd[0], N = pd[1];
  std::vector<hsize_t> td;
  const std::vector<double> time = r.read_all(file.get(), base + "/position/time", td);
  if (time.size() != F) r.fail(base + "/position/time has " + std::to_string(time.size()) + " entries for " + std::to_string(F) + " frames");

  // Box
  Id box(H5Gopen2(file.get(), (base + "/box").c_str(), H5P_DEFAULT), H5Gclose);
  if (!box.ok()) r.fail("cannot open " + base + "/box");
  const std::vector<double> edges = r.double_attr_or_dataset(box.get(), "edges", base + "/box");
  if (edges.size() != static_cast<std::size_t>(D)) r.fail(base + "/box/edges must have D entries");
  std::vector<double> offset(D, 0.0);
  for (const char* name : {"offset", "lo"})  // lower corner: H5MD "offset" or the engine's "lo"
    if (H5Aexists(box.get(), name) > 0 || H5Lexists(box.get(), name, H5P_DEFAULT) > 0) {
      offset = r.double_attr_or_dataset(box.get(), name, base + "/box");
      if (offset.size() != static_cast<std::size_t>(D))
        r.fail(base + "/box/" + name + " must have D entries");
      break;
    }
  const std::vector<std::string> boundary = r.string_array_attr(box.get(), "boundary", base + "/box");
  if (boundary.size() != static_cast<std::size_t>(D)) r.fail(base + "/box@boundary must have D entries");

  const std::vector<double> mass = per_particle(r, file.get(), base + "/mass", N, opt.mass);
  const std::vector<double> diam = per_particle(r, file.get(), base + "/diameter", N, opt.diameter);
  auto optional_series = [&](const std::string& name) {
    std::vector<double> v;
    if (r.exists(file.get(), name)) {
      std::vector<hsize_t> d;
      v = r.read_all(file.get(), name, d);
      if (v.size() != F) r.fail(name + " must have one value per frame");
    }
    return v;
  };
  const std::vector<double> phase = optional_series("/observables/drive_phase/value");
  const std::vector<double> floor = optional_series("/observables/floor_z/value");

  particles::Snapshot<D> s;
  for (std::size_t a = 0; a < static_cast<std::size_t>(D); ++a) {
    s.box.lo[a] = offset[a];
    s.box.hi[a] = offset[a] + edges[a];
    s.box.periodic[a] = boundary[a] == "periodic";
  }
  s.box.gravity = opt.gravity;
  std::vector<double> pbuf, vbuf;
  std::vector<particles::Vec<D>> P(N), V(N);
  s.mass = mass;
  s.diameter = diam;
  if (opt.stride < 1 || opt.first_frame < 0) r.fail("stride must be >= 1 and first_frame >= 0");
  std::int64_t fed = 0;
  for (auto f = static_cast<hsize_t>(opt.first_frame); f < F; f += static_cast<hsize_t>(opt.stride)) {
    r.read_frame(pos.get(), f, N, static_cast<hsize_t>(D), pbuf, pos_name);
    r.read_frame(vel.get(), f, N, static_cast<hsize_t>(D), vbuf, vel_name);
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t a = 0; a < static_cast<std::size_t>(D); ++a) {
        P[i][a] = pbuf[i * D + a];
        V[i][a] = vbuf[i * D + a];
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
