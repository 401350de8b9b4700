#pragma once
// The planner seam: one query in, one result with its telemetry out. The algorithm is chosen once
// per query; the hot loops behind this seam are templates over flat arrays.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stop_token>
#include <string>
#include <string_view>
#include <vector>

#include "rstar/core/cost_model.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/rstar_params.hpp"
#include "rstar/core/status.hpp"

namespace rstar::core {

class CellCosts;

enum class Algorithm : std::uint8_t { astar, wastar, rstar };
std::string_view to_string(Algorithm a);
/// Throws std::invalid_argument for anything but "astar", "wastar", "rstar".
Algorithm parse_algorithm(std::string_view s);

/// Which R*. Both are R*; they differ only where the published algorithm lets the tail grow. The
/// complete list of their differences is one place: the policies PaperRules and TailSafeRules in
/// core/src/rstar.cpp, over the one search both run.
enum class RStarVariant : std::uint8_t {
  /// As Likhachev & Stentz publish it: AVOID is a flag on the state. Kept so that experiments
  /// reproduce the papers; its worst runs are hundreds of times its median.
  paper,
  /// AVOID belongs to the edge from the current predecessor (as in SBPL), and successors are
  /// snapped to a lattice of spacing radius/4 so nearby random successors coincide. The default.
  tail_safe,
};
std::string_view to_string(RStarVariant v);
RStarVariant parse_rstar_variant(std::string_view s);

/// One planning problem.
struct Query {
  Cell start;
  Cell goal;
  Algorithm algorithm = Algorithm::rstar;
  CostModel costs = CostModel::paper();
  DiagonalRule diagonal = DiagonalRule::no_corner_cutting;
  /// 0 = the default: 1 for A*, 3 for WA* and R*. Must be ≥ 1 otherwise.
  double weight = 0;
  RStarParams rstar;
  RStarVariant variant = RStarVariant::tail_safe;
  std::uint64_t seed = 1;
  /// Keep the states of Γ in the result (for drawing); off by default.
  bool record_states = false;
  /// Costs of entering cells (core/costmap.hpp), or nullptr for none; must be the grid's size and
  /// outlive the call. With a layer, a move into cell b costs
  ///   base + round(base · cost_penalty · c(b) / 252)  (the nearest integer, halves up),
  /// base being the straight or diagonal cost of the cost model: a cell of cost 0 costs exactly
  /// base, so the octile heuristic stays admissible and consistent. A*, WA* and R* (its local
  /// searches, hence its edges) minimise that sum; Telemetry::cost includes it, Telemetry::length
  /// stays geometric. An empty layer, or cost_penalty 0, is the search without costs.
  const CellCosts* cell_costs = nullptr;
  /// How much a cell of the highest cost (252) adds to a move into it, as a multiple of the move's
  /// base cost: 0..100; the default, as Smac planner's cost_penalty, is 2 (a move into a cell of
  /// cost 252 costs 3 times a free one).
  double cost_penalty = 2.0;
};

/// Every solve's budget and stop (OMPL's termination condition, Nav2's cancel checker).
struct Budget {
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  /// Cap on all expansions of the query (for R*: high-level plus local searches).
  std::uint64_t max_expansions = UINT64_MAX;
  std::stop_token stop;

