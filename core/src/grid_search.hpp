#pragma once
// Weighted A* over the padded grid: the one hot loop that A*, WA* and R*'s local searches share.
// A template over the open list and the diagonal rule, over flat arrays, with no virtual call,
// hash lookup or allocation per node (generation stamps replace clearing between searches).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>
#include <vector>

#include "open_list.hpp"
#include "rstar/core/cost_model.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::core::detail {

inline constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();

/// Charges expansions against a query's Budget; checks the clock and the stop token every
/// kCheckEvery expansions so the check costs nothing measurable.
class BudgetMeter {
 public:
  explicit BudgetMeter(const Budget& budget) : budget_(budget) {}

  /// A planner's own cap below the budget's: charge() fails with soft_stopped() true, so the
  /// planner can change strategy; lift it before going on.
  void set_soft_cap(std::uint64_t cap) { soft_cap_ = cap; }
  bool soft_stopped() const { return soft_stopped_; }
  void lift_soft_cap() {
    soft_cap_ = UINT64_MAX;
    soft_stopped_ = false;
  }

  /// False when the budget is spent; status() then says why.
  bool charge() {
    if (used_ >= soft_cap_) {
      soft_stopped_ = true;
      return false;
    }
    if (++used_ > budget_.max_expansions) {
      status_ = Status::timeout;
      why_ = "expansion cap reached";
      return false;
    }
    if ((used_ & (kCheckEvery - 1)) == 0) return check_now();
    return true;
  }
  bool check_now() {
    if (budget_.stop.stop_requested()) {
      status_ = Status::cancelled;
      why_ = "cancelled";
      return false;
    }
    if (std::chrono::steady_clock::now() >= budget_.deadline) {
      status_ = Status::timeout;
      why_ = "deadline reached";
      return false;
    }
    return true;
  }
  Status status() const { return status_; }
  const char* why() const { return why_; }
  std::uint64_t used() const { return used_; }

 private:
  static constexpr std::uint64_t kCheckEvery = 256;
  const Budget& budget_;
  std::uint64_t used_ = 0;
  std::uint64_t soft_cap_ = UINT64_MAX;
  bool soft_stopped_ = false;
  Status status_ = Status::ok;
  const char* why_ = "";
};

struct SearchNode {
  std::uint32_t stamp;
  std::uint32_t parent;
  Cost g;
};

/// Per-worker memory for grid searches, reused across searches and queries.
class GridSearchSpace {
 public:
  /// Starts a new search over a grid of the given padded size; O(1) except when the grid grows
  /// or, once in 2^31 searches, when the stamps wrap.
  void reserve(std::size_t padded_size) {
    if (nodes_.size() < padded_size) nodes_.resize(padded_size, SearchNode{0, kNoNode, 0});
  }
  void begin(std::size_t padded_size) {
    reserve(padded_size);
    if (generation_ >= std::numeric_limits<std::uint32_t>::max() - 4) {
      for (auto& n : nodes_)
        n.stamp = 0;
      generation_ = 0;
    }
    generation_ += 2;
  }
  std::uint32_t open_stamp() const { return generation_; }
  std::uint32_t closed_stamp() const { return generation_ + 1; }
  SearchNode* nodes() { return nodes_.data(); }
  BucketQueue& buckets() { return buckets_; }
  BinaryHeap& heap() { return heap_; }
  RadixHeap& radix() { return radix_; }

 private:
  std::vector<SearchNode> nodes_;
  std::uint32_t generation_ = 0;
  BucketQueue buckets_;
  BinaryHeap heap_;
  RadixHeap radix_;
};

enum class SearchEnd : std::uint8_t { found, exhausted, limit, budget };

struct SearchOutcome {
  SearchEnd end = SearchEnd::exhausted;
  Cost cost = kInfiniteCost;  ///< g(target) when found
  std::uint64_t expansions = 0;
  std::uint64_t generated = 0;            ///< cells held in OPEN and CLOSED
  Cost open_lower_bound = kInfiniteCost;  ///< min g + h over OPEN when the limit stopped it
};

/// Settings that are fixed for a whole query.
struct SearchSetup {
  const Grid* grid;
  CostModel costs;
  double weight = 1.0;
};

/// w·h as an integer, rounded down so WA*'s bound cost ≤ w · optimal holds exactly.
inline Cost weigh(Cost h, double weight) {
  return weight == 1.0 ? h : static_cast<Cost>(weight * static_cast<double>(h));
}

