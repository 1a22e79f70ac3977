#include "gw/particles/event_queue.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace gw::particles {

namespace {

// Intended entries per bucket near the earliest time: few, so the front stays tiny and a bucket
// is drained in a cache miss or two, but not so few that most steps find an empty bucket.
constexpr double kPerBucket = 2.0;

// Bucket width for kPerBucket entries per bucket: half the finite times lie in
// [t_min, t_median]. Keeps `current` when the times show no spread (fewer than 2, all tied).
double tuned_width(const std::vector<double>& times, double current) {
  std::vector<double> f;
  f.reserve(times.size());
  for (const double t : times)
    if (std::isfinite(t)) f.push_back(t);
  if (f.size() < 2) return current;
  const double t0 = *std::min_element(f.begin(), f.end());
  const auto m = f.size() / 2;
  std::nth_element(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(m), f.end());
  const double span = f[m] - t0;
  if (!(span > 0)) return current;
  // Not below 1e-12 of the time itself, so t / w stays far from the bucket-number limit.
  return std::max(kPerBucket * span / static_cast<double>(m), 1e-12 * std::max(1.0, std::fabs(t0)));
}

}  // namespace

void EventQueue::rebuild(const std::vector<double>& times) {
  const std::size_t n = times.size();
  inv_width_ = 1.0 / tuned_width(times, 1.0 / inv_width_);
  const std::uint64_t B = std::bit_ceil(std::max<std::uint64_t>(16, n));
  mask_ = B - 1;
  nil_ = static_cast<std::uint32_t>(n);
  nodes_.assign(n + 1, Node{0.0, nil_, nil_});
  bucket_.assign(B, nil_);
  front_.clear();
  front_.shrink_to_fit();  // reset() had every entry in the front
  overflow_ = nil_;
  ring_count_ = 0;
  now_bucket_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    nodes_[i].time = times[i];
    now_bucket_ = i == 0 ? bucket_of(times[i]) : std::min(now_bucket_, bucket_of(times[i]));
  }
  lap_end_ = now_bucket_ + static_cast<std::int64_t>(B);
  for (std::uint32_t i = 0; i < n; ++i) insert(i);
  stepped_ = pushed_ = 0;
  next_tuning_check_ = updates_ + 4 * n + 64;
}

std::vector<double> EventQueue::times() const {
  std::vector<double> t(size());
  for (std::size_t i = 0; i < size(); ++i) t[i] = nodes_[i].time;
  return t;
}

std::size_t EventQueue::bytes() const {
  return nodes_.capacity() * sizeof(Node) + bucket_.capacity() * sizeof(std::uint32_t) +
         front_.capacity() * sizeof(Entry);
}

// ---------------------------------------------------------------- front (indexed binary heap)

void EventQueue::front_push(std::uint32_t id) {
  front_.push_back({nodes_[id].time, id});
  nodes_[id].prev = static_cast<std::uint32_t>(front_.size() - 1);
  front_sift(front_.size() - 1);
  ++pushed_;
}

void EventQueue::front_remove(std::size_t k) {
  const Entry last = front_.back();
  front_.pop_back();
  if (k == front_.size()) return;
  front_place(k, last);
  front_sift(k);
}

void EventQueue::front_sift(std::size_t k) {
  const Entry e = front_[k];
  while (k > 0 && less(e, front_[(k - 1) / 2])) {
    front_place(k, front_[(k - 1) / 2]);
    k = (k - 1) / 2;
  }
  while (true) {
    std::size_t c = 2 * k + 1;
    if (c >= front_.size()) break;
    if (c + 1 < front_.size() && less(front_[c + 1], front_[c])) ++c;
    if (!less(front_[c], e)) break;
    front_place(k, front_[c]);
    k = c;
  }
  front_place(k, e);
}

// ---------------------------------------------------------------- buckets

void EventQueue::advance() {
  if (ring_count_ == 0) {
    // Nothing before the end of this lap: start the next lap at the earliest overflow bucket
    // instead of stepping through empty buckets (sparse or widely spread times).
    std::int64_t first = std::numeric_limits<std::int64_t>::max();
    for (std::uint32_t n = overflow_; n != nil_; n = nodes_[n].next)
      first = std::min(first, bucket_of(nodes_[n].time));
    now_bucket_ = std::max(now_bucket_, first - 1);
    lap_end_ = now_bucket_ + 1;
  }
  ++now_bucket_;
  ++stepped_;
  if (now_bucket_ >= lap_end_) redistribute();
  std::uint32_t& head = bucket_[static_cast<std::uint64_t>(now_bucket_) & mask_];
  for (std::uint32_t n = head; n != nil_;) {
    const std::uint32_t next = nodes_[n].next;
    --ring_count_;
    front_push(n);
    n = next;
  }
  head = nil_;
  // The next bucket's first node, for the next call: its list walk is a chain of misses.
  const std::uint32_t ahead = bucket_[static_cast<std::uint64_t>(now_bucket_ + 1) & mask_];
  __builtin_prefetch(&nodes_[ahead]);
}

void EventQueue::redistribute() {
  lap_end_ = now_bucket_ + static_cast<std::int64_t>(mask_ + 1);
  std::uint32_t n = overflow_;
  overflow_ = nil_;
  while (n != nil_) {
    const std::uint32_t next = nodes_[n].next;
    insert(n);
    n = next;
  }
}

void EventQueue::check_tuning() {
  // Entries per bucket since the last tuning; one step more, so that a width so large that the
  // front takes everything (no step at all) counts as crowded.
  const double per = static_cast<double>(pushed_) / static_cast<double>(stepped_ + 1);
  if (per > 8 * kPerBucket || (stepped_ >= 64 && per < kPerBucket / 8)) {
    retune();  // resets the counters and the next check
    return;
  }
  stepped_ = pushed_ = 0;
  next_tuning_check_ = updates_ + 4 * size() + 64;
}

bool EventQueue::check() const {
  const std::size_t n = size();
  std::vector<int> seen(n, 0);
  for (std::size_t k = 0; k < front_.size(); ++k) {
    const Entry& e = front_[k];
    if (e.id >= n || nodes_[e.id].time != e.time || nodes_[e.id].prev != k) return false;
    if (bucket_of(e.time) > now_bucket_ || (k > 0 && less(e, front_[(k - 1) / 2]))) return false;
    ++seen[e.id];
  }
  std::uint64_t in_ring = 0;
  auto walk = [&](std::uint32_t head, auto belongs) {
    std::uint32_t prev = nil_;
    for (std::uint32_t id = head; id != nil_; prev = id, id = nodes_[id].next) {
      if (id >= n || nodes_[id].prev != prev || !belongs(bucket_of(nodes_[id].time))) return false;
      if (++seen[id] > 1) return false;  // also ends a cycle
    }
    return true;
  };
  for (std::uint64_t b = 0; b <= mask_; ++b) {
    const bool ok = walk(bucket_[b], [&](std::int64_t k) {
      ++in_ring;
      return k > now_bucket_ && k < lap_end_ && (static_cast<std::uint64_t>(k) & mask_) == b;
    });
    if (!ok) return false;
  }
  if (in_ring != ring_count_ || !walk(overflow_, [&](std::int64_t k) { return k >= lap_end_; })) return false;
  return std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }) && (n == 0 || !front_.empty());
}

}  // namespace gw::particles
