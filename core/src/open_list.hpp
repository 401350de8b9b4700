#pragma once
// The open lists behind the grid searches. All use lazy deletion: a node whose g improves is
// pushed again and its older entries are skipped by the caller when they surface (the node is
// closed by then). None allocates once warmed up.
//
// Memory is bounded by the cells, never by the keys' spread: every open list keeps its entries in
// one flat array whose capacity never exceeds the limit given to reset() (the search's own bound
// on live entries, see weighted_astar), and the bucket ring never outgrows kMaxRingBuckets.
// Work that is not one entry per push or pop (scanning empty buckets, moving a ring) is counted
// and handed to the search by take_work(), which charges it to the query's budget.

#include <algorithm>
#include <bit>
#include <concepts>
#include <cstdint>
#include <iterator>
#include <utility>
#include <vector>

#include "rstar/core/cost_model.hpp"

namespace rstar::core::detail {

/// What the searches need from an open list.
template <class Q>
concept OpenList = requires(Q q, const Q cq, Cost key, Cost g, std::uint32_t node) {
  q.reset(std::size_t{});
  q.push(key, g, node);
  { cq.empty() } -> std::same_as<bool>;
  { cq.size() } -> std::same_as<std::size_t>;
  { q.pop() } -> std::same_as<std::uint32_t>;
  { q.take_work() } -> std::same_as<std::uint64_t>;
  { cq.bytes() } -> std::same_as<std::size_t>;
  q.release();
};

/// Makes room for one more element without letting the capacity pass `limit` (unless the
/// vector is already that full).
template <class T>
void grow_for_one(std::vector<T>& v, std::size_t limit) {
  if (v.size() < v.capacity()) return;
  std::size_t want = std::max<std::size_t>(256, v.capacity() * 2);
  if (limit > v.size()) want = std::min(want, limit);
  v.reserve(std::max(want, v.size() + 1));
}

/// Frees a vector's memory (clear() keeps it).
template <class T>
std::size_t release_vector(std::vector<T>& v) {
  const std::size_t bytes = v.capacity() * sizeof(T);
  std::vector<T>().swap(v);
  return bytes;
}

/// A binary heap of (key, g, node), smallest key first and, among equal keys, largest g first
/// (g saturates at 2^32 − 1 for the tie-break, which only orders equal keys).
/// Used where keys are too spread for buckets (the octile model's scaled costs, large weights).
class BinaryHeap {
 public:
  void reset(std::size_t limit) {
    entries_.clear();
    limit_ = limit;
  }
  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }

  void push(Cost key, Cost g, std::uint32_t node) {
    grow_for_one(entries_, limit_);
    entries_.push_back({key, node, g >= kMaxTie ? kMaxTie32 : static_cast<std::uint32_t>(g)});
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
  /// Keeps the entries for which live(key, node) holds.
  template <class F>
  void retain(F&& live) {
    std::erase_if(entries_, [&](const Entry& e) { return !live(e.key, e.node); });
    std::make_heap(entries_.begin(), entries_.end(), Later{});
    work_ += entries_.size();
  }
  std::uint64_t take_work() { return std::exchange(work_, 0); }
  std::size_t bytes() const { return entries_.capacity() * sizeof(Entry); }
  void release() { release_vector(entries_); }

 private:
  static constexpr Cost kMaxTie = UINT32_MAX;
  static constexpr std::uint32_t kMaxTie32 = UINT32_MAX;
  struct Entry {
    Cost key;
    std::uint32_t node;
    std::uint32_t g;
  };
  static_assert(sizeof(Entry) == 16);
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const {
      return a.key != b.key ? a.key > b.key : a.g < b.g;
    }
  };
  std::vector<Entry> entries_;
  std::size_t limit_ = 0;
  std::uint64_t work_ = 0;
};

