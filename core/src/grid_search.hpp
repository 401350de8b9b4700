#pragma once
// Weighted A* over the padded grid: the one hot loop that A*, WA* and R*'s local searches share.
// A template over the open list, the diagonal rule and the cost of a step (uniform, or scaled by
// a cell cost layer), over flat arrays, with no virtual call, hash lookup or allocation per node
// (generation stamps replace clearing between searches).

#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <type_traits>
#include <vector>

#include "open_list.hpp"
#include "rstar/core/cost_model.hpp"
#include "rstar/core/costmap.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::core::detail {

inline constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();

/// Charges expansions and other work against a query's Budget. The clock and the stop token are
/// checked once per kCheckEvery units of work, where a unit is about one expansion's time (every
/// loop that can run long charges its work through tick()), so a query sees its deadline within
/// a few microseconds of it whatever its parameters.
class BudgetMeter {
 public:
  /// Units of work between two looks at the clock (~256 expansions: a few microseconds).
  static constexpr std::uint64_t kCheckEvery = 256;

  explicit BudgetMeter(const Budget& budget) : budget_(budget) {}

  /// A planner's own cap below the budget's: charge() fails with soft_stopped() true, so the
  /// planner can change strategy; lift it before going on.
  void set_soft_cap(std::uint64_t cap) { soft_cap_ = cap; }
  bool soft_stopped() const { return soft_stopped_; }
  void lift_soft_cap() {
    soft_cap_ = UINT64_MAX;
    soft_stopped_ = false;
  }

  /// One expansion. False when the budget is spent; status() then says why.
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
    return tick(1);
  }
  /// Work other than expansions, in units of about one expansion's time.
  bool tick(std::uint64_t units) {
    work_ += units;
    if (work_ < next_check_) return status_ == Status::ok;
    next_check_ = work_ + kCheckEvery;
    return check_now();
  }
  bool check_now() {
    if (status_ != Status::ok) return false;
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
  const Budget& budget_;
  std::uint64_t used_ = 0;
  std::uint64_t work_ = 0;
  std::uint64_t next_check_ = kCheckEvery;
  std::uint64_t soft_cap_ = UINT64_MAX;
  bool soft_stopped_ = false;
  Status status_ = Status::ok;
  const char* why_ = "";
};

/// A fixed-size array of trivially copyable values that starts all zero. A large one is an
/// anonymous mapping of its own: fresh pages that the kernel zeroes on first touch, so growing
/// it costs nothing up front whatever malloc's thresholds (a calloc from malloc's heap would
/// zero it all at once), a search pays (page by page, within its budget) only for the cells it
/// visits, and release() hands the memory straight back. Growing or zeroing discards the
/// contents.
template <class T>
class ZeroedArray {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  ZeroedArray() = default;
  ZeroedArray(const ZeroedArray&) = delete;
  ZeroedArray& operator=(const ZeroedArray&) = delete;
  ~ZeroedArray() { release(); }

  /// At least n elements; when it has to grow, all of them are zero.
  void ensure(std::size_t n) {
    if (n > size_) allocate(n);
  }
  /// Every element zero again (a fresh allocation, not a pass over the memory).
  void zero() {
    if (size_ != 0) allocate(size_);
  }
  /// Frees the memory; returns the bytes freed.
  std::size_t release() {
    const std::size_t freed = bytes();
    if (data_ != nullptr) {
      if (mapped_) {
        munmap(data_, freed);
      } else {
        std::free(data_);
      }
    }
    data_ = nullptr;
    size_ = 0;
    return freed;
  }
  std::size_t size() const { return size_; }
  std::size_t bytes() const { return size_ * sizeof(T); }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  static constexpr std::size_t kMapBytes = std::size_t{1} << 20;

  void allocate(std::size_t n) {
    release();
    const std::size_t bytes = n * sizeof(T);
    mapped_ = bytes >= kMapBytes;
    void* p = nullptr;
    if (mapped_) {
      p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) p = nullptr;
    } else {
      p = std::calloc(n, sizeof(T));
    }
    if (p == nullptr) throw std::bad_alloc();
    data_ = static_cast<T*>(p);
    size_ = n;
  }
  T* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
};

struct SearchNode {
  std::uint32_t stamp;
  std::uint32_t parent;
  Cost g;
};

/// Which open list a search uses (see with_search_kernel).
enum class QueueKind : std::uint8_t { buckets, radix, heap };