  static Budget with_timeout(std::chrono::microseconds timeout, std::stop_token stop = {}) {
    return {std::chrono::steady_clock::now() + timeout, UINT64_MAX, std::move(stop)};
  }
};

/// What a search measured. Filled by the search, copied into replies and records.
struct Telemetry {
  /// States held in OPEN and CLOSED at the end, as the seed paper counts them: for A* and WA* the
  /// cells generated; for R* the states of the sparse graph Γ (local searches excluded).
  std::uint64_t cells = 0;
  /// Expansions of the top-level search (for R*: of Γ's states).
  std::uint64_t expansions = 0;
  /// R* only: local searches run, those that failed within m (AVOID labels), their total
  /// expansions, and the most cells any one local search held.
  std::uint64_t local_searches = 0;
  std::uint64_t avoid_labels = 0;
  std::uint64_t local_expansions = 0;
  std::uint64_t local_peak_cells = 0;
  std::int64_t time_us = 0;  ///< planning time, steady clock
  double cost = 0;           ///< path cost in user-facing cost units
  double length = 0;         ///< straight moves + sqrt(2) · diagonal moves
  // The parameters actually used.
  double weight = 1;
  ResolvedRStarParams rstar;  ///< zero unless the algorithm is R*
  std::uint64_t seed = 0;
};

struct PlanResult {
  Status status = Status::no_path;
  std::string message;
  /// Start to goal, consecutive cells 8-adjacent; empty unless status is ok.
  std::vector<Cell> path;
  Telemetry telemetry;
  /// The states of Γ (R* with Query::record_states).
  std::vector<Cell> states;
};

/// Length of a path in cell units: straight moves + sqrt(2) · diagonal moves.
double path_length(const std::vector<Cell>& path);
/// Cost of a path in user-facing cost units under the query's cost model and cell cost layer
/// (Query::cell_costs, cost_penalty), as the searches price their moves: what telemetry.cost
/// says of a path they return, for a path changed after the search (a start's exit, smoothing's
/// dense path). Consecutive cells must be 8-adjacent; throws std::invalid_argument otherwise,
/// std::out_of_range for a cell entered (any but the first) outside the cost layer.
double cost_of_path(const Query& query, const std::vector<Cell>& path);
/// Empty when the path is a valid 8-connected path from start to goal over free cells that obeys
/// the diagonal rule; otherwise why not.
std::string check_path(const Grid& grid, const std::vector<Cell>& path, Cell start, Cell goal,
                       DiagonalRule rule);

/// One algorithm behind the seam. Implementations own their workspace and reuse it across calls;
/// a Planner is not thread-safe: give each worker its own.
class Planner {
 public:
  virtual ~Planner() = default;
  /// Grows the workspace for grids of this size; cheap when it is already large enough. Engine
  /// calls it before plan(). Growing costs at most the zeroing of one malloc mmap threshold
  /// (32 MiB in the server): larger blocks are fresh pages, zeroed by the kernel as the search
  /// first touches them, which plan() pays for within its budget.
  virtual void prepare(const Grid& grid) = 0;
  /// The query has been validated (see Engine).
  virtual PlanResult plan(const Grid& grid, const Query& query, const Budget& budget) = 0;
  /// Bytes of workspace this planner holds (memory it shares with others excluded).
  virtual std::size_t workspace_bytes() const { return 0; }
  /// Frees workspace until at most keep_bytes are held; returns the bytes freed.
  virtual std::size_t trim(std::size_t /*keep_bytes*/) { return 0; }
};

namespace detail {
class GridSearchSpace;
}  // namespace detail

/// What one worker holds: a planner per algorithm, each with its reusable workspace (the grid
/// search's per-cell nodes and open lists are shared by all of them). Validates every query,
/// then dispatches once to the chosen algorithm.
///
/// Bounded work: every query stops within a few milliseconds of its deadline (every loop that can
/// run long is charged to the budget; growing the workspace zeroes nothing up front, fresh pages
/// are zeroed on first touch as the search reaches them), and the workspace never holds more than
/// workspace_bound(width, height).
class Engine {
 public:
  Engine();
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  PlanResult plan(const Grid& grid, const Query& query, const Budget& budget = {});

  /// Bytes the engine's planners hold in their workspaces now (allocated, whether touched or
  /// not: an upper bound on what they add to the process's RSS).
  std::size_t workspace_bytes() const;
  /// Releases workspace memory (really frees it) until at most keep_bytes are held; returns the
  /// bytes freed. trim(0) frees everything; the engine stays usable and regrows on demand (a
  /// query after a trim pays for touching fresh pages, within its budget). The server calls it
  /// after each reply.
  std::size_t trim(std::size_t keep_bytes);
  /// The most bytes workspace_bytes() can reach, at any moment of any query, after queries on
  /// grids of at most width × height cells since the engine was made or trim(0)'d:
  /// kWorkspaceBytesPerCell per padded cell, (width + 2) · (height + 2), plus
  /// kWorkspaceConstantBytes. Holds for every query validate() accepts: any algorithm, weight,
  /// K, Δ, m, cost model and grid. Memory the process adds beyond the workspace for a query is
  /// its result (the path, at most 8 B per cell) and, transiently, malloc's own slack.
  static std::size_t workspace_bound(std::size_t width, std::size_t height);
  /// The same for any grid of at most `cells` cells whatever its shape (a 1 × n strip has the
  /// most padding: 3·cells + 6 padded cells).
  static std::size_t workspace_bound(std::size_t cells);
  static constexpr std::size_t kWorkspaceBytesPerCell = 64;
  static constexpr std::size_t kWorkspaceConstantBytes = std::size_t{64} << 20;

 private:
  // Declared first so that it outlives the planners that refer to it.
  std::unique_ptr<detail::GridSearchSpace> space_;
  std::unique_ptr<Planner> astar_;
  std::unique_ptr<Planner> rstar_;
};

/// The validation Engine::plan does first: start_invalid / goal_invalid / invalid_params with a
/// message a person can act on, or ok.
Status validate(const Grid& grid, const Query& query, std::string* message);
/// The same without the start and goal checks: the parameters alone (cost model, weight, cell
/// costs, penalty, the algorithm's own), for a caller that chooses the endpoints later.
Status validate_parameters(const Grid& grid, const Query& query, std::string* message);

}  // namespace rstar::core
