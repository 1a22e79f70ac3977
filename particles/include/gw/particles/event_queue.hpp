#pragma once
// Indexed 4-ary min-heap (half the depth of a binary heap; the four children of a node share one
// cache line, see kPad) of one next-event time per particle. Entries carry the time next to
// the index so sifting touches only the heap array; pos_ maps particle -> heap slot so an
// event time can be changed in O(log N). Ties are broken by particle index, which makes the
// pop order a function of the contents only (needed for bit-exact checkpoint restarts).
#include <cstdint>
#include <span>
#include <vector>

#include "gw/particles/detail/hot_allocator.hpp"

namespace gw::particles {

class EventQueue {
 public:
  struct Entry {
    double time;
    std::uint32_t id;
  };

  /// n entries {time 0, id i} (a valid heap).
  void reset(std::size_t n) {
    store_.assign(n + kPad, Entry{});
    pos_.resize(n);
    Entry* h = slots();
    for (std::uint32_t i = 0; i < n; ++i) {
      h[i] = {0.0, i};
      pos_[i] = i;
    }
  }
  /// Entries {times[i], i} in heap order (Floyd's bottom-up construction, O(n)).
  void rebuild(const std::vector<double>& times) {
    reset(times.size());
    Entry* h = slots();
    for (std::uint32_t i = 0; i < times.size(); ++i) h[i].time = times[i];
    for (std::size_t k = size() / 4 + 1; k-- > 0;)
      if (k < size()) sift_down(static_cast<std::uint32_t>(k));
  }
  std::size_t size() const { return pos_.size(); }
  const Entry& top() const { return slots()[0]; }
  double time_of(std::uint32_t id) const { return slots()[pos_[id]].time; }

  /// Sets the time of `id` and restores the heap order.
  void update(std::uint32_t id, double t) {
    std::uint32_t k = pos_[id];
    const double old = slots()[k].time;
    slots()[k].time = t;
    if (t < old)
      sift_up(k);
    else
      sift_down(k);
  }

  /// Raw access for reordering and checkpoints (size() entries; reset() first to resize).
  std::span<Entry> heap() { return {slots(), size()}; }
  std::span<const Entry> heap() const { return {slots(), size()}; }
  std::span<std::uint32_t> positions() { return pos_; }
  std::span<const std::uint32_t> positions() const { return pos_; }

  bool check() const {
    const Entry* h = slots();
    for (std::size_t k = 1; k < size(); ++k)
      if (less(h[k], h[(k - 1) / 4])) return false;
    for (std::size_t k = 0; k < size(); ++k)
      if (pos_[h[k].id] != k) return false;
    return true;
  }

 private:
  // The children of node k are 4k+1 .. 4k+4. Node k lives in slot k + kPad of the cache-line
  // aligned store, so the children occupy slots 4(k+1) .. 4(k+1)+3: one 64-byte line, and a
  // sift step costs one cache miss instead of two.
  static constexpr std::size_t kPad = 3;
  static_assert(sizeof(Entry) * 4 == detail::kCacheLine, "four heap entries per cache line");
  detail::HotVector<Entry> store_;
  detail::HotVector<std::uint32_t> pos_;

  Entry* slots() { return store_.data() + kPad; }
  const Entry* slots() const { return store_.data() + kPad; }

  static bool less(const Entry& a, const Entry& b) {
    return a.time < b.time || (a.time == b.time && a.id < b.id);
  }
  void place(std::uint32_t k, const Entry& e) {
    slots()[k] = e;
    pos_[e.id] = k;
  }
  void sift_up(std::uint32_t k) {
    const Entry* h = slots();
    const Entry e = h[k];
    while (k > 0) {
      const std::uint32_t p = (k - 1) / 4;
      if (!less(e, h[p])) break;
      place(k, h[p]);
      k = p;
    }
    place(k, e);
  }
  void sift_down(std::uint32_t k) {
    const Entry* h = slots();
    const Entry e = h[k];
    const std::uint32_t n = static_cast<std::uint32_t>(size());
    while (true) {
      const std::uint32_t first = 4 * k + 1;
      if (first >= n) break;
      std::uint32_t c = first;
      // Branches, not a branch-free tournament: the choice is mispredicted often, but a
      // predicted path lets the next level's (often missing) line load early; a branch-free
      // choice made every level wait for the last and was slower from N ~ 1e5 on.
      const std::uint32_t last = first + 4 < n ? first + 4 : n;
      for (std::uint32_t q = first + 1; q < last; ++q)
        if (less(h[q], h[c])) c = q;
      if (!less(h[c], e)) break;
      place(k, h[c]);
      k = c;
    }
    place(k, e);
  }
};

}  // namespace gw::particles
