#pragma once
// Calendar queue of one next-event time per particle (docs/particles.md, "Event queue").
//
// The time axis is cut into buckets of width w. A ring of B buckets holds the entries of the
// next B buckets as doubly linked lists through the particles' nodes, later entries wait in an
// overflow list, and the entries of the current bucket sit in a small indexed binary heap (the
// front) ordered by (time, id). Changing a time unlinks the node and links it where its new
// bucket says: O(1), a few independent cache lines, where a heap over all N particles walks
// log N levels of mostly missing lines with mispredicted branches in between.
//
// Ordering: the bucket number of t (t / w truncated) is monotonic in t, so every entry outside
// the front is later than every entry in it, and top() is the least (time, id) of all entries.
// The pop order is therefore a function of the times only (not of w or of the update history),
// which bit-exact checkpoint restarts rely on. w is tuned from the spread of the times (about
// kPerBucket entries per bucket) at every rebuild(), and the queue retunes itself when the event
// rate has drifted (cooling, heating) so far that buckets are crowded or mostly empty.
#include <array>
#include <cstdint>
#include <vector>

#include "gw/particles/detail/hot_allocator.hpp"

namespace gw::particles {

class EventQueue {
 public:
  static constexpr std::uint32_t kNil = 0xffffffffu;
  struct Entry {
    double time;
    std::uint32_t id;
  };

  /// n entries {time 0, id i}.
  void reset(std::size_t n) { rebuild(std::vector<double>(n, 0.0)); }
  /// Entries {times[i], i}; chooses the bucket width from the times (O(n + B)).
  void rebuild(const std::vector<double>& times);
  /// Rebuilds from the current times, retuning the bucket width (the order is unchanged).
  void retune() { rebuild(times()); }

  std::size_t size() const { return nil_; }
  /// The least (time, id); size() must be > 0.
  const Entry& top() const { return front_[0]; }
  double time_of(std::uint32_t id) const { return nodes_[id].time; }
  /// The ids that will most likely follow top(), hints for prefetching (kNil: none at hand).
  /// With another entry in the front, the next one is known (unless an update comes earlier);
  /// otherwise it is in the next bucket, and its first two entries are the guesses (the first
  /// one's node was written at its insertion, lately, so it is mostly in cache).
  std::array<std::uint32_t, 2> likely_next() const {
    if (front_.size() > 2) return {less(front_[2], front_[1]) ? front_[2].id : front_[1].id, kNil};
    if (front_.size() == 2) return {front_[1].id, kNil};
    const std::uint32_t head = bucket_[static_cast<std::uint64_t>(now_bucket_ + 1) & mask_];
    const std::uint32_t second = nodes_[head].next;  // the end node's link if the bucket is empty
    return {head != nil_ ? head : kNil, head != nil_ && second != nil_ ? second : kNil};
  }
  /// Starts loading id's node (before an update of id).
  void prefetch(std::uint32_t id) const { __builtin_prefetch(&nodes_[id]); }
  /// Starts loading what unlinking id will touch, once its node is at hand: its neighbours in
  /// its bucket list, or the bucket's head.
  void prefetch_links(std::uint32_t id) const {
    const Node& x = nodes_[id];
    const std::int64_t k = bucket_of(x.time);
    if (k <= now_bucket_) return;  // in the front (L1)
    if (x.prev != nil_)
      __builtin_prefetch(&nodes_[x.prev]);
    else
      __builtin_prefetch(&list_head_at(k));
    __builtin_prefetch(&nodes_[x.next]);  // the end node when x is last
  }
  /// The time of every id (checkpoints, reordering).
  std::vector<double> times() const;
  double bucket_width() const { return 1.0 / inv_width_; }
  /// Bytes held (nodes, ring, front).
  std::size_t bytes() const;

  /// Sets the time of `id` (amortised O(1)).
  void update(std::uint32_t id, double t) {
    remove(id);
    nodes_[id].time = t;
    insert(id);
    while (front_.empty()) advance();
    if (++updates_ >= next_tuning_check_) check_tuning();
  }

