#pragma once
// Indexed 4-ary min-heap (half the depth of a binary heap, the four children share a cache line) of one next-event time per particle. Entries carry the time next to
// the index so sifting touches only the heap array; pos_ maps particle -> heap slot so an
// event time can be changed in O(log N). Ties are broken by particle index, which makes the
// pop order a function of the contents only (needed for bit-exact checkpoint restarts).
#include <cstdint>
#include <vector>

namespace gw::particles {

class EventQueue {
 public:
  struct Entry {
    double time;
    std::uint32_t id;
  };

  void reset(std::size_t n) {
    heap_.resize(n);
    pos_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      heap_[i] = {0.0, i};
      pos_[i] = i;
    }
  }
  std::size_t size() const { return heap_.size(); }
  const Entry& top() const { return heap_[0]; }
  double time_of(std::uint32_t id) const { return heap_[pos_[id]].time; }

  /// Sets the time of `id` and restores the heap order.
  void update(std::uint32_t id, double t) {
    std::uint32_t k = pos_[id];
    const double old = heap_[k].time;
    heap_[k].time = t;
    if (t < old)
      sift_up(k);
    else
      sift_down(k);
  }

  /// Raw access for reordering and checkpoints.
  std::vector<Entry>& heap() { return heap_; }
  std::vector<std::uint32_t>& positions() { return pos_; }
  const std::vector<Entry>& heap() const { return heap_; }

  bool check() const {
    for (std::size_t k = 1; k < heap_.size(); ++k)
      if (less(heap_[k], heap_[(k - 1) / 4])) return false;
    for (std::size_t k = 0; k < heap_.size(); ++k)
      if (pos_[heap_[k].id] != k) return false;
    return true;
  }

 private:
  std::vector<Entry> heap_;
  std::vector<std::uint32_t> pos_;

  static bool less(const Entry& a, const Entry& b) {
    return a.time < b.time || (a.time == b.time && a.id < b.id);
  }
  void place(std::uint32_t k, const Entry& e) {
    heap_[k] = e;
    pos_[e.id] = k;
  }
  void sift_up(std::uint32_t k) {
    const Entry e = heap_[k];
    while (k > 0) {
      const std::uint32_t p = (k - 1) / 4;
      if (!less(e, heap_[p])) break;
      place(k, heap_[p]);
      k = p;
    }
    place(k, e);
  }
  void sift_down(std::uint32_t k) {
    const Entry e = heap_[k];
    const std::uint32_t n = static_cast<std::uint32_t>(heap_.size());
    while (true) {
      const std::uint32_t first = 4 * k + 1;
      if (first >= n) break;
      std::uint32_t c = first;
      const std::uint32_t last = first + 4 < n ? first + 4 : n;
      for (std::uint32_t q = first + 1; q < last; ++q)
        if (less(heap_[q], heap_[c])) c = q;
      if (!less(heap_[c], e)) break;
      place(k, heap_[c]);
      k = c;
    }
    place(k, e);
  }
};

}  // namespace gw::particles
