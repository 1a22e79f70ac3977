#pragma once
// The pair scan of the engine (engine.hpp): the earliest pair event of one particle among the
// particles of its neighbour cells (CellGrid::Neighbours), by the portable scan or, in 3D on a
// CPU with AVX-512, the wide one (wide_scan.hpp). Both give the same event, bit for bit.
//
// The cell lists are walked level by level: first the head of every non-empty cell, then every
// second member, and so on. The loads of one level do not depend on each other, so their (often
// missing) particle lines are in flight together, and no branch depends on a list's length.
// Kept for the root are the approaching candidates that do not miss (disc > 0, the test of
// pair_time) and whose lower bound on the contact time, gap / (2 |b|) (sqrt(disc) <= |b|), is
// below the best pair or wall event so far (never pruned against the crossing, so the kept best
// stays exact across crossings): about 3 of the 26 candidates per event in the gas at packing
// 0.3. The choice is the least time, the first found on a tie, which pruning cannot change.
#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "cell_grid.hpp"
#include "gw/particles/free_flight.hpp"
#include "records.hpp"
#include "wide_scan.hpp"

namespace gw::particles::detail {

// The cell of each entry of a pair scan's first level: entry k (nb.head[k]) is in cell k of nb;
// the entries past `cells` are padding.
template <class T, std::size_t N>
constexpr std::array<T, N> first_level_cells(int cells) {
  std::array<T, N> a{};
  for (int k = 0; k < cells; ++k) a[static_cast<std::size_t>(k)] = static_cast<T>(k);
  return a;
}

// Prefetch policy of the scan: every particle line of a level is requested as soon as its index
// is known (the first level from the list heads, each next level from the links the current one
// reads), so the misses of a level overlap.
template <int D>
inline void prefetch_lines(const Particle<D>* parts, const std::uint32_t* ids, int n) {
  for (int k = 0; k < n; ++k) __builtin_prefetch(&parts[ids[k]]);
}

template <int D>
class PairScan {
 public:
  using Neighbours = typename CellGrid<D>::Neighbours;
  static constexpr int kStencil = CellGrid<D>::kStencil;

  /// What a scan reads of the engine's state.
  struct State {
    const Particle<D>* parts;
    double now, g;
    double d0;            // the common diameter (monodisperse)
    const double* diam;   // per-particle diameters (polydisperse), else null
  };

  /// The wide scan where it exists (3D, AVX-512 in this build and on this CPU) unless
  /// `portable`; otherwise the portable one.
  void choose(bool portable) {
#if GW_WIDE_SCAN
    wide_ = D == 3 && !portable && wide_scan_supported();
#else
    (void)portable;
#endif
  }
  bool wide() const { return wide_; }

  /// Best pair event of i (state xi, vi at s.now) among the particles of the cells in nb,
  /// improving ev (which holds the best pair or wall event so far).
  void scan(const State& s, std::uint32_t i, const Vec<D>& xi, const Vec<D>& vi, Neighbours& nb, Event& ev) const {
    if (wide_) scan_wide(s, i, xi, vi, nb, ev);
    else scan_portable(s, i, xi, vi, nb, ev);
  }

 private:
  // Candidates go two at a time through the lanes of one vector register (the same operations in
  // the same order as one at a time, so the same bits), each reduced without a branch to what its
  // contact time needs.
  // Out of line, as the engine's member scans were: inlined into the scheduler they cost the
  // gas 2 % (in-process A/B).
  [[gnu::noinline]] void scan_portable(const State& s, std::uint32_t i, const Vec<D>& xi, const Vec<D>& vi,
                                       Neighbours& nb, Event& ev) const;
  // The same scan (3D) with each level filtered eight candidates at a time (wide_scan_level,
  // AVX-512): the same candidates in the same order, the same kept pairs, pruned against the best
  // event at the start of each level; their contact times come computed from the lanes (the same
  // operations as flight::pair_time), so only the comparisons with the best are left here, each
  // with the prune against the best as it improves, as in the portable scan.
  [[gnu::noinline]] void scan_wide(const State& s, std::uint32_t i, const Vec<D>& xi, const Vec<D>& vi,
                                   const Neighbours& nb, Event& ev) const;