/// Per-worker memory for grid searches, reused across searches and queries (the engine's A* and
/// R* share one). Per padded cell: one SearchNode (16 B), plus the one open list in use, whose
/// entries are at most open_list_limit(cells) (16 B each at most). Open lists not in use keep
/// at most kIdleQueueBytes each.
class GridSearchSpace {
 public:
  /// An idle open list holding more than this is released when another kind is used.
  static constexpr std::size_t kIdleQueueBytes = std::size_t{2} << 20;
  /// Compaction slack of the open lists (entries); see weighted_astar.
  static constexpr std::size_t kQueueSlack = std::size_t{1} << 16;
  /// The most entries an open list holds in a search over padded_size cells: weighted_astar
  /// compacts it whenever it holds more than 1.5·open + kQueueSlack entries (open ≤ cells), and
  /// one expansion adds at most 8.
  static constexpr std::size_t open_list_limit(std::size_t padded_size) {
    return padded_size + padded_size / 2 + kQueueSlack + 16;
  }

  /// Makes room for a grid of the given padded size; O(1) (fresh memory is zeroed lazily).
  void reserve(std::size_t padded_size) { nodes_.ensure(padded_size); }
  /// Starts a new search over a grid of the given padded size; O(1).
  void begin(std::size_t padded_size) {
    reserve(padded_size);
    if (generation_ >= std::numeric_limits<std::uint32_t>::max() - 4) {
      nodes_.zero();
      generation_ = 0;
    }
    generation_ += 2;
  }
  std::uint32_t open_stamp() const { return generation_; }
  std::uint32_t closed_stamp() const { return generation_ + 1; }
  SearchNode* nodes() { return nodes_.data(); }
  const SearchNode* nodes() const { return nodes_.data(); }
  std::size_t node_count() const { return nodes_.size(); }

  /// The open list of the given kind, releasing idle ones that hold more than kIdleQueueBytes.
  BucketQueue& buckets() {
    use(QueueKind::buckets);
    return buckets_;
  }
  BinaryHeap& heap() {
    use(QueueKind::heap);
    return heap_;
  }
  RadixHeap& radix() {
    use(QueueKind::radix);
    return radix_;
  }

  std::size_t bytes() const {
    return nodes_.bytes() + buckets_.bytes() + heap_.bytes() + radix_.bytes();
  }
  /// Frees the open lists, then the nodes, until at most keep_bytes are held; returns the bytes
  /// freed.
  std::size_t trim(std::size_t keep_bytes) {
    const std::size_t before = bytes();
    if (before <= keep_bytes) return 0;
    buckets_.release();
    heap_.release();
    radix_.release();
    if (bytes() > keep_bytes) nodes_.release();
    return before - bytes();
  }

 private:
  void use(QueueKind kind) {
    if (kind != QueueKind::buckets && buckets_.bytes() > kIdleQueueBytes) buckets_.release();
    if (kind != QueueKind::heap && heap_.bytes() > kIdleQueueBytes) heap_.release();
    if (kind != QueueKind::radix && radix_.bytes() > kIdleQueueBytes) radix_.release();
  }