/// An exact bucket queue for integer keys: a power-of-two ring of buckets that covers every key in
/// the queue, each bucket a LIFO list threaded through one pool of entries. Keys may go down as
/// well as up (weighted A* needs that). Within a bucket the last pushed pops first, which prefers
/// deeper nodes among equal keys. With costs 10/14 A*'s keys span at most 2·c_d + 1, so the ring
/// stays at 64 buckets and push/pop are a few instructions.
///
/// The ring grows with the keys' spread up to kMaxRingBuckets; a spread beyond that (weighted A*
/// with a large weight on a large grid: the spread grows with w·h) moves every entry into a binary
/// heap for the rest of the search ("spilled"), so memory stays bounded by the entries.
class BucketQueue {
 public:
  static constexpr std::size_t kMaxRingBuckets = std::size_t{1} << 18;

  BucketQueue() : heads_(64, kNil), mask_(63) {}

  void reset(std::size_t limit) {
    if (spilled_) {
      heap_.reset(limit);
      spilled_ = false;
    } else if (size_ != 0) {
      for (Cost k = lo_; k <= hi_; ++k)
        heads_[static_cast<std::size_t>(k) & mask_] = kNil;
      work_ += static_cast<std::uint64_t>(hi_ - lo_) + 1;
    }
    // A large heap left by a spilled search would sit beside the pool of the next one.
    if (heap_.bytes() > kIdleHeapBytes) heap_.release();
    pool_.clear();
    free_ = kNil;
    size_ = 0;
    limit_ = limit;
  }
  bool empty() const { return spilled_ ? heap_.empty() : size_ == 0; }
  /// Entries held, stale ones included.
  std::size_t size() const { return spilled_ ? heap_.size() : size_; }
  bool spilled() const { return spilled_; }

  // The hot path stays small enough to inline into the search; widening the span, spilling and
  // growing the pool are out of line.
  [[gnu::always_inline]] void push(Cost key, Cost g, std::uint32_t node) {
    if (size_ == 0 || key < lo_ || key > hi_ || spilled_) [[unlikely]] {
      if (!widen(key, g, node)) return;
    }
    std::uint32_t& head = heads_[static_cast<std::size_t>(key) & mask_];
    std::uint32_t slot = free_;
    if (slot != kNil) [[likely]] {
      free_ = pool_[slot].next;
      pool_[slot] = {node, head};
    } else {
      slot = new_slot(node, head);
    }
    head = slot;
    ++size_;
  }

  /// Smallest key; the queue must not be empty.
  Cost min_key() {
    if (spilled_) return heap_.min_key();
    Cost k = lo_;
    while (heads_[static_cast<std::size_t>(k) & mask_] == kNil)
      ++k;
    work_ += static_cast<std::uint64_t>(k - lo_);
    lo_ = k;
    return k;
  }

  [[gnu::always_inline]] std::uint32_t pop() {
    if (spilled_) [[unlikely]]
      return heap_.pop();
    std::uint32_t& head = heads_[static_cast<std::size_t>(min_key()) & mask_];
    const std::uint32_t slot = head;
    const std::uint32_t node = pool_[slot].node;
    head = pool_[slot].next;
    pool_[slot].next = free_;
    free_ = slot;
    if (--size_ == 0) hi_ = lo_;
    return node;
  }

  /// Visits every entry (stale ones included) as (key, node).
  template <class F>
  void for_each(F&& f) const {
    if (spilled_) return heap_.for_each(f);
    if (size_ == 0) return;
    for (Cost k = lo_; k <= hi_; ++k) {
      for (std::uint32_t s = heads_[static_cast<std::size_t>(k) & mask_]; s != kNil;
           s = pool_[s].next)
        f(k, pool_[s].node);
    }
  }

  /// Keeps the entries for which live(key, node) holds, in their order.
  template <class F>
  void retain(F&& live) {
    if (spilled_) {
      heap_.retain(live);
      work_ += heap_.take_work();
      return;
    }
    if (size_ == 0) return;
    for (Cost k = lo_; k <= hi_; ++k) {
      std::uint32_t* link = &heads_[static_cast<std::size_t>(k) & mask_];
      while (*link != kNil) {
        const std::uint32_t s = *link;
        if (live(k, pool_[s].node)) {
          link = &pool_[s].next;
        } else {
          *link = pool_[s].next;
          pool_[s].next = free_;
          free_ = s;
          --size_;
        }
      }
    }
    work_ += static_cast<std::uint64_t>(hi_ - lo_) + 1 + pool_.size();
    if (size_ == 0) hi_ = lo_;
  }

