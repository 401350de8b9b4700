#pragma once
// The open lists behind the grid searches. Both use lazy deletion: a node whose g improves is
// pushed again and its older entries are skipped by the caller when they surface (the node is
// closed by then). Neither allocates once warmed up.

#include <algorithm>
#include <bit>
#include <concepts>
#include <cstdint>
#include <vector>

#include "rstar/core/cost_model.hpp"

namespace rstar::core::detail {

/// What the searches need from an open list.
template <class Q>
concept OpenList = requires(Q q, const Q cq, Cost key, Cost g, std::uint32_t node) {
  q.clear();
  q.push(key, g, node);
  { cq.empty() } -> std::same_as<bool>;
  { q.pop() } -> std::same_as<std::uint32_t>;
};

/// An exact bucket queue for integer keys: a power-of-two ring of buckets that covers every key in
/// the queue, grown (rarely, during warm-up) when the spread of keys outgrows it. Keys may go down
/// as well as up (weighted A* needs that). Within a bucket the last pushed pops first, which
/// prefers deeper nodes among equal keys. With costs 10/14 A*'s keys span at most 2·c_d + 1,
/// so the ring stays at 64 buckets and push/pop are a few instructions.
class BucketQueue {
 public:
  BucketQueue() : buckets_(64), mask_(63) {}

  void clear() {
    if (size_ != 0) {
      for (Cost k = lo_; k <= hi_; ++k)
        buckets_[static_cast<std::size_t>(k) & mask_].clear();
    }
    size_ = 0;
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  void push(Cost key, Cost /*g*/, std::uint32_t node) {
    if (size_ == 0) {
      lo_ = hi_ = key;
    } else if (key < lo_ || key > hi_) {
      const Cost lo = std::min(lo_, key);
      const Cost hi = std::max(hi_, key);
      if (static_cast<std::uint64_t>(hi - lo) > mask_)
        grow(static_cast<std::uint64_t>(hi - lo) + 1);
      lo_ = lo;
      hi_ = hi;
    }
    buckets_[static_cast<std::size_t>(key) & mask_].push_back(node);
    ++size_;
  }

  /// Smallest key; the queue must not be empty.
  Cost min_key() {
    while (buckets_[static_cast<std::size_t>(lo_) & mask_].empty())
      ++lo_;
    return lo_;
  }

  std::uint32_t pop() {
    auto& bucket = buckets_[static_cast<std::size_t>(min_key()) & mask_];
    const std::uint32_t node = bucket.back();
    bucket.pop_back();
    --size_;
    return node;
  }

  /// Visits every entry (stale ones included) as (key, node).
  template <class F>
  void for_each(F&& f) const {
    if (size_ == 0) return;
    for (Cost k = lo_; k <= hi_; ++k) {
      for (std::uint32_t n : buckets_[static_cast<std::size_t>(k) & mask_])
        f(k, n);
    }
  }

 private:
  void grow(std::uint64_t span) {
    const std::size_t capacity = std::bit_ceil(static_cast<std::size_t>(span) * 2);
    std::vector<std::vector<std::uint32_t>> next(capacity);
    const std::size_t next_mask = capacity - 1;
    for (Cost k = lo_; k <= hi_; ++k) {
      next[static_cast<std::size_t>(k) & next_mask] =
          std::move(buckets_[static_cast<std::size_t>(k) & mask_]);
    }
    // Keep the spare buckets' capacity out of the way: they were empty.
    buckets_ = std::move(next);
    mask_ = next_mask;
  }

  std::vector<std::vector<std::uint32_t>> buckets_;
  std::size_t mask_;
  Cost lo_ = 0;
  Cost hi_ = 0;
  std::size_t size_ = 0;
};

/// A binary heap of (key, g, node), smallest key first and, among equal keys, largest g first.
/// Used where keys are too spread for buckets (the octile model's scaled costs).
class BinaryHeap {
 public:
  void clear() { entries_.clear(); }
  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }

  void push(Cost key, Cost g, std::uint32_t node) {
    entries_.push_back({key, g, node});
    std::push_heap(entries_.begin(), entries_.end(), Later{});
  }
  Cost min_key() const { return entries_.front().key; }
  std::uint32_t pop() {
    std::pop_heap(entries_.begin(), entries_.end(), Later{});
    const std::uint32_t node = entries_.back().node;
    entries_.pop_back();
    return node;
  }
  template <class F>
  void for_each(F&& f) const {
    for (const auto& e : entries_)
      f(e.key, e.node);
  }

 private:
  struct Entry {
    Cost key;
    Cost g;
    std::uint32_t node;
  };
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const {
      return a.key != b.key ? a.key > b.key : a.g < b.g;
    }
  };
  std::vector<Entry> entries_;
};

/// A radix heap (Ahuja, Mehlhorn, Orlin & Tarjan 1990) for monotone integer keys: every pushed
/// key must be at least the last popped one, which holds for A* with a consistent heuristic.
/// 65 buckets by the highest bit in which a key differs from the last popped key; each entry moves
/// down at most 64 times, so push is O(1) and pop amortised O(log C) for any key range. A* with
/// the octile model's scaled costs uses it, where keys are too spread for buckets.
class RadixHeap {
 public:
  void clear() {
    for (auto& b : buckets_)
      b.clear();
    size_ = 0;
    last_ = 0;
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  void push(Cost key, Cost /*g*/, std::uint32_t node) {
    buckets_[bucket_of(static_cast<std::uint64_t>(key))].push_back(
        {static_cast<std::uint64_t>(key), node});
    ++size_;
  }
  Cost min_key() {
    refill();
    return static_cast<Cost>(last_);
  }
  std::uint32_t pop() {
    refill();
    const std::uint32_t node = buckets_[0].back().node;
    buckets_[0].pop_back();
    --size_;
    return node;
  }
  template <class F>
  void for_each(F&& f) const {
    for (const auto& b : buckets_) {
      for (const auto& e : b)
        f(static_cast<Cost>(e.key), e.node);
    }
  }

 private:
  struct Entry {
    std::uint64_t key;
    std::uint32_t node;
  };
  std::size_t bucket_of(std::uint64_t key) const {
    return key == last_ ? 0 : 64 - static_cast<std::size_t>(std::countl_zero(key ^ last_));
  }
  void refill() {
    if (!buckets_[0].empty()) return;
    std::size_t i = 1;
    while (buckets_[i].empty())
      ++i;
    std::uint64_t lowest = UINT64_MAX;
    for (const auto& e : buckets_[i])
      lowest = std::min(lowest, e.key);
    last_ = lowest;
    for (const auto& e : buckets_[i])
      buckets_[bucket_of(e.key)].push_back(e);
    buckets_[i].clear();
  }
  std::vector<Entry> buckets_[65];
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
};

static_assert(OpenList<BucketQueue>);
static_assert(OpenList<RadixHeap>);
static_assert(OpenList<BinaryHeap>);

}  // namespace rstar::core::detail