  ZeroedArray<SearchNode> nodes_;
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

/// The cost of a move into a cell of a cost layer, per cost value: base · (1 + penalty · c / 252)
/// rounded, for straight and diagonal moves; computed once per query. Entry 0 is the base itself.
struct CellCostTable {
  const std::uint8_t* cells = nullptr;  ///< CellCosts::padded_data(): indexed as the grid
  Cost straight[256];
  Cost diagonal[256];
  /// The costliest move (diagonal ≥ straight, so the diagonal into a cell of the highest cost).
  Cost max_step() const { return diagonal[CellCosts::kMaxCost]; }
};

/// Fills the table for the query; false when the query has no cost layer (none, an empty one,
/// or cost_penalty 0), which the searches then run without: bit for bit the search without costs.
inline bool make_cell_cost_table(const Query& query, CellCostTable& table) {
  if (query.cell_costs == nullptr || query.cell_costs->empty() || query.cost_penalty == 0) {
    return false;
  }
  table.cells = query.cell_costs->padded_data();
  // base · penalty · c is exact for whole penalties, so that an exact half (14 · 5 · 9 / 252 =
  // 2.5) rounds up, as llround rounds halves, rather than by the error of a product of roundings.
  auto extra = [&](Cost base, int c) {
    return std::llround(static_cast<double>(base) * query.cost_penalty *
                        static_cast<double>(std::min(c, int{CellCosts::kMaxCost})) /
                        static_cast<double>(CellCosts::kMaxCost));
  };
  for (int c = 0; c < 256; ++c) {
    table.straight[c] = query.costs.straight + extra(query.costs.straight, c);
    table.diagonal[c] = query.costs.diagonal + extra(query.costs.diagonal, c);
  }
  return true;
}

/// What the search needs to price a step into padded cell v.
template <class S>
concept StepCosts = requires(const S s, std::uint32_t v) {
  { s.straight(v) } -> std::same_as<Cost>;
  { s.diagonal(v) } -> std::same_as<Cost>;
};

/// Every step costs the cost model's straight or diagonal cost: the search without a cost layer.
struct UniformSteps {
  Cost straight_cost;
  Cost diagonal_cost;
  Cost straight(std::uint32_t /*v*/) const { return straight_cost; }
  Cost diagonal(std::uint32_t /*v*/) const { return diagonal_cost; }
};

/// A step into v costs its base scaled by v's cell cost (CellCostTable).
struct CellCostSteps {
  const CellCostTable* table;
  Cost straight(std::uint32_t v) const { return table->straight[table->cells[v]]; }
  Cost diagonal(std::uint32_t v) const { return table->diagonal[table->cells[v]]; }
};

/// Settings that are fixed for a whole query.
struct SearchSetup {
  const Grid* grid;
  CostModel costs;
  double weight = 1.0;
  /// The query's cost layer as a table, or nullptr for none.
  const CellCostTable* cell_costs = nullptr;
};

/// w·h as an integer, rounded down so WA*'s bound cost ≤ w · optimal holds exactly.
inline Cost weigh(Cost h, double weight) {
  return weight == 1.0 ? h : static_cast<Cost>(weight * static_cast<double>(h));
}

/// Weighted A* from source to target (padded indices), expanding at most max_expansions nodes,
/// a step into cell v costing steps.straight(v) or steps.diagonal(v) (never below the cost
/// model's, which the octile heuristic assumes). Parents are left in space.nodes() for
/// extract_path.
template <DiagonalRule kRule, OpenList Queue, StepCosts Steps>
SearchOutcome weighted_astar(const SearchSetup& setup, const Steps& steps, GridSearchSpace& space,
                             Queue& open, std::uint32_t source, std::uint32_t target,
                             std::uint64_t max_expansions, BudgetMeter& meter) {
  const Grid& grid = *setup.grid;
  const std::uint8_t* blocked = grid.padded_data();
  const auto pw = static_cast<std::int64_t>(grid.padded_width());
  const Cost c_hv = setup.costs.straight;
  const Cost c_d = setup.costs.diagonal;
  const double w = setup.weight;
  const Cell goal = grid.cell_of_raw(target);

  space.begin(grid.padded_size());
  open.reset(GridSearchSpace::open_list_limit(grid.padded_size()));
  SearchNode* nodes = space.nodes();
  const std::uint32_t open_stamp = space.open_stamp();
  const std::uint32_t closed_stamp = space.closed_stamp();

  auto h_of = [&](std::int32_t x, std::int32_t y) {
    const Cost dx = x > goal.x ? x - goal.x : goal.x - x;
    const Cost dy = y > goal.y ? y - goal.y : goal.y - y;
    const Cost lo = dx < dy ? dx : dy;
    return c_d * lo + c_hv * ((dx < dy ? dy : dx) - lo);
  };

  // Lazy deletion leaves stale entries behind; once they outnumber half the open nodes (plus a
  // slack) the open list drops them, so it holds at most open_list_limit(cells) entries. Each
  // compaction removes a third of the entries at least: O(1) amortised per push.
  std::size_t open_nodes = 1;
  auto live = [&](Cost key, std::uint32_t n) {
    if (nodes[n].stamp != open_stamp) return false;
    const Cell c = grid.cell_of_raw(n);
    return key == nodes[n].g + weigh(h_of(c.x, c.y), w);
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
    if (const std::uint64_t work = open.take_work(); work != 0 && !meter.tick(work / 16)) {
      out.end = SearchEnd::budget;
      return out;
    }
    SearchNode& nu = nodes[u];
    if (nu.stamp == closed_stamp) continue;  // a stale duplicate
    nu.stamp = closed_stamp;
    --open_nodes;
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
      if (!meter.tick(open.size() / 4)) {
        out.end = SearchEnd::budget;
        return out;
      }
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
      Cost step = steps.straight(v);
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
        step = steps.diagonal(v);
      }
      SearchNode& nv = nodes[v];
      const Cost ng = gu + step;
      if (nv.stamp == open_stamp) {
        if (ng >= nv.g) continue;
      } else if (nv.stamp == closed_stamp) {
        continue;
      } else {
        ++out.generated;
        ++open_nodes;
      }
      nv = {open_stamp, u, ng};
      open.push(ng + weigh(h_of(ux + dxs[d], uy + dys[d]), w), ng, v);
    }
    if (open.size() > open_nodes + open_nodes / 2 + GridSearchSpace::kQueueSlack) {
      open.retain(live);
      if (!meter.tick(open.take_work() / 4)) {
        out.end = SearchEnd::budget;
        return out;
      }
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

/// Appends the cells from source (inclusive) to target (inclusive) to out, after a search that
/// found target; charges the walk to the meter (false: the budget ran out, out is partial).
inline bool append_cells(const Grid& grid, const GridSearchSpace& space, std::uint32_t source,
                         std::uint32_t target, std::vector<Cell>& out, BudgetMeter& meter) {
  const SearchNode* nodes = space.nodes();
  const std::size_t first = out.size();
  std::uint64_t walked = 0;
  for (std::uint32_t n = target;; n = nodes[n].parent) {
    out.push_back(grid.cell_of_raw(n));
    if (n == source) break;
    if ((++walked & 4095) == 0 && !meter.tick(4096 / 16)) return false;
  }
  std::reverse(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  return true;
}

/// Dispatches once per search on the diagonal rule, the step costs (uniform, or with the cell
/// cost layer) and the open list they allow: buckets when the costliest step is small (≤ 1024:
/// A*'s keys then span at most twice it plus one bucket, and a weighted search whose keys spread
/// beyond BucketQueue::kMaxRingBuckets spills into a heap, so the ring's memory never grows with
/// w·h), a radix heap for A* (monotone keys: cell costs only add, so the heuristic stays
/// consistent) with spread keys, a binary heap for weighted searches with spread keys. The
/// costliest step is c_d without a cost layer and c_d · (1 + penalty) with one (the paper's
/// 10/14 stay in buckets up to a penalty of 72).
template <class F>
decltype(auto) with_search_kernel(const SearchSetup& setup, DiagonalRule rule,
                                  GridSearchSpace& space, F&& f) {
  auto with_steps = [&]<DiagonalRule kRule>(const auto& steps, Cost max_step) -> decltype(auto) {
    if (max_step <= 1024) return f.template operator()<kRule>(space.buckets(), steps);
    if (setup.weight == 1.0) return f.template operator()<kRule>(space.radix(), steps);
    return f.template operator()<kRule>(space.heap(), steps);
  };
  auto with_rule = [&]<DiagonalRule kRule>() -> decltype(auto) {
    if (setup.cell_costs == nullptr) {
      return with_steps.template operator()<kRule>(
          UniformSteps{setup.costs.straight, setup.costs.diagonal}, setup.costs.diagonal);
    }
    return with_steps.template operator()<kRule>(CellCostSteps{setup.cell_costs},
                                                 setup.cell_costs->max_step());
  };
  if (rule == DiagonalRule::no_corner_cutting) {
    return with_rule.template operator()<DiagonalRule::no_corner_cutting>();
  }
  return with_rule.template operator()<DiagonalRule::corner_cutting>();
}

/// weighted_astar with the kernel with_search_kernel picks for the setup and the diagonal rule.
inline SearchOutcome search_grid(const SearchSetup& setup, DiagonalRule rule,
                                 GridSearchSpace& space, std::uint32_t source, std::uint32_t target,
                                 std::uint64_t max_expansions, BudgetMeter& meter) {
  return with_search_kernel(setup, rule, space,
                            [&]<DiagonalRule kRule>(auto& open, const auto& steps) {
                              return weighted_astar<kRule>(setup, steps, space, open, source,
                                                           target, max_expansions, meter);
                            });
}

/// Marks result as a found path of `cost` (internal units) over the cells already in
/// result.path: status ok, and the path's cost and length in the telemetry.
inline void set_found(PlanResult& result, const CostModel& costs, Cost cost) {
  result.status = Status::ok;
  result.telemetry.cost = costs.to_units(cost);
  result.telemetry.length = path_length(result.path);
}

/// After a search from source that found target at `cost`: the path's cells into result.path,
/// then set_found. When the budget runs out on the walk, result has no path and the budget's
/// status and message, and the return is false.
inline bool take_found_path(const Grid& grid, const GridSearchSpace& space, std::uint32_t source,
                            std::uint32_t target, Cost cost, const CostModel& costs,
                            BudgetMeter& meter, PlanResult& result) {
  if (!append_cells(grid, space, source, target, result.path, meter)) {
    result.path.clear();
    result.status = meter.status();
    result.message = meter.why();
    return false;
  }
  set_found(result, costs, cost);
  return true;
}

}  // namespace rstar::core::detail