  bool wide_ = false;
};

template <int D>
void PairScan<D>::scan_portable(const State& s, std::uint32_t i, const Vec<D>& xi, const Vec<D>& vi, Neighbours& nb,
                                Event& ev) const {
  const Particle<D>* parts = s.parts;
  const double now = s.now, g = s.g, d0 = s.d0;
  const double* diam = s.diam;
  const double ri = (diam ? diam[i] : d0) / 2;
  struct Root {
    double b, r2, w2;
    std::uint32_t j;
  };
  using v2 = double __attribute__((vector_size(16)));  // GCC/Clang vector: SSE2 on any x86-64
  std::array<Root, kStencil + 1> roots;                // + 1 everywhere: room for the padding
  // The levels in turn: particle indices (the first level is nb.head) and the cell in nb (image
  // shift) of each one's list.
  static constexpr auto kFirstLevelCells = first_level_cells<std::uint8_t, kStencil + 1>(kStencil);
  std::array<std::uint32_t, kStencil + 1> ids_a, ids_b;
  std::array<std::array<std::uint8_t, kStencil + 1>, 2> cells;
  cells[0] = kFirstLevelCells;
  std::uint32_t* level = nb.head.data();
  std::uint32_t* next = ids_a.data();
  int n_level = nb.count;
  prefetch_lines(parts, level, n_level);
  // `gravity` and `shifted` are compile-time flags: the gravity-free gas pays nothing for the
  // quadratic terms of the partner's prediction and an interior cell nothing for image shifts.
  auto walk = [&](auto gravity, auto shifted) {
    for (int cur = 0; n_level > 0; cur ^= 1) {
      auto& level_cell = cells[static_cast<std::size_t>(cur)];
      auto& next_cell = cells[static_cast<std::size_t>(cur ^ 1)];
      // An odd level is padded with i itself, which is never kept (j != i) and has no successor.
      level[n_level] = i;
      level_cell[static_cast<std::size_t>(n_level)] = 0;
      const double horizon = ev.time - now;
      int n_next = 0, n_roots = 0;
      for (int m = 0; m < n_level; m += 2) {
        const std::uint32_t j0 = level[m], j1 = level[m + 1];
        const Particle<D>& q0 = parts[j0];
        const Particle<D>& q1 = parts[j1];
        const std::uint32_t n0 = q0.next, n1 = q1.next;
        // The next level's lines start loading now (an end of list prefetches a line at hand).
        __builtin_prefetch(&parts[n0 != kNil ? n0 : j0]);
        __builtin_prefetch(&parts[n1 != kNil ? n1 : j1]);
        next[n_next] = n0;
        next_cell[static_cast<std::size_t>(n_next)] = level_cell[static_cast<std::size_t>(m)];
        n_next += n0 != kNil;
        next[n_next] = n1;
        next_cell[static_cast<std::size_t>(n_next)] = level_cell[static_cast<std::size_t>(m + 1)];
        n_next += (n1 != kNil) & (m + 1 < n_level);
        const v2 dt = now - v2{q0.t, q1.t};
        v2 b = {0, 0}, r2 = {0, 0}, w2 = {0, 0};
        for (int k = 0; k < D; ++k) {
          const v2 v = {q0.v[k], q1.v[k]};
          v2 xj = v2{q0.x[k], q1.x[k]} + v * dt;
          if constexpr (decltype(shifted)::value)
            xj += v2{nb.shift[level_cell[static_cast<std::size_t>(m)]][k],
                     nb.shift[level_cell[static_cast<std::size_t>(m + 1)]][k]};
          v2 vj = v;
          if constexpr (decltype(gravity)::value) {
            if (k == D - 1) {
              xj -= 0.5 * g * dt * dt;
              vj -= g * dt;
            }
          }
          const v2 r = xi[k] - xj, w = vi[k] - vj;
          b += r * w;
          r2 += r * r;
          w2 += w * w;
        }
        const v2 sigma = diam ? v2{ri + diam[j0] / 2, ri + diam[j1] / 2} : v2{d0, d0};
        const v2 gap = r2 - sigma * sigma;
        const auto hit = (gap <= 0) | (b * b - w2 * gap > 0);  // as pair_time decides a miss
        const auto far = (gap > 0) & (gap >= -2 * b * horizon);
        const auto keep = (b < 0) & hit & ~far;  // lanes: 0 or -1
        roots[static_cast<std::size_t>(n_roots)] = Root{b[0], r2[0], w2[0], j0};
        n_roots += static_cast<int>(keep[0] & (j0 != i));
        roots[static_cast<std::size_t>(n_roots)] = Root{b[1], r2[1], w2[1], j1};
        n_roots += static_cast<int>(keep[1] & (j1 != i));
      }
      for (int m = 0; m < n_roots; ++m) {
        const Root& a = roots[static_cast<std::size_t>(m)];
        const double sigma = diam ? ri + diam[a.j] / 2 : d0;
        const double gap = a.r2 - sigma * sigma;
        if (gap > 0 && gap >= -2 * a.b * (ev.time - now)) continue;  // the best improved since
        const double t = now + flight::pair_time(a.b, a.r2, a.w2, sigma);
        if (t < ev.time) ev.time = t, ev.type = kPair, ev.partner = a.j, ev.partner_count = parts[a.j].count;
      }
      n_level = n_next;
      level = next;
      next = next == ids_a.data() ? ids_b.data() : ids_a.data();
    }
  };
  if (g != 0) {
    if (nb.shifted) walk(std::true_type{}, std::true_type{});
    else walk(std::true_type{}, std::false_type{});
  } else {
    if (nb.shifted) walk(std::false_type{}, std::true_type{});
    else walk(std::false_type{}, std::false_type{});
  }
}

template <int D>
void PairScan<D>::scan_wide(const State& s, std::uint32_t i, const Vec<D>& xi, const Vec<D>& vi, const Neighbours& nb,
                            Event& ev) const {
  // The record layout the transpose in wide_scan_avx512.cpp reads: x, v, t, counter, link.
  static_assert(D != 3 || (sizeof(Particle<D>) == 64 && alignof(Particle<D>) == 64 &&
                           offsetof(Particle<D>, x) == 0 && offsetof(Particle<D>, v) == 24 &&
                           offsetof(Particle<D>, t) == 48 && offsetof(Particle<D>, count) == 56 &&
                           offsetof(Particle<D>, next) == 60));
  static constexpr int kRoom = kStencil + 8;  // a level holds at most kStencil entries; + 8: whole stores
  static constexpr auto kFirstLevelCells = first_level_cells<std::uint32_t, kRoom>(kStencil);
  std::array<std::array<std::uint32_t, kRoom>, 2> ids, cells;
  std::array<double, kRoom> t, gap, b;
  std::array<std::uint32_t, kRoom> js;
  const Particle<D>* parts = s.parts;
  WideScan w;
  w.parts = reinterpret_cast<const double*>(parts);
  w.xi = xi.data();
  w.vi = vi.data();
  w.now = s.now;
  w.g = s.g;
  w.d0 = s.d0;
  w.ri = (s.diam ? s.diam[i] : s.d0) / 2;
  w.diam = s.diam;
  w.shift = nb.shifted ? nb.shift[0].data() : nullptr;
  w.self = i;
  const std::uint32_t* level = nb.head.data();
  const std::uint32_t* level_cell = kFirstLevelCells.data();
  int n_level = nb.count;
  prefetch_lines(parts, level, n_level);
  for (std::size_t cur = 0; n_level > 0; cur ^= 1) {
    w.horizon = ev.time - s.now;
    WideLevel out{t.data(), gap.data(), b.data(), js.data(), ids[cur].data(), cells[cur].data()};
    const int n_roots = wide_scan_level(w, level, level_cell, n_level, out);
    prefetch_lines(parts, out.next, out.n_next);
    for (std::size_t m = 0; m < static_cast<std::size_t>(n_roots); ++m) {
      if (gap[m] > 0 && gap[m] >= -2 * b[m] * (ev.time - s.now)) continue;  // the best improved since
      if (t[m] < ev.time) ev.time = t[m], ev.type = kPair, ev.partner = js[m], ev.partner_count = parts[js[m]].count;
    }
    level = out.next;
    level_cell = out.next_cell;
    n_level = out.n_next;
  }
}

}  // namespace gw::particles::detail
