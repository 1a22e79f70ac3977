#pragma once
// The cell grid of the engine (engine.hpp): cells, their particle lists, the neighbour stencils
// a pair scan walks, and the Morton order of the cells the engine reorders its particles along.
//
// Cells are n[k] per axis of side h[k] from the box's lower corner, cubes of side just above the
// largest diameter laterally; in z with an open top, the last row is unbounded above (and
// with a vibrated floor or lid, the bottom and top rows are unbounded too: the grid stays fixed
// in the lab frame). A cell's list is linked through the particle records (Particle::next) and
// the event slots (EventSlot::cell_prev), so a list step reads the line a scan needs anyway.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gw/common/error.hpp"
#include "gw/particles/detail/hot_allocator.hpp"
#include "gw/particles/free_flight.hpp"
#include "gw/particles/params.hpp"
#include "records.hpp"

namespace gw::particles::detail {

template <int D>
class CellGrid {
 public:
  static constexpr int kStencil = D == 2 ? 9 : 27;  // 3^D cells
  static constexpr int kLayer = D == 2 ? 3 : 9;     // 3^(D-1) cells of a layer

  // The cells a particle's pair scan visits: list heads and, near a periodic boundary, the image
  // shift of each. For an interior cell (no neighbour across the box edge) they come from fixed
  // linear-index offsets (the stencils), without shifts.
  struct Neighbours {
    std::array<std::uint32_t, kStencil + 1> head;  // + 1: room for the scan's padding
    std::array<Vec<D>, kStencil> shift;  // only with `shifted`
    int count = 0;                       // non-empty cells
    bool shifted = false;
  };

  /// Cells for the box of p and particles of largest diameter dmax whose highest centre is ztop
  /// above the floor (it sets the open top's grid, unless p.grid_top does); all lists empty.
  void build(const SystemParams<D>& p, double dmax, double ztop, bool open_top, const std::array<bool, D>& periodic);
  /// The geometry stored in a checkpoint (the lists come with it, see head()).
  void restore(const Vec<D>& lo, const std::array<std::uint32_t, D>& n, const std::array<double, D>& h,
               const std::array<double, D>& L, const std::array<bool, D>& periodic);

  std::uint32_t n(int k) const { return n_[static_cast<std::size_t>(k)]; }
  double side(int k) const { return h_[static_cast<std::size_t>(k)]; }
  /// Box length along k (flight::kNever for an open top).
  double length(int k) const { return L_[static_cast<std::size_t>(k)]; }
  bool periodic(int k) const { return periodic_[static_cast<std::size_t>(k)]; }
  const std::array<std::uint32_t, D>& counts() const { return n_; }
  const std::array<double, D>& sides() const { return h_; }
  const std::array<double, D>& lengths() const { return L_; }
  const std::array<bool, D>& periodic() const { return periodic_; }
  std::size_t size() const { return head_.size(); }

  /// First particle of each cell's list (kNil: empty).
  HotVector<std::uint32_t>& head() { return head_; }
  const HotVector<std::uint32_t>& head() const { return head_; }

  std::uint32_t cell_of(const Vec<D>& x) const;
  std::array<std::uint32_t, D> coords(std::uint32_t cell) const;
  std::uint32_t index(const std::array<std::uint32_t, D>& c) const {
    std::uint32_t cell = 0, stride = 1;
    for (int k = 0; k < D; ++k) {
      cell += c[static_cast<std::size_t>(k)] * stride;
      stride *= n_[static_cast<std::size_t>(k)];
    }
    return cell;
  }

  /// Puts particle i at the head of cell's list / takes it out of its list.
  template <class Parts, class Slots>
  void insert(Parts& parts, Slots& slots, std::uint32_t i, std::uint32_t cell) {
    const std::uint32_t h = head_[cell];
    parts[i].next = h;
    slots[i].cell_prev = kNil;
    if (h != kNil) slots[h].cell_prev = i;
    head_[cell] = i;
    slots[i].cell = cell;
  }
  template <class Parts, class Slots>
  void remove(Parts& parts, Slots& slots, std::uint32_t i) {
    const std::uint32_t p = slots[i].cell_prev, n = parts[i].next;
    if (p != kNil)
      parts[p].next = n;
    else
      head_[slots[i].cell] = n;
    if (n != kNil) slots[n].cell_prev = p;
  }

  /// The non-empty cells around cell (coordinates c): all 3^D, or (layer_axis >= 0, after a
  /// crossing) only the new layer on side layer_up of that axis.
  void gather(std::uint32_t cell, const std::array<std::uint32_t, D>& c, int layer_axis, int layer_up,
              Neighbours& nb) const;
  /// Starts loading the list heads a full scan from cell reads.
  void prefetch_heads(std::uint32_t cell) const;

  /// All cells in Morton (Z-curve) order, built at the first call.
  const std::vector<std::uint32_t>& morton_order();
  std::size_t morton_order_size() const { return curve_.size(); }

