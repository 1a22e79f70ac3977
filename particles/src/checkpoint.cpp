// Checkpoints: the complete engine state in one HDF5 file, so that a continued run executes
// exactly the same events as an uninterrupted one (bit for bit). Every internal array is stored
// verbatim (cell-list order included: it decides ties; the queue's pop order is a function of its
// times, so it is stored as one time per particle and rebuilt), plus readable copies of
// positions, velocities, local times and counters for inspection. Same binary/platform only.
#include <hdf5.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include "gw/common/error.hpp"
#include "gw/fields/hdf5.hpp"
#include "engine.hpp"

namespace gw::particles {

namespace {

// The engine's scalar state, stored as one raw byte block ("scalars"); save and load share this
// one definition so their layouts cannot drift apart.
template <int D>
struct CheckpointScalars {
  double d0, m0, dmax;
  bool poly_d, poly_m, open_top;
  std::array<std::uint32_t, D> n;
  std::array<double, D> h, L;
  std::array<bool, D> periodic;
  double g, now, next_sample, pressure_t0;
  std::array<double, D * D> kin, vir;
  std::uint64_t next_reorder;
  Statistics stats;
};
// A format-5 scalars block is this one without the last counter: it must end the block.
static_assert(offsetof(CheckpointScalars<3>, stats) + offsetof(Statistics, wall_elastic_by_tc) +
                  sizeof(std::uint64_t) == sizeof(CheckpointScalars<3>) &&
              offsetof(CheckpointScalars<2>, stats) + offsetof(Statistics, wall_elastic_by_tc) +
                  sizeof(std::uint64_t) == sizeof(CheckpointScalars<2>));

// 2: rough particles (angular_velocity dataset, rough parameters in params).
// 3: the event queue as one time per particle ("queue_times"; version 2 stored the heap).
// 4: times relative to a moving origin ("time_origin": whole time quanta; before, origin 0).
// 5: params with the speed options (portable_scan, huge_pages), in what was the tail padding of
//    the params block: its size is unchanged, and older files get the defaults.
// 6: params with wall_tc (tail padding as in 5; older files get false, so they continue as they
//    ran), and Statistics::wall_elastic_by_tc appended to the scalars (older files: a block
//    shorter by it, read as the prefix, the counter 0).
constexpr int kFormatVersion = 6;

namespace h5 = fields::h5;

// Every array is stored as its raw bytes (same binary and platform only); a dataset that is
// missing, unreadable or of the wrong size makes the checkpoint unusable, naming the dataset.
void write_bytes(hid_t file, const std::string& name, const void* data, std::size_t n) {
  h5::write_bytes(file, name, data, n);
}

std::size_t bytes_of(hid_t file, const std::string& name) {
  return h5::as_input_error("particles: checkpoint: ", [&] { return h5::byte_count(file, name, "/" + name); });
}

void read_bytes(hid_t file, const std::string& name, void* data, std::size_t n) {
  h5::as_input_error("particles: checkpoint dataset has the wrong size or cannot be read: ",
                     [&] { h5::read_bytes(file, name, data, n, "/" + name); });
}

template <class Array>
void put(hid_t f, const std::string& name, const Array& v) {
  write_bytes(f, name, v.data(), v.size() * sizeof(v[0]));
}
/// Resizes v to the dataset's length.
template <class T, class A>
void get(hid_t f, const std::string& name, std::vector<T, A>& v) {
  v.resize(bytes_of(f, name) / sizeof(T));
  read_bytes(f, name, v.data(), v.size() * sizeof(T));
}
template <class T>
void put_value(hid_t f, const std::string& name, const T& x) {
  write_bytes(f, name, &x, sizeof(T));
}
template <class T>
void get_value(hid_t f, const std::string& name, T& x) {
  read_bytes(f, name, &x, sizeof(T));
}

void write_matrix(hid_t f, const std::string& name, const std::vector<double>& v, hsize_t cols) {
  h5::write_dataset(f, name, v, {v.size() / cols, cols});
}

}  // namespace

template <int D>
void Engine<D>::save_checkpoint(const std::filesystem::path& path) const {
  // Built in memory and written as one image: a full disk fails cleanly (gw/fields/hdf5.hpp).
  try {
  fields::h5::write_file_atomically(path.string(), [&](hid_t fid) {
    const int dim = D, version = kFormatVersion;
    put_value(fid, "format_version", version);
    put_value(fid, "dimension", dim);
    put_value(fid, "params", params_);
    put(fid, "particles", parts_);
    // The slots as the separate arrays of format 3: events, cell indices, cell-list back links.
    std::vector<Event> events(slots_.size());
    std::vector<std::uint32_t> cell(slots_.size()), cell_prev(slots_.size());
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      events[i] = slots_[i].event;
      cell[i] = slots_[i].cell;
      cell_prev[i] = slots_[i].cell_prev;
    }
    put(fid, "events", events);
    put(fid, "t_last", t_last_);
    put(fid, "ids", ids_);
    put(fid, "diameter", diam_);
    put(fid, "mass", mass_);
    put(fid, "angular_velocity", omega_);  // empty for smooth particles
    put(fid, "queue_times", queue_.times());
    put(fid, "cell_head", grid_.head());
    put(fid, "cell_index", cell);
    put(fid, "cell_prev", cell_prev);
    put(fid, "time_series", series_);
    CheckpointScalars<D> s{d0_, m0_, dmax_, poly_d_, poly_m_, open_top_, grid_.counts(), grid_.sides(),
        grid_.lengths(), grid_.periodic(), g_, now_,
        next_sample_, pressure_t0_, kin_, vir_, next_reorder_, stats_};
    put_value(fid, "scalars", s);
    put_value(fid, "time_origin", origin_quanta_);
    // Readable copies (internal order; "ids" maps to the original particle index).
    std::vector<double> x, v, t, cnt;
    for (const auto& p : parts_) {
      x.insert(x.end(), p.x.begin(), p.x.end());
      v.insert(v.end(), p.v.begin(), p.v.end());
      t.push_back(p.t);
      cnt.push_back(static_cast<double>(p.count));
    }
    write_matrix(fid, "readable_position", x, D);
    write_matrix(fid, "readable_velocity", v, D);
    write_matrix(fid, "readable_local_time", t, 1);
    write_matrix(fid, "readable_collision_counter", cnt, 1);
    if (!omega_.empty()) {
      std::vector<double> w;
      for (const auto& o : omega_) w.insert(w.end(), o.begin(), o.end());
      write_matrix(fid, "readable_angular_velocity", w, kSpin<D>);
    }
    fields::h5::write_attribute(fid, "time", time());
    fields::h5::write_attribute(fid, "seed", static_cast<std::uint64_t>(params_.seed));  // exact above 2^53
  });
  } catch (const Error& e) {
    throw Error("particles: cannot write checkpoint " + path.string() + ": " + e.what());
  }
}