  std::uint64_t take_work() {
    if (spilled_) work_ += heap_.take_work();
    return std::exchange(work_, 0);
  }
  std::size_t bytes() const {
    return heads_.capacity() * sizeof(std::uint32_t) + pool_.capacity() * sizeof(Link) +
           heap_.bytes();
  }
  /// Frees everything; the queue stays usable.
  void release() {
    reset(0);
    release_vector(pool_);
    heap_.release();
    std::vector<std::uint32_t>(64, kNil).swap(heads_);
    mask_ = 63;
  }

 private:
  static constexpr std::uint32_t kNil = UINT32_MAX;
  static constexpr std::size_t kIdleHeapBytes = std::size_t{2} << 20;
  struct Link {
    std::uint32_t node;
    std::uint32_t next;
  };

  /// Makes the ring cover key; false when the entry went into the heap instead.
  [[gnu::noinline]] bool widen(Cost key, Cost g, std::uint32_t node) {
    if (spilled_) {
      heap_.push(key, g, node);
      return false;
    }
    if (size_ == 0) {
      lo_ = hi_ = key;
      return true;
    }
    if (key < lo_) trim_hi();
    const Cost lo = std::min(lo_, key);
    const Cost hi = std::max(hi_, key);
    const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
    if (span > mask_ + 1) {
      if (span > kMaxRingBuckets) {
        spill();
        heap_.push(key, g, node);
        return false;
      }
      grow(span);
    }
    lo_ = lo;
    hi_ = hi;
    return true;
  }

  [[gnu::noinline]] std::uint32_t new_slot(std::uint32_t node, std::uint32_t next) {
    grow_for_one(pool_, limit_);
    const auto slot = static_cast<std::uint32_t>(pool_.size());
    pool_.push_back({node, next});
    return slot;
  }

  /// hi_ only grows on push; before widening the span, drop the empty buckets at its top.
  void trim_hi() {
    while (hi_ > lo_ && heads_[static_cast<std::size_t>(hi_) & mask_] == kNil) {
      --hi_;
      ++work_;
    }
  }

  void grow(std::uint64_t span) {
    const std::size_t capacity =
        std::min(kMaxRingBuckets, std::bit_ceil(static_cast<std::size_t>(span) * 2));
    std::vector<std::uint32_t> next(capacity, kNil);
    const std::size_t next_mask = capacity - 1;
    for (Cost k = lo_; k <= hi_; ++k)
      next[static_cast<std::size_t>(k) & next_mask] = heads_[static_cast<std::size_t>(k) & mask_];
    work_ += capacity;
    heads_ = std::move(next);
    mask_ = next_mask;
  }

  /// Moves every entry into the heap; the ring keeps its buckets for the next search.
  void spill() {
    heap_.reset(limit_);
    for (Cost k = lo_; k <= hi_; ++k) {
      std::uint32_t& head = heads_[static_cast<std::size_t>(k) & mask_];
      for (std::uint32_t s = head; s != kNil; s = pool_[s].next)
        heap_.push(k, 0, pool_[s].node);
      head = kNil;
    }
    work_ += static_cast<std::uint64_t>(hi_ - lo_) + 1 + size_ * 4;
    release_vector(pool_);
    free_ = kNil;
    size_ = 0;
    spilled_ = true;
  }

  std::vector<std::uint32_t> heads_;
  std::size_t mask_;
  std::vector<Link> pool_;
  std::uint32_t free_ = kNil;
  Cost lo_ = 0;
  Cost hi_ = 0;
  std::size_t size_ = 0;
  std::size_t limit_ = 0;
  std::uint64_t work_ = 0;
  bool spilled_ = false;
  BinaryHeap heap_;
};

