// Coarse-grainer state save/load: everything accumulated so far, so an interrupted run continues
// exactly (bit for bit) where it stopped. Layout of the HDF5 file:
//   attrs format_version, dimension
//   /options/<name>          every option that shapes the accumulation (checked on load)
//   /scalars                 have_sample, t_prev, t_first, z_shift, phase_of_pending
//   /box/{lo,hi,periodic}    the box of the first sample (re-creates the grid and kernels)
//   /pending/{col,wall}      collision sums since the last sample; /pending/diameter
//   /stream_<k>/...          k = 0: all samples; k >= 1: drive-phase bin k-1. Micro-blocks,
//                            the block being filled, merged runs (rows), global series.
// Doubles are stored as native doubles, so values round-trip exactly.
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/common/error.hpp"
#include "gw/fields/hdf5.hpp"
#include "stream.hpp"

namespace gw::coarsegrain {

namespace {

constexpr int kStateFormat = 2;  // 2: no equation of state among the options

struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

void write_array(hid_t loc, const std::string& name, hid_t type, const void* data, hsize_t rows,
                 hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  Handle space{H5Screate_simple(2, dims, nullptr), H5Sclose};
  Handle ds{H5Dcreate2(loc, name.c_str(), type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose};
  if (ds.id < 0) throw Error("coarsegrain: state: cannot create dataset " + name);
  if (rows * cols > 0 && H5Dwrite(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw Error("coarsegrain: state: cannot write dataset " + name);
}

void put(hid_t loc, const std::string& name, const std::vector<double>& v, hsize_t cols = 0) {
  if (cols == 0) cols = v.empty() ? 1 : v.size();
  write_array(loc, name, H5T_NATIVE_DOUBLE, v.data(), v.size() / cols, cols);
}
void put(hid_t loc, const std::string& name, const std::vector<std::int64_t>& v) {
  write_array(loc, name, H5T_NATIVE_INT64, v.data(), 1, v.size());
}

struct Reader {
  hid_t file;
  std::string path;

  std::size_t size(const std::string& name) const {
    Handle ds{H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose};
    if (ds.id < 0) throw InputError("coarsegrain: state " + path + " lacks dataset " + name);
    Handle space{H5Dget_space(ds.id), H5Sclose};
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space.id, dims, nullptr);
    return static_cast<std::size_t>(dims[0] * dims[1]);
  }
  void read(const std::string& name, hid_t type, void* data, std::size_t n) const {
    if (size(name) != n)
      throw InputError("coarsegrain: state " + path + ": dataset " + name + " has " +
                       std::to_string(size(name)) + " values, expected " + std::to_string(n));
    Handle ds{H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose};
    if (n > 0 && H5Dread(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw InputError("coarsegrain: state " + path + ": cannot read dataset " + name);
  }
  std::vector<double> doubles(const std::string& name) const {
    std::vector<double> v(size(name));
    read(name, H5T_NATIVE_DOUBLE, v.data(), v.size());
    return v;
  }
  /// Reads into v, which must already have the expected size.
  void doubles_into(const std::string& name, std::vector<double>& v) const {
    read(name, H5T_NATIVE_DOUBLE, v.data(), v.size());
  }
  std::vector<std::int64_t> ints(const std::string& name) const {
    std::vector<std::int64_t> v(size(name));
    read(name, H5T_NATIVE_INT64, v.data(), v.size());
    return v;
  }
};

// The options, all of which decide what is accumulated.
struct OptionValues {
  std::vector<std::pair<std::string, double>> numbers;
};

OptionValues option_values(const Options& o) {
  OptionValues v;
  v.numbers = {{"coordinates", static_cast<double>(o.coordinates)},
               {"kernel", static_cast<double>(o.kernel)},
               {"bin", o.bin},
               {"width", o.width},
               {"cutoff", o.cutoff},
               {"z_min", o.z_min},
               {"z_max", o.z_max},
               {"x_min", o.x_min},
               {"x_max", o.x_max},
               {"phase_bins", static_cast<double>(o.phase_bins)},
               {"com_shift", o.com_shift ? 1.0 : 0.0},
               {"map_volume", static_cast<double>(o.map_volume)},
               {"wall_collisions_in_fields", o.wall_collisions_in_fields ? 1.0 : 0.0},
               {"block_length", static_cast<double>(o.block_length)},
               {"block_factor", o.block_factor},
               {"min_blocks", static_cast<double>(o.min_blocks)}};
  return v;
}

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

std::string show(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

namespace detail {

/// Friend of Stream: writes and reads its private members.
struct StreamIO {
  static void write_blocks(hid_t g, const std::string& prefix, const std::vector<Block>& blocks,
                           const Stream& s) {
    std::vector<double> kin, col, wall, duration, t_first, t_last;
    std::vector<std::int64_t> samples;
    for (const auto& b : blocks) {
      kin.insert(kin.end(), b.kin.begin(), b.kin.end());
      col.insert(col.end(), b.col.begin(), b.col.end());
      wall.insert(wall.end(), b.wall.begin(), b.wall.end());
      duration.push_back(b.duration);
      t_first.push_back(b.t_first);
      t_last.push_back(b.t_last);
      samples.push_back(b.samples);
    }
    put(g, prefix + "_kin", kin, s.nk_);
    put(g, prefix + "_col", col, s.nc_);
    put(g, prefix + "_wall", wall, s.nw_);
    put(g, prefix + "_duration", duration);
    put(g, prefix + "_t_first", t_first);
    put(g, prefix + "_t_last", t_last);
    put(g, prefix + "_samples", samples);
  }

  static std::vector<Block> read_blocks(const Reader& r, const std::string& prefix,
                                        const Stream& s) {
    const std::vector<std::int64_t> samples = r.ints(prefix + "_samples");
    const std::size_t n = samples.size();
    const std::vector<double> kin = r.doubles(prefix + "_kin"), col = r.doubles(prefix + "_col"),
                              wall = r.doubles(prefix + "_wall"),
                              duration = r.doubles(prefix + "_duration"),
                              t_first = r.doubles(prefix + "_t_first"),
                              t_last = r.doubles(prefix + "_t_last");
    if (kin.size() != n * s.nk_ || col.size() != n * s.nc_ || wall.size() != n * s.nw_ ||
        duration.size() != n || t_first.size() != n || t_last.size() != n)
      throw InputError("coarsegrain: state " + r.path + ": " + prefix +
                       " blocks do not match the grid");
    std::vector<Block> out(n);
    for (std::size_t b = 0; b < n; ++b) {
      auto slice = [b](const std::vector<double>& v, std::size_t w) {
        return std::vector<double>(v.begin() + static_cast<long>(b * w),
                                   v.begin() + static_cast<long>((b + 1) * w));
      };
      out[b].kin = slice(kin, s.nk_);
      out[b].col = slice(col, s.nc_);
      out[b].wall = slice(wall, s.nw_);
      out[b].samples = samples[b];
      out[b].duration = duration[b];
      out[b].t_first = t_first[b];
      out[b].t_last = t_last[b];
    }
    return out;
  }

  static void write(hid_t g, const Stream& s) {
    put(g, "layout",
        std::vector<std::int64_t>{static_cast<std::int64_t>(s.nk_), static_cast<std::int64_t>(s.nc_),
                                  static_cast<std::int64_t>(s.nw_), static_cast<std::int64_t>(s.cap_),
                                  s.micro_len_, static_cast<std::int64_t>(s.series_.size())});
    write_blocks(g, "micro", s.micro_, s);
    write_blocks(g, "current", {s.current_}, s);
    write_blocks(g, "runs", s.runs_, s);
    std::vector<double> series;
    for (const auto& x : s.series_) series.insert(series.end(), x.begin(), x.end());
    put(g, "series", series, s.series_.empty() || s.series_.front().empty() ? 1 : s.series_.front().size());
  }

  static void read(const Reader& r, const std::string& group, Stream& s) {
    const std::vector<std::int64_t> layout = r.ints(group + "/layout");
    if (layout.size() != 6 || layout[0] != static_cast<std::int64_t>(s.nk_) ||
        layout[1] != static_cast<std::int64_t>(s.nc_) || layout[2] != static_cast<std::int64_t>(s.nw_) ||
        layout[5] != static_cast<std::int64_t>(s.series_.size()))
      throw InputError("coarsegrain: state " + r.path + ": " + group +
                       " was accumulated on a different grid");
    // The micro-block cap follows from the grid size; a different one means another build.
    if (layout[3] != static_cast<std::int64_t>(s.cap_))
      throw InputError("coarsegrain: state " + r.path + " was written with a different block memory cap");
    s.micro_len_ = layout[4];
    s.micro_ = read_blocks(r, group + "/micro", s);
    std::vector<Block> cur = read_blocks(r, group + "/current", s);
    if (cur.size() != 1) throw InputError("coarsegrain: state " + r.path + ": no current block");
    s.current_ = std::move(cur.front());
    s.runs_ = read_blocks(r, group + "/runs", s);
    const std::vector<double> series = r.doubles(group + "/series");
    const std::size_t ng = s.series_.size();
    const std::size_t per = ng == 0 ? 0 : series.size() / ng;
    std::int64_t own = s.current_.samples;
    for (const auto& b : s.micro_) own += b.samples;
    if (per != static_cast<std::size_t>(own) || per * ng != series.size())
      throw InputError("coarsegrain: state " + r.path + ": " + group +
                       " series length does not match its samples");
    for (std::size_t k = 0; k < ng; ++k)
      s.series_[k].assign(series.begin() + static_cast<long>(k * per),
                          series.begin() + static_cast<long>((k + 1) * per));
  }
};

}  // namespace detail

template <int D>
void CoarseGrainer<D>::save_state(const std::filesystem::path& path) const {
  // Built in memory and written as one image: a full disk fails cleanly (gw/fields/hdf5.hpp).
  fields::h5::write_file_atomically(path.string(), [&](hid_t file) {
    put(file, "format", std::vector<std::int64_t>{kStateFormat, D});
    {
      Handle g{H5Gcreate2(file, "options", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
      const OptionValues ov = option_values(opt_);
      for (const auto& [name, value] : ov.numbers) put(g.id, name, std::vector<double>{value});
    }
    put(file, "scalars",
        std::vector<double>{have_sample_ ? 1.0 : 0.0, t_prev_, t_first_, z_shift_,
                            static_cast<double>(phase_of_pending_)});
    if (!have_sample_) return;
    {
      Handle g{H5Gcreate2(file, "box", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
      std::vector<double> lo(first_box_.lo.begin(), first_box_.lo.end()),
          hi(first_box_.hi.begin(), first_box_.hi.end()), per;
      for (bool p : first_box_.periodic) per.push_back(p ? 1.0 : 0.0);
      put(g.id, "lo", lo);
      put(g.id, "hi", hi);
      put(g.id, "periodic", per);
      put(g.id, "floor_gravity", std::vector<double>{first_box_.floor_z, first_box_.gravity});
    }
    {
      Handle g{H5Gcreate2(file, "pending", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
      put(g.id, "col", col_);
      put(g.id, "wall", wall_);
      put(g.id, "diameter", diameter_);
    }
    for (std::size_t k = 0; k <= phase_.size(); ++k) {
      const std::string name = "stream_" + std::to_string(k);
      Handle g{H5Gcreate2(file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
      detail::StreamIO::write(g.id, k == 0 ? *all_ : *phase_[k - 1]);
    }
  });
}

template <int D>
CoarseGrainer<D> CoarseGrainer<D>::load_state(const std::filesystem::path& path, Options options) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError("coarsegrain: state file " + path.string() + " does not exist");
  Handle f{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) throw InputError("coarsegrain: cannot open state file " + path.string());
  const Reader r{f.id, path.string()};
  const std::vector<std::int64_t> format = r.ints("format");
  if (format.size() != 2 || format[0] != kStateFormat || format[1] != D)
    throw InputError("coarsegrain: state " + path.string() + " has another format or dimension (expected format " +
                     std::to_string(kStateFormat) + ", dimension " + std::to_string(D) + ")");
  const OptionValues want = option_values(options);
  for (const auto& [name, value] : want.numbers) {
    const std::vector<double> stored = r.doubles("options/" + name);
    if (stored.size() != 1 || !same(stored.front(), value))
      throw InputError("coarsegrain: state " + path.string() + " was accumulated with option " + name + " = " +
                       (stored.empty() ? std::string("?") : show(stored.front())) + ", this run has " +
                       show(value));
  }
  CoarseGrainer cg(std::move(options));
  std::vector<double> sc(5);
  r.doubles_into("scalars", sc);
  if (sc[0] == 0.0) return cg;  // nothing accumulated yet
  // Re-create the geometry from the first sample's box (the grid depends only on it).
  particles::Snapshot<D> s;
  const std::vector<double> lo = r.doubles("box/lo"), hi = r.doubles("box/hi"), per = r.doubles("box/periodic"),
                            fg = r.doubles("box/floor_gravity");
  if (lo.size() != D || hi.size() != D || per.size() != D || fg.size() != 2)
    throw InputError("coarsegrain: state " + path.string() + ": malformed box");
  for (std::size_t a = 0; a < D; ++a) {
    s.box.lo[a] = lo[a];
    s.box.hi[a] = hi[a];
    s.box.periodic[a] = per[a] != 0.0;
  }
  s.box.floor_z = fg[0];
  s.box.gravity = fg[1];
  cg.initialise(s);
  cg.first_box_ = s.box;
  cg.check_box_ = true;
  cg.have_sample_ = true;
  cg.t_prev_ = sc[1];
  cg.t_first_ = sc[2];
  cg.z_shift_ = sc[3];
  cg.phase_of_pending_ = static_cast<int>(sc[4]);
  r.doubles_into("pending/col", cg.col_);
  r.doubles_into("pending/wall", cg.wall_);
  cg.diameter_ = r.doubles("pending/diameter");
  for (std::size_t k = 0; k <= cg.phase_.size(); ++k)
    detail::StreamIO::read(r, "stream_" + std::to_string(k), k == 0 ? *cg.all_ : *cg.phase_[k - 1]);
  return cg;
}

template void CoarseGrainer<2>::save_state(const std::filesystem::path&) const;
template void CoarseGrainer<3>::save_state(const std::filesystem::path&) const;
template CoarseGrainer<2> CoarseGrainer<2>::load_state(const std::filesystem::path&, Options);
template CoarseGrainer<3> CoarseGrainer<3>::load_state(const std::filesystem::path&, Options);

}  // namespace gw::coarsegrain