/// Weighted A* from source to target (padded indices), expanding at most max_expansions nodes.
/// Parents are left in space.nodes() for extract_path.
template <DiagonalRule kRule, OpenList Queue>
SearchOutcome weighted_astar(const SearchSetup& setup, GridSearchSpace& space, Queue& open,
                             std::uint32_t source, std::uint32_t target,
                             std::uint64_t max_expansions, BudgetMeter& meter) {
  const Grid& grid = *setup.grid;
  const std::uint8_t* blocked = grid.padded_data();
  const auto pw = static_cast<std::int64_t>(grid.padded_width());
  const Cost c_hv = setup.costs.straight;
  const Cost c_d = setup.costs.diagonal;
  const double w = setup.weight;
  const Cell goal = grid.cell_of_raw(target);

  space.begin(grid.padded_size());
  open.clear();
  SearchNode* nodes = space.nodes();
  const std::uint32_t open_stamp = space.open_stamp();
  const std::uint32_t closed_stamp = space.closed_stamp();

  auto h_of = [&](std::int32_t x, std::int32_t y) {
    const Cost dx = x > goal.x ? x - goal.x : goal.x - x;
    const Cost dy = y > goal.y ? y - goal.y : goal.y - y;
    const Cost lo = dx < dy ? dx : dy;
    return c_d * lo + c_hv * ((dx < dy ? dy : dx) - lo);
  };

  SearchOutcome out;
  nodes[source] = {open_stamp, source, 0};
  {
    const Cell s = grid.cell_of_raw(source);
    open.push(weigh(h_of(s.x, s.y), w), 0, source);
  }
  out.generated = 1;

  // Neighbour offsets: 4 straight then 4 diagonal; dx/dy for the heuristic.
  const std::int32_t dxs[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  const std::int32_t dys[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  std::int64_t offs[8];
  for (int d = 0; d < 8; ++d)
    offs[d] = dxs[d] + dys[d] * pw;

  while (!open.empty()) {
    const std::uint32_t u = open.pop();
    SearchNode& nu = nodes[u];
    if (nu.stamp == closed_stamp) continue;  // a stale duplicate
    nu.stamp = closed_stamp;
    if (u == target) {
      out.end = SearchEnd::found;
      out.cost = nu.g;
      return out;
    }
    if (out.expansions >= max_expansions) {
      // u was not expanded: it is still part of OPEN for the lower bound.
      nu.stamp = open_stamp;
      const Cell cu = grid.cell_of_raw(u);
      Cost bound = nu.g + h_of(cu.x, cu.y);
      open.for_each([&](Cost, std::uint32_t n) {
        if (nodes[n].stamp != open_stamp) return;
        const Cell c = grid.cell_of_raw(n);
        const Cost f = nodes[n].g + h_of(c.x, c.y);
        if (f < bound) bound = f;
      });
      out.end = SearchEnd::limit;
      out.open_lower_bound = bound;
      return out;
    }
    if (!meter.charge()) {
      out.end = SearchEnd::budget;
      return out;
    }
    ++out.expansions;

    const Cost gu = nu.g;
    const auto ux = static_cast<std::int32_t>(u % static_cast<std::uint32_t>(pw)) - 1;
    const auto uy = static_cast<std::int32_t>(u / static_cast<std::uint32_t>(pw)) - 1;
    for (int d = 0; d < 8; ++d) {
      const auto v = static_cast<std::uint32_t>(static_cast<std::int64_t>(u) + offs[d]);
      if (blocked[v] != Grid::kFree) continue;
      Cost step = c_hv;
      if (d >= 4) {
        const bool a = blocked[u + dxs[d]] == Grid::kFree;
        const bool b =
            blocked[static_cast<std::uint32_t>(static_cast<std::int64_t>(u) + dys[d] * pw)] ==
            Grid::kFree;
        if constexpr (kRule == DiagonalRule::no_corner_cutting) {
          if (!(a && b)) continue;
        } else {
          if (!(a || b)) continue;
        }
        step = c_d;
      }
      SearchNode& nv = nodes[v];
      const Cost ng = gu + step;
      if (nv.stamp == open_stamp) {
        if (ng >= nv.g) continue;
      } else if (nv.stamp == closed_stamp) {
        continue;
      } else {
        ++out.generated;
      }
      nv = {open_stamp, u, ng};
      open.push(ng + weigh(h_of(ux + dxs[d], uy + dys[d]), w), ng, v);
    }
  }
  out.end = SearchEnd::exhausted;
  return out;
}

/// Appends the cells from source (exclusive) to target (inclusive) to out, after a search that
/// found target.
inline void append_path(GridSearchSpace& space, std::uint32_t source, std::uint32_t target,
                        std::vector<std::uint32_t>& out) {
  const SearchNode* nodes = space.nodes();
  const std::size_t first = out.size();
  for (std::uint32_t n = target; n != source; n = nodes[n].parent)
    out.push_back(n);
  std::reverse(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
}

/// Dispatches once per search on the diagonal rule and the open list the cost model allows:
/// buckets while keys stay dense (small integer step costs), a radix heap for A* (monotone keys)
/// with spread keys, a binary heap for weighted searches with spread keys.
template <class F>
decltype(auto) with_search_kernel(const CostModel& costs, double weight, DiagonalRule rule,
                                  GridSearchSpace& space, F&& f) {
  auto with_rule = [&]<DiagonalRule kRule>() -> decltype(auto) {
    if (costs.diagonal <= 1024) return f.template operator()<kRule>(space.buckets());
    if (weight == 1.0) return f.template operator()<kRule>(space.radix());
    return f.template operator()<kRule>(space.heap());
  };
  if (rule == DiagonalRule::no_corner_cutting) {
    return with_rule.template operator()<DiagonalRule::no_corner_cutting>();
  }
  return with_rule.template operator()<DiagonalRule::corner_cutting>();
}

}  // namespace rstar::core::detail
