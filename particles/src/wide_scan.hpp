#pragma once
// One level of the 3D pair scan (PairScan, pair_scan.hpp) with eight candidates per step in the
// lanes of an AVX-512 register (wide_scan_avx512.cpp, the only file built for that ISA).
//
// Only plain data crosses this interface: the file is compiled with -mavx512f, so any inline
// function it shared with the rest of the engine could be emitted there with AVX-512 code and
// picked by the linker for callers on a machine without it.
#include <cstdint>

namespace gw::particles::detail {

struct WideScan {
  const double* parts = nullptr;  // the particle array: 64-byte records x[3], v[3], t, (count, link)
  const double* xi = nullptr;     // the scanning particle's position and velocity now
  const double* vi = nullptr;
  double now = 0, g = 0;    // g != 0: partners fall (quadratic prediction)
  double d0 = 1, ri = 0.5;  // contact distance d0, or ri + diam[j] / 2 with `diam`
  double horizon = 0;       // best event so far - now: later contacts are pruned
  const double* diam = nullptr;   // per-particle diameters (polydisperse), else null
  const double* shift = nullptr;  // image shift of each neighbour cell (3 doubles), else null
  std::uint32_t self = 0;         // the scanning particle, never its own partner
};

// Outputs; each array needs room for n + 8 entries (whole registers are stored).
struct WideLevel {
  double* t;    // kept candidates, in candidate order: contact time (flight::pair_time + now),
  double* gap;  // r^2 - sigma^2 and r.w (for the prune against the best so far) and index
  double* b;
  std::uint32_t* j;
  std::uint32_t* next;       // the next level: list successors, in order
  std::uint32_t* next_cell;  // and the neighbour cell (image shift) of each
  int n_next = 0;
};

/// True if this CPU (and OS) runs the AVX-512 code.
bool wide_scan_supported();

/// Filters the n candidates ids[0..n) (in neighbour cells cells[0..n)) exactly as the portable
/// scan does: keeps the approaching pairs that do not miss and are not provably later than
/// `horizon`, with the same floating-point operations in the same order (the same bits), and
/// returns how many; fills out.next, next_cell and n_next with the list successors.
int wide_scan_level(const WideScan& s, const std::uint32_t* ids, const std::uint32_t* cells, int n, WideLevel& out);

}  // namespace gw::particles::detail