template <int D>
Engine<D>::Engine(const std::filesystem::path& path) {
  const h5::SilenceErrors quiet;  // our messages name the file and dataset
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw InputError("particles: cannot open checkpoint " + path.string());
  const h5::Handle f(id, H5Fclose);
  int dim = 0, version = 0;
  get_value(f.get(), "format_version", version);
  get_value(f.get(), "dimension", dim);
  if (version < 2 || version > kFormatVersion || dim != D)
    throw InputError("particles: checkpoint " + path.string() + " has format " +
                     std::to_string(version) + ", dimension " + std::to_string(dim));
  get_value(f.get(), "params", params_);
  if (version < 5) {  // those bytes were padding
    const SystemParams<D> defaults;
    params_.portable_scan = defaults.portable_scan;
    params_.huge_pages = defaults.huge_pages;
  }
  if (version < 6) params_.wall_tc = false;  // padding before
  setup_scan();
  const auto memory = allocating();
  get(f.get(), "particles", parts_);
  std::vector<Event> events;
  get(f.get(), "events", events);
  get(f.get(), "t_last", t_last_);
  get(f.get(), "ids", ids_);
  get(f.get(), "diameter", diam_);
  get(f.get(), "mass", mass_);
  get(f.get(), "angular_velocity", omega_);
  if (omega_.size() != (params_.rough ? parts_.size() : 0))
    throw InputError("particles: checkpoint " + path.string() + ": angular velocities do not match the particles");
  std::vector<double> queue_times;
  if (version == 2) {
    // The 4-ary heap of version 2: entries {time, id} (16 bytes) in heap order.
    struct HeapEntry {
      double time;
      std::uint32_t id;
    };
    std::vector<HeapEntry> heap;
    get(f.get(), "queue_heap", heap);
    queue_times.assign(heap.size(), 0.0);
    for (const HeapEntry& e : heap)
      if (e.id < queue_times.size()) queue_times[e.id] = e.time;
  } else {
    get(f.get(), "queue_times", queue_times);
  }
  if (queue_times.size() != parts_.size())
    throw InputError("particles: checkpoint " + path.string() + ": event queue does not match the particles");
  queue_.rebuild(queue_times);
  get(f.get(), "cell_head", grid_.head());
  std::vector<std::uint32_t> cell, cell_prev;
  get(f.get(), "cell_index", cell);
  get(f.get(), "cell_prev", cell_prev);
  // Every per-particle array is read verbatim: one of another length (a truncated or foreign
  // file) would be indexed past its end.
  const std::size_t N = parts_.size();
  if (events.size() != N || t_last_.size() != N || ids_.size() != N || cell.size() != N || cell_prev.size() != N)
    throw InputError("particles: checkpoint " + path.string() +
                     ": events, collision times, ids or cell lists do not match the particles");
  slots_.resize(parts_.size());
  for (std::size_t i = 0; i < slots_.size(); ++i) slots_[i] = {events[i], cell[i], cell_prev[i]};
  get(f.get(), "time_series", series_);
  CheckpointScalars<D> s{};
  read_bytes(f.get(), "scalars", &s, version >= 6 ? sizeof s : sizeof s - sizeof(std::uint64_t));
  d0_ = s.d0, m0_ = s.m0, dmax_ = s.dmax;
  poly_d_ = s.poly_d, poly_m_ = s.poly_m, open_top_ = s.open_top;
  grid_.restore(params_.lo, s.n, s.h, s.L, s.periodic);
  g_ = s.g, now_ = s.now, next_sample_ = s.next_sample, pressure_t0_ = s.pressure_t0;
  kin_ = s.kin, vir_ = s.vir, next_reorder_ = s.next_reorder, stats_ = s.stats;
  if (version >= 4) get_value(f.get(), "time_origin", origin_quanta_);
  for (std::size_t i = 0; i < N; ++i) {
    bool finite = std::isfinite(parts_[i].t);
    for (int k = 0; k < D; ++k) finite = finite && std::isfinite(parts_[i].x[k]) && std::isfinite(parts_[i].v[k]);
    if (!omega_.empty())
      for (const double w : omega_[i]) finite = finite && std::isfinite(w);
    if (!finite)
      throw InputError("particles: checkpoint " + path.string() + ": particle " + std::to_string(ids_[i]) +
                       " has a non-finite position, velocity, angular velocity or time");
  }
  setup_laws();
  setup_boundaries();
  try {
    check_state(1e-9);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {  // a damaged or edited file, not an engine fault
    throw InputError("particles: checkpoint " + path.string() + " is inconsistent: " + e.what());
  }
}

template Engine<2>::Engine(const std::filesystem::path&);
template Engine<3>::Engine(const std::filesystem::path&);
template void Engine<2>::save_checkpoint(const std::filesystem::path&) const;
template void Engine<3>::save_checkpoint(const std::filesystem::path&) const;

}  // namespace gw::particles