 private:
  void setup_stencils();

  Vec<D> lo_{};
  std::array<std::uint32_t, D> n_{};
  std::array<double, D> h_{}, L_{};
  std::array<bool, D> periodic_{};
  HotVector<std::uint32_t> head_;
  std::array<double, D> inv_n_{};  // 1 / n_[k], for coords() without integer division
  std::array<std::int64_t, kStencil> stencil_{};
  std::array<std::array<std::int64_t, kLayer>, 2 * D> layer_stencil_{};  // [2 axis + up]
  std::vector<std::uint32_t> curve_;
};

// The vertical (gravity) axis is z in 2D as in 3D, as everywhere else in the workbench.
template <int D>
std::string axis_name(int k) { return k == D - 1 ? "z" : std::string(1, "xy"[k]); }

template <int D>
void CellGrid<D>::build(const SystemParams<D>& p, double dmax, double ztop, bool open_top,
                        const std::array<bool, D>& periodic) {
  lo_ = p.lo;
  periodic_ = periodic;
  const double side = dmax * (1.0 + 1e-9);  // strictly larger than any contact distance
  for (int k = 0; k < D; ++k) {
    if (k == D - 1 && open_top) {
      const double top = p.grid_top > 0 ? p.grid_top - p.lo[k] : 2 * ztop + 4 * dmax;
      const auto bounded = static_cast<std::uint32_t>(std::max(1.0, std::ceil(top / side)));
      n_[k] = bounded + 1;  // + the unbounded top row
      h_[k] = side;
      L_[k] = flight::kNever;
      continue;
    }
    L_[k] = p.hi[k] - p.lo[k];
    if (!(L_[k] >= dmax))
      throw InputError("particles: box length along " + axis_name<D>(k) + " = " + std::to_string(L_[k]) +
                       " is smaller than the largest diameter");
    n_[k] = static_cast<std::uint32_t>(std::max(1.0, std::floor(L_[k] / side)));
    if (periodic_[k] && n_[k] < 3)
      throw InputError("particles: periodic axis " + axis_name<D>(k) + " needs at least 3 cells (length >= " +
                       std::to_string(3 * side) + ")");
    h_[k] = L_[k] / n_[k];
  }
  std::uint64_t ncell = 1;
  for (int k = 0; k < D; ++k) ncell *= n_[k];
  if (ncell >= kNil) throw InputError("particles: too many cells");
  head_.assign(ncell, kNil);
  setup_stencils();
}

template <int D>
void CellGrid<D>::restore(const Vec<D>& lo, const std::array<std::uint32_t, D>& n, const std::array<double, D>& h,
                          const std::array<double, D>& L, const std::array<bool, D>& periodic) {
  lo_ = lo, n_ = n, h_ = h, L_ = L, periodic_ = periodic;
  setup_stencils();
}

template <int D>
void CellGrid<D>::setup_stencils() {
  for (int k = 0; k < D; ++k) inv_n_[k] = 1.0 / n_[k];
  // Offset of the cell at o (each component in -1..1) from the centre cell.
  auto offset = [&](const std::array<int, D>& o) {
    std::int64_t off = 0, stride = 1;
    for (int k = 0; k < D; ++k) {
      off += o[k] * stride;
      stride *= n_[k];
    }
    return off;
  };
  std::array<int, 2 * D> filled{};
  for (int m = 0; m < kStencil; ++m) {
    std::array<int, D> o{};
    for (int k = 0, r = m; k < D; ++k, r /= 3) o[k] = r % 3 - 1;
    stencil_[static_cast<std::size_t>(m)] = offset(o);
    for (int k = 0; k < D; ++k)
      if (o[k] != 0) {
        const int layer = 2 * k + (o[k] > 0);
        layer_stencil_[static_cast<std::size_t>(layer)][static_cast<std::size_t>(filled[layer]++)] = offset(o);
      }
  }
}

template <int D>
std::uint32_t CellGrid<D>::cell_of(const Vec<D>& x) const {
  std::uint32_t c = 0, stride = 1;
  for (int k = 0; k < D; ++k) {
    double f = std::floor((x[k] - lo_[k]) / h_[k]);
    f = std::clamp(f, 0.0, static_cast<double>(n_[k] - 1));
    c += static_cast<std::uint32_t>(f) * stride;
    stride *= n_[k];
  }
  return c;
}

template <int D>
std::array<std::uint32_t, D> CellGrid<D>::coords(std::uint32_t cell) const {
  // Quotients by reciprocal multiplication (an integer division is ~15 cycles of latency on the
  // scheduling path); the product can be off by one near exact multiples, which the two
  // comparisons correct.
  std::array<std::uint32_t, D> c{};
  std::uint64_t rest = cell;
  for (int k = 0; k < D - 1; ++k) {
    auto q = static_cast<std::uint64_t>(static_cast<double>(rest) * inv_n_[k]);
    if (q * n_[k] > rest) --q;
    else if ((q + 1) * n_[k] <= rest) ++q;
    c[k] = static_cast<std::uint32_t>(rest - q * n_[k]);
    rest = q;
  }
  c[D - 1] = static_cast<std::uint32_t>(rest);
  return c;
}

template <int D>
void CellGrid<D>::prefetch_heads(std::uint32_t cell) const {
  // Rows of 3 consecutive cells along x, a line each mostly; only for an interior cell, whose
  // stencil stays inside head_ (a boundary cell, a few per cent, is left to its scan).
  const auto c = coords(cell);
  for (int k = 0; k < D; ++k)
    if (c[k] == 0 || c[k] + 1 >= n_[k]) return;
  for (std::size_t m = 0; m < kStencil; m += 3) __builtin_prefetch(head_.data() + cell + stencil_[m]);
}

template <int D>
void CellGrid<D>::gather(std::uint32_t cell, const std::array<std::uint32_t, D>& c, int layer_axis, int layer_up,
                         Neighbours& nb) const {
  bool interior = true;
  for (int k = 0; k < D; ++k) interior = interior && c[k] > 0 && c[k] + 1 < n_[k];
  if (interior) {
    nb.shifted = false;
    // A local count (not nb.count, which the stores to nb.head could alias) keeps the loop to
    // a load, a store and an add per cell.
    auto take = [&](const auto& stencil) {
      int count = 0;
      const std::uint32_t* heads = head_.data() + cell;
      for (const std::int64_t off : stencil) {
        const std::uint32_t h = heads[off];
        nb.head[static_cast<std::size_t>(count)] = h;
        count += h != kNil;
      }
      nb.count = count;
    };
    if (layer_axis >= 0)
      take(layer_stencil_[static_cast<std::size_t>(2 * layer_axis + layer_up)]);
    else
      take(stencil_);
    return;
  }
  nb.count = 0;
  // Near the box edge: neighbour coordinates per axis, wrapped with an image shift across a
  // periodic boundary and dropped across a wall (or above the unbounded top row).
  nb.shifted = true;
  std::array<int, D> cnt{};
  std::array<std::array<std::uint32_t, 3>, D> nc{};
  std::array<std::array<double, 3>, D> sh{};
  std::uint32_t stride = 1;
  for (int k = 0; k < D; ++k) {
    const int o_lo = (k == layer_axis) ? (layer_up ? 1 : -1) : -1;
    const int o_hi = (k == layer_axis) ? o_lo : 1;
    for (int o = o_lo; o <= o_hi; ++o) {
      long q = static_cast<long>(c[k]) + o;
      double shift = 0;
      if (q < 0 || q >= static_cast<long>(n_[k])) {
        if (!periodic_[k]) continue;
        shift = q < 0 ? -L_[k] : L_[k];
        q = q < 0 ? q + n_[k] : q - n_[k];
      }
      nc[k][cnt[k]] = static_cast<std::uint32_t>(q) * stride;
      sh[k][cnt[k]] = shift;
      ++cnt[k];
    }
    stride *= n_[k];
  }
  auto add = [&](std::uint32_t index, const Vec<D>& shift) {
    const std::uint32_t h = head_[index];
    nb.head[nb.count] = h;
    nb.shift[nb.count] = shift;
    nb.count += h != kNil;
  };
  if constexpr (D == 2) {
    for (int a = 0; a < cnt[0]; ++a)
      for (int b = 0; b < cnt[1]; ++b) add(nc[0][a] + nc[1][b], {sh[0][a], sh[1][b]});
  } else {
    for (int a = 0; a < cnt[0]; ++a)
      for (int b = 0; b < cnt[1]; ++b)
        for (int d = 0; d < cnt[2]; ++d) add(nc[0][a] + nc[1][b] + nc[2][d], {sh[0][a], sh[1][b], sh[2][d]});
  }
}

template <int D>
const std::vector<std::uint32_t>& CellGrid<D>::morton_order() {
  if (!curve_.empty()) return curve_;
  // Morton (Z-order) key of the cell coordinates: neighbouring cells get nearby positions.
  auto spread = [](std::uint64_t v) {
    std::uint64_t r = 0;
    for (int b = 0; b < 21; ++b) r |= ((v >> b) & 1ull) << (D * b);
    return r;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(head_.size());
  for (std::uint32_t cell = 0; cell < head_.size(); ++cell) {
    const auto c = coords(cell);
    std::uint64_t m = 0;
    for (int k = 0; k < D; ++k) m |= spread(c[k]) << k;
    key[cell] = {m, cell};
  }
  std::sort(key.begin(), key.end());
  curve_.resize(key.size());
  for (std::size_t n = 0; n < key.size(); ++n) curve_[n] = key[n].second;
  return curve_;
}

}  // namespace gw::particles::detail
