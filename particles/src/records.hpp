#pragma once
// The engine's per-particle records (engine.hpp), shared by the pieces that read them: the cell
// grid's lists, the pair scan and the checkpoint (which stores them verbatim).
#include <cstdint>

#include "gw/particles/observer.hpp"

namespace gw::particles::detail {

inline constexpr std::uint32_t kNil = 0xffffffffu;  // end of a cell list, no particle

// Hot per-particle data: exactly one cache line in 3D (the AVX-512 scan loads it whole).
template <int D>
struct alignas(D == 3 ? 64 : 16) Particle {
  Vec<D> x;
  Vec<D> v;
  double t;             // local time of (x, v)
  std::uint32_t count;  // collisions of this particle (event invalidation, RNG counter)
  std::uint32_t next;   // next particle in the same cell (list link kept in the same line)
};

enum EventType : std::uint8_t { kNone = 0, kPair = 1, kWallEvent = 2 };

// Each particle keeps its best pair-or-wall event and its next cell crossing; the queue holds
// the earlier of the two. After a crossing the best event is kept if its partner is unchanged
// and only the newly adjacent layer of cells is scanned.
struct Event {
  double time;                  // time of the best pair or wall event
  std::uint32_t partner;        // pair: partner index; wall: 2 * axis + side (1 = upper)
  std::uint32_t partner_count;  // partner's counter when scheduled
  std::uint8_t type;            // kNone, kPair, kWallEvent
  std::uint8_t cross;           // next cell crossing: 2 * axis + (1 = upward)
  std::uint8_t crossing_first;  // the queued event is the crossing
};

// A particle's event and its place in the cell lists, in one record (two per line): at
// N >= 1e5, where separate arrays cost a missing line each, 5-8 % less time per event; a
// 4-byte cell index array was faster only at N <= 1e4 (docs/history.md, commit 86ccc55).
// Beside the event rather than in it, so that copying the event never reads the fields a
// crossing has just written.
struct EventSlot {
  Event event;
  std::uint32_t cell;       // linear index of the particle's cell
  std::uint32_t cell_prev;  // previous particle in that cell's list (kNil: the first)
};

}  // namespace gw::particles::detail