  /// Internal consistency: every id exactly once, where its bucket number says; the lists and
  /// the front heap consistent with the nodes.
  bool check() const;

 private:
  struct Node {
    double time;
    std::uint32_t next;  // list: next node (nil_: last)
    std::uint32_t prev;  // list: previous node (nil_: first); front: position in the heap
  };

  // One node per id, and one more at index nil_ = size(): the end of every list. Back links to
  // it are written without a test (its prev is never read, its next stays nil_), which saves a
  // mispredicted branch or two per update.
  detail::HotVector<Node> nodes_;
  std::uint32_t nil_ = 0;
  detail::HotVector<std::uint32_t> bucket_;  // ring: first node of each bucket
  std::uint64_t mask_ = 0;                   // B - 1 (B a power of two)
  std::uint32_t overflow_ = 0;               // entries with bucket >= lap_end_
  std::vector<Entry> front_;                 // min-heap by (time, id): entries with bucket <= now_bucket_
  std::int64_t now_bucket_ = 0;              // the bucket being executed
  std::int64_t lap_end_ = 0;                 // the ring holds buckets now_bucket_ + 1 .. lap_end_ - 1
  std::uint64_t ring_count_ = 0;             // entries in ring buckets
  double inv_width_ = 1.0;
  // Self-tuning: buckets stepped and entries pushed into the front since the last tuning.
  std::uint64_t updates_ = 0, next_tuning_check_ = 0, stepped_ = 0, pushed_ = 0;

  // Truncation of t / w: monotonic in t; huge times and NaN share one last bucket.
  std::int64_t bucket_of(double t) const {
    constexpr double kHuge = 0x1p62;
    const double x = t * inv_width_;
    if (x < kHuge && x > -kHuge) return static_cast<std::int64_t>(x);
    return x <= -kHuge ? -static_cast<std::int64_t>(kHuge) : static_cast<std::int64_t>(kHuge);
  }
  static bool less(const Entry& a, const Entry& b) {
    return a.time < b.time || (a.time == b.time && a.id < b.id);
  }
  std::uint32_t& list_head(std::int64_t k) {
    return k < lap_end_ ? bucket_[static_cast<std::uint64_t>(k) & mask_] : overflow_;
  }
  const std::uint32_t& list_head_at(std::int64_t k) const {
    return k < lap_end_ ? bucket_[static_cast<std::uint64_t>(k) & mask_] : overflow_;
  }

  /// Links id where its bucket number says: front, ring bucket or overflow list.
  void insert(std::uint32_t id) {
    const std::int64_t k = bucket_of(nodes_[id].time);
    if (k <= now_bucket_) {
      front_push(id);
      return;
    }
    ring_count_ += k < lap_end_;
    std::uint32_t& head = list_head(k);
    nodes_[id].next = head;
    nodes_[id].prev = nil_;
    nodes_[head].prev = id;
    head = id;
  }
  /// Unlinks id from where its bucket number says it is.
  void remove(std::uint32_t id) {
    const Node& x = nodes_[id];
    const std::int64_t k = bucket_of(x.time);
    if (k <= now_bucket_) {
      front_remove(x.prev);
      return;
    }
    ring_count_ -= k < lap_end_;
    if (x.prev != nil_)
      nodes_[x.prev].next = x.next;
    else
      list_head(k) = x.next;
    nodes_[x.next].prev = x.prev;
  }

  void front_place(std::size_t k, const Entry& e) {
    front_[k] = e;
    nodes_[e.id].prev = static_cast<std::uint32_t>(k);
  }
  void front_push(std::uint32_t id);
  void front_remove(std::size_t k);
  void front_sift(std::size_t k);  // restores the heap order around position k

  void advance();       // the next bucket into the front (at a new lap: overflow into the ring)
  void redistribute();  // start of a lap: the overflow entries of the new lap into the ring
  void check_tuning();  // retune when the buckets are much fuller or emptier than intended
};

}  // namespace gw::particles