/// A radix heap (Ahuja, Mehlhorn, Orlin & Tarjan 1990) for monotone integer keys: every pushed
/// key must be at least the last popped one, which holds for A* with a consistent heuristic.
/// 65 buckets by the highest bit in which a key differs from the last popped key, each a list
/// threaded through one pool of entries; each entry moves down at most 64 times, so push is O(1)
/// and pop amortised O(log C) for any key range. A* with the octile model's scaled costs uses it,
/// where keys are too spread for buckets.
class RadixHeap {
 public:
  RadixHeap() { std::fill(std::begin(heads_), std::end(heads_), kNil); }

  void reset(std::size_t limit) {
    std::fill(std::begin(heads_), std::end(heads_), kNil);
    pool_.clear();
    free_ = kNil;
    size_ = 0;
    last_ = 0;
    limit_ = limit;
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  void push(Cost key, Cost /*g*/, std::uint32_t node) {
    const auto k = static_cast<std::uint64_t>(key);
    std::uint32_t slot = free_;
    if (slot != kNil) {
      free_ = pool_[slot].next;
    } else {
      grow_for_one(pool_, limit_);
      slot = static_cast<std::uint32_t>(pool_.size());
      pool_.emplace_back();
    }
    link(slot, k, node);
    ++size_;
  }
  Cost min_key() {
    refill();
    return static_cast<Cost>(last_);
  }
  std::uint32_t pop() {
    refill();
    const std::uint32_t slot = heads_[0];
    heads_[0] = pool_[slot].next;
    pool_[slot].next = free_;
    free_ = slot;
    --size_;
    return pool_[slot].node;
  }
  template <class F>
  void for_each(F&& f) const {
    for (std::uint32_t head : heads_) {
      for (std::uint32_t s = head; s != kNil; s = pool_[s].next)
        f(static_cast<Cost>(pool_[s].key), pool_[s].node);
    }
  }
  template <class F>
  void retain(F&& live) {
    for (std::uint32_t& head : heads_) {
      std::uint32_t* at = &head;
      while (*at != kNil) {
        const std::uint32_t s = *at;
        if (live(static_cast<Cost>(pool_[s].key), pool_[s].node)) {
          at = &pool_[s].next;
        } else {
          *at = pool_[s].next;
          pool_[s].next = free_;
          free_ = s;
          --size_;
        }
      }
    }
    work_ += pool_.size();
  }
  std::uint64_t take_work() { return std::exchange(work_, 0); }
  std::size_t bytes() const { return pool_.capacity() * sizeof(Entry); }
  void release() {
    reset(0);
    release_vector(pool_);
  }

 private:
  static constexpr std::uint32_t kNil = UINT32_MAX;
  struct Entry {
    std::uint64_t key;
    std::uint32_t node;
    std::uint32_t next;
  };
  static_assert(sizeof(Entry) == 16);
  std::size_t bucket_of(std::uint64_t key) const {
    return key == last_ ? 0 : 64 - static_cast<std::size_t>(std::countl_zero(key ^ last_));
  }
  void link(std::uint32_t slot, std::uint64_t key, std::uint32_t node) {
    std::uint32_t& head = heads_[bucket_of(key)];
    pool_[slot] = {key, node, head};
    head = slot;
  }
  void refill() {
    if (heads_[0] != kNil) return;
    std::size_t i = 1;
    while (heads_[i] == kNil)
      ++i;
    std::uint64_t lowest = UINT64_MAX;
    for (std::uint32_t s = heads_[i]; s != kNil; s = pool_[s].next)
      lowest = std::min(lowest, pool_[s].key);
    last_ = lowest;
    std::uint32_t s = std::exchange(heads_[i], kNil);
    while (s != kNil) {
      const std::uint32_t next = pool_[s].next;
      link(s, pool_[s].key, pool_[s].node);
      s = next;
    }
  }
  std::uint32_t heads_[65];
  std::vector<Entry> pool_;
  std::uint32_t free_ = kNil;
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
  std::size_t limit_ = 0;
  std::uint64_t work_ = 0;
};

static_assert(OpenList<BucketQueue>);
static_assert(OpenList<RadixHeap>);
static_assert(OpenList<BinaryHeap>);

}  // namespace rstar::core::detail
