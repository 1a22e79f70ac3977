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

namespace h5 = fields::h5;

// Every array is a 2D dataset [rows][cols] of native doubles or 64-bit integers.
void put(hid_t loc, const std::string& name, const std::vector<double>& v, hsize_t cols = 0) {
  if (cols == 0) cols = v.empty() ? 1 : v.size();
  h5::write_dataset(loc, name, v, {v.size() / cols, cols});
}
void put(hid_t loc, const std::string& name, const std::vector<std::int64_t>& v) {
  h5::write_dataset(loc, name, v, {1, v.size()});
}

struct Reader {
  hid_t file;
  std::string path;

  // The HDF5 layer's errors name the object; a state that cannot be read is bad input.
  template <class F>
  auto guarded(F&& f) const {
    return h5::as_input_error("coarsegrain: state " + path + ": ", f);
  }
  std::vector<hsize_t> shape(const std::string& name) const {
    return guarded([&] { return h5::dataset_shape(file, name, path + ":/" + name); });
  }
  std::size_t size(const std::string& name) const {
    std::size_t n = 1;
    for (hsize_t d : shape(name)) n *= static_cast<std::size_t>(d);
    return n;
  }
  std::vector<double> doubles(const std::string& name) const {
    return guarded([&] { return h5::read_doubles(file, name, path + ":/" + name); });
  }
  /// Reads into v, which must already have the expected size.
  void doubles_into(const std::string& name, std::vector<double>& v) const {
    if (size(name) != v.size())
      throw InputError("coarsegrain: state " + path + ": dataset " + name + " has " + std::to_string(size(name)) +
                       " values, expected " + std::to_string(v.size()));
    v = doubles(name);
  }
  std::vector<std::int64_t> ints(const std::string& name) const {
    return guarded([&] { return h5::read_int_dataset(file, name, shape(name), path + ":/" + name); });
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
      const h5::Handle g = h5::create_group(file, "options");
      const OptionValues ov = option_values(opt_);
      for (const auto& [name, value] : ov.numbers) put(g.get(), name, std::vector<double>{value});
    }
    put(file, "scalars",
        std::vector<double>{have_sample_ ? 1.0 : 0.0, t_prev_, t_first_, z_shift_,
                            static_cast<double>(phase_of_pending_)});
    if (!have_sample_) return;
    {
      const h5::Handle g = h5::create_group(file, "box");
      std::vector<double> lo(first_box_.lo.begin(), first_box_.lo.end()),
          hi(first_box_.hi.begin(), first_box_.hi.end()), per;
      for (bool p : first_box_.periodic) per.push_back(p ? 1.0 : 0.0);
      put(g.get(), "lo", lo);
      put(g.get(), "hi", hi);
      put(g.get(), "periodic", per);
      put(g.get(), "floor_gravity", std::vector<double>{first_box_.floor_z, first_box_.gravity});
    }
    {
      const h5::Handle g = h5::create_group(file, "pending");
      put(g.get(), "col", col_);
      put(g.get(), "wall", wall_);
      put(g.get(), "diameter", diameter_);
    }
    for (std::size_t k = 0; k <= phase_.size(); ++k) {
      const std::string name = "stream_" + std::to_string(k);
      const h5::Handle g = h5::create_group(file, name);
      detail::StreamIO::write(g.get(), k == 0 ? *all_ : *phase_[k - 1]);
    }
  });
}

template <int D>
CoarseGrainer<D> CoarseGrainer<D>::load_state(const std::filesystem::path& path, Options options) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError("coarsegrain: state file " + path.string() + " does not exist");
  const h5::SilenceErrors quiet;  // our messages name the file and object
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw InputError("coarsegrain: cannot open state file " + path.string());
  const h5::Handle f(id, H5Fclose);
  const Reader r{f.get(), path.string()};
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
