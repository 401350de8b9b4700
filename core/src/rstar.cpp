// R* (Likhachev & Stentz, AAAI 2008) over the padded grid.
//
// Γ, the sparse graph, holds the start, the goal once some state comes within Δ of it, and the
// random successors: K distinct free cells drawn from the midpoint circle of radius Δ/c_hv around
// each expanded state. An edge of Γ starts with the heuristic as its cost estimate; its real path
// is found lazily, when its head is selected for expansion, by a weighted A* limited to m
// expansions. OPEN is ordered by [AVOID, g + w·h]. The search ends when the goal is selected with
// its path computed.
//
// Choices the papers leave open, made here:
// - A failed limited search sets the edge's estimate to the smallest g + h left in its OPEN (a
// lower
//   bound on the real cost, as SBPL does), and the state is re-parented to the predecessor that
//   minimises g(pred) + estimate, which may be the same one.
// - A local search that exhausts its OPEN proves its target unreachable from a reachable state, so
//   (the grid being undirected) from the start: the state is dropped, and a dropped goal is
//   no_path.
// - States in CLOSED are neither re-parented nor re-opened (as in the paper and SBPL).
// - Successors that are already closed are skipped; every other draw adds an edge, so a state
//   keeps all its predecessors for re-parenting.
// - Equal keys pop the state with the larger g first.
// - Completeness: if OPEN runs dry before any expanded state came within Δ of the goal, the goal
//   is connected to the closed state with the best g + h, so R* finds a path whenever one exists.
// - With a cell cost layer (Query::cell_costs) the local searches price every move with it, so a
//   computed edge's cost, g and the path's cost include the cells' costs; the heuristic, the
//   estimate of an edge not yet computed and the bindings of Δ stay the octile distance, still a
//   lower bound because cell costs only add to a move.
//
// The two variants (RStarVariant::paper and ::tail_safe) run this one search; the rules in which
// they differ, and only those, are the two policies PaperRules and TailSafeRules below, each
// with the reasons for its rules.
//
// Both variants cap Γ's memory (states, edges, local paths, OPEN) at kGraphBytes: past it R*
// finishes with the same weighted A* and says "memory cap" in the message. No accepted K, Δ or m
// can then make a query hold more than Engine::workspace_bound.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "circle.hpp"
#include "grid_search.hpp"
#include "planners.hpp"
#include "rstar/core/rng.hpp"

namespace rstar::core::detail {
namespace {

constexpr std::uint32_t kNone = UINT32_MAX;
/// The tail-safe work cap is never below this many expansions, so small grids keep plain R*.
constexpr std::uint64_t kMinWorkCap = 20'000;
/// The most bytes Γ (states, edges, their local paths, OPEN) may hold: beyond it R* finishes
/// with one weighted A*, as at the work cap. A constant, so that no K, Δ or m can make R*'s
/// memory grow past what the grid's cells allow (Engine::workspace_bound).
constexpr std::size_t kGraphBytes = std::size_t{48} << 20;

enum class EdgeState : std::uint8_t { untried, failed, computed, unreachable };

struct Edge {
  std::uint32_t from;
  std::uint32_t to;
  std::uint32_t next_in;  ///< next edge into `to`
  Cost clow;              ///< exact cost once computed, otherwise a lower-bound estimate
  std::uint32_t path_begin = 0;
  std::uint32_t path_size = 0;
  EdgeState state = EdgeState::untried;
};

struct State {
  std::uint32_t cell;
  Cell xy;
  Cost g = kInfiniteCost;
  Cost h = 0;        ///< dist(state, goal)
  Cost h_start = 0;  ///< dist(start, state)
  std::uint32_t bp = kNone;
  std::uint32_t first_in = kNone;
  std::uint32_t version = 0;
  bool closed = false;
  bool avoid = false;  ///< PaperRules' label
  bool dead = false;
};

struct OpenEntry {
  bool avoid;
  Cost f;
  Cost g;
  std::uint32_t state;
  std::uint32_t version;
};

struct Later {
  bool operator()(const OpenEntry& a, const OpenEntry& b) const {
    if (a.avoid != b.avoid) return a.avoid;
    if (a.f != b.f) return a.f > b.f;
    return a.g < b.g;
  }
};

/// Why a state's predecessor or g changed, for the policies' AVOID rules.
enum class Relabel : std::uint8_t {
  new_predecessor,  ///< an edge drawn (or the goal connected) gave it a lower g
  reparented,       ///< its edge's local search failed or cost too much: the best in-edge chosen
  kept,             ///< its edge's local search found a path cheap enough to keep it
};

// The variants' policies: where, and only where, RStarVariant::paper and ::tail_safe differ. The
// search is a template over them (resolved at compile time, one instantiation each), so its loop
// has no variant test. Each policy supplies:
// - avoided(s, bp, too_costly): s's priority class (AVOID or not) when it is pushed, given the
//   state of its edge from the current predecessor and whether g(s) > w·dist(start, s);
// - relabel(s, why, too_costly): s's own label, after its predecessor or g changed (why) and
//   before it is pushed;
// - kFailedEdgesLast: a predecessor edge whose limited search failed ranks below every untried or
//   computed one, in choosing the best predecessor and when a fresh edge is drawn;
// - lattice_spacing(radius): successors snap to a lattice of that spacing (1: no lattice);
// - kLearnsComponent: the first exhausted local search marks the start's component;
// - work_cap(free_cells): expansions after which R* finishes with weighted A*.
// relabel is called wherever a state's g or predecessor changes, so a rule that recomputes the
// priority class on every such change (the published R* read more strictly) is a change to a
// policy alone.

/// RStarVariant::paper, as Likhachev & Stentz publish it: AVOID is a label on the state that
/// never clears, set when a state's g first exceeds w·dist(start, s) through a new predecessor,
/// or when its local search fails or costs too much. No lattice, no learnt component, no cap.
struct PaperRules {
  static bool avoided(const State& s, EdgeState /*bp*/, bool /*too_costly*/) { return s.avoid; }
  static void relabel(State& s, Relabel why, bool too_costly) {
    if (why == Relabel::reparented || (why == Relabel::new_predecessor && too_costly))
      s.avoid = true;
  }
  static constexpr bool kFailedEdgesLast = false;
  static std::int32_t lattice_spacing(std::int32_t /*radius_cells*/) { return 1; }
  static constexpr bool kLearnsComponent = false;
  static std::uint64_t work_cap(std::uint64_t /*free_cells*/) { return UINT64_MAX; }
};

/// RStarVariant::tail_safe, the default. Each rule was measured to remove R*'s tail
/// (shared/notes/rstar-cost.md; the benchmarks and the experiment report show it):
/// - AVOID belongs to the edge from the current predecessor, and a state is avoided only when
///   every one of its predecessor edges has failed: a new or untried predecessor edge makes it
///   ordinary again and gives it a fresh limited search; a state whose g exceeds
///   w·dist(start, s) is avoided too (avoided, kFailedEdgesLast; relabel keeps no label);
/// - successors snap to a lattice of spacing radius/4 (absolute coordinates), so nearby draws
///   coincide and Γ stays small in heuristic pockets;
/// - the first exhausted local search has explored the start's whole component: from then on
///   successors outside it are never drawn, and a goal outside it is no_path at once;
/// - a work cap: once R* has spent as many expansions (high-level and local) as a quarter of the
///   grid's free cells — a quarter of what A* could ever cost — it finishes with one weighted A*
///   from start to goal (same w; cost ≤ w · optimal), and says so in the result's message. On
///   the seed's testbed it never triggers; it bounds the tail on maps where dist(s,g) badly
///   underestimates the path.
struct TailSafeRules {
  static bool avoided(const State& /*s*/, EdgeState bp, bool too_costly) {
    return bp == EdgeState::failed || too_costly;
  }
  static void relabel(State& /*s*/, Relabel /*why*/, bool /*too_costly*/) {}
  static constexpr bool kFailedEdgesLast = true;
  static std::int32_t lattice_spacing(std::int32_t radius_cells) {
    return std::max(1, radius_cells / 4);
  }
  static constexpr bool kLearnsComponent = true;
  static std::uint64_t work_cap(std::uint64_t free_cells) {
    return std::max<std::uint64_t>(kMinWorkCap, free_cells / 4);
  }
};

class RStarPlanner final : public Planner {
 public:
  explicit RStarPlanner(GridSearchSpace& local) : local_(local) {}

  void prepare(const Grid& grid) override {
    const std::size_t n = grid.padded_size();
    local_.reserve(n);
    cell_stamp_.ensure(n);
    cell_state_.ensure(n);
    reach_.ensure(n);
  }

  std::size_t workspace_bytes() const override { return graph_bytes() + cell_bytes(); }

  std::size_t trim(std::size_t keep_bytes) override {
    const std::size_t before = workspace_bytes();
    if (before <= keep_bytes) return 0;
    release_vector(states_);
    release_vector(edges_);
    release_vector(paths_);
    release_vector(open_);
    release_vector(candidates_);
    release_vector(chain_);
    release_vector(circle_);
    circle_radius_ = -1;
    if (workspace_bytes() > keep_bytes) {
      cell_stamp_.release();
      cell_state_.release();
      reach_.release();
    }
    return before - workspace_bytes();
  }

  PlanResult plan(const Grid& grid, const Query& query, const Budget& budget) override {
    const auto t0 = std::chrono::steady_clock::now();
    PlanResult result = query.variant == RStarVariant::paper
                            ? search<PaperRules>(grid, query, budget)
                            : search<TailSafeRules>(grid, query, budget);
    result.telemetry.avoid_labels = avoid_labels_;
    if (query.record_states) {
      result.states.reserve(states_.size());
      for (const State& s : states_)
        result.states.push_back(s.xy);
    }
    result.telemetry.time_us =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    return result;
  }

 private:
  template <class Rules>
  PlanResult search(const Grid& grid, const Query& query, const Budget& budget) {
    PlanResult result;
    Telemetry& t = result.telemetry;
    grid_ = &grid;
    costs_ = query.costs;
    cell_costs_used_ = make_cell_cost_table(query, cell_costs_) ? &cell_costs_ : nullptr;
    params_ = resolve_rstar_params(query.rstar, query.weight, costs_.dist(query.start, query.goal),
                                   costs_);
    t.rstar = params_;
    t.weight = params_.weight;
    t.seed = query.seed;
    weight_ = params_.weight;
    spacing_ = Rules::lattice_spacing(params_.radius_cells);
    if (circle_radius_ != params_.radius_cells) {
      // Every cell of a circle wider than the grid's diagonal lies outside the grid: skip
      // drawing it (a radius of 32768 is 185 k cells to sort, before the first clock check).
      const double diagonal = std::hypot(grid.width(), grid.height());
      if (params_.radius_cells > diagonal + 2) {
        circle_.clear();
        circle_radius_ = -1;  // depends on this grid: not cached
      } else {
        circle_ = midpoint_circle(params_.radius_cells);
        circle_radius_ = params_.radius_cells;
      }
    }
    begin_query();
    start_xy_ = query.start;
    goal_xy_ = query.goal;
    goal_cell_ = grid.raw_index(query.goal);
    Rng rng(query.seed);
    BudgetMeter meter(budget);
    meter.set_soft_cap(Rules::work_cap(grid.cell_count() - grid.blocked_count()));
    const SearchSetup setup{&grid, costs_, weight_, cell_costs_used_};

    const std::uint32_t start = state_at(grid.raw_index(query.start));
    states_[start].g = 0;
    push<Rules>(start);

    auto finish = [&](Status status, std::string message) {
      result.status = status;
      result.message = std::move(message);
      t.cells = states_.size();
      return std::move(result);
    };

    for (bool fallback_done = false;;) {
      while (!open_.empty()) {
        std::pop_heap(open_.begin(), open_.end(), Later{});
        const OpenEntry top = open_.back();
        open_.pop_back();
        State& s = states_[top.state];
        if (top.version != s.version || s.closed || s.dead) continue;
        if (component_known_ && reach_[s.cell] != query_stamp_) {
          s.dead = true;
          continue;
        }
        const std::uint32_t id = top.state;
        if (id != start && edges_[s.bp].state != EdgeState::computed) {
          // Re-evaluate: find the real path of the edge from the predecessor.
          Edge& e = edges_[s.bp];
          const std::uint32_t from_cell = states_[e.from].cell;
          const std::uint64_t limit =
              top.avoid ? UINT64_MAX : static_cast<std::uint64_t>(params_.m);
          const SearchOutcome out =
              local_search(setup, query.diagonal, from_cell, s.cell, limit, meter, t);
          if (out.end == SearchEnd::budget) {
            if (meter.soft_stopped())
              return finish_with_wastar(grid, query, meter, result, kWorkCap);
            return finish(meter.status(), meter.why());
          }
          const bool kept = reevaluate<Rules>(id, out, meter);
          if (path_refused_ || graph_full())
            return finish_with_wastar(grid, query, meter, result, kMemoryCap);
          if (!kept) {
            if (id == goal_id())
              return finish(Status::no_path, "the goal is not reachable from the start");
            if (component_known_ && reach_[goal_cell_] != query_stamp_) {
              return finish(Status::no_path, "the goal is not reachable from the start");
            }
          }
          continue;
        }
        if (s.cell == goal_cell_) {
          extract(id, start, result, meter);
          t.cells = states_.size();
          return result;
        }
        ++t.expansions;
        if (!meter.charge()) {
          if (meter.soft_stopped()) return finish_with_wastar(grid, query, meter, result, kWorkCap);
          return finish(meter.status(), meter.why());
        }
        expand<Rules>(id, rng, meter);
        if (graph_full()) return finish_with_wastar(grid, query, meter, result, kMemoryCap);
        if (!meter.tick(0)) return finish(meter.status(), meter.why());
      }
      // OPEN ran dry before the goal came within Δ of an expanded state (every draw blocked, out of
      // the grid or closed). Completeness fallback: connect the goal to the closed state with the
      // best g + h; its local search, unlimited once AVOID, finds the path or proves there is none.
      if (fallback_done || goal_id() != kNone) break;
      fallback_done = true;
      connect_goal<Rules>(meter);
    }
    return finish(Status::no_path, "the goal is not reachable from the start");
  }

  enum Cap : std::uint8_t { kWorkCap, kMemoryCap };

  /// A local search (or the final weighted A*), counted in the telemetry.
  SearchOutcome local_search(const SearchSetup& setup, DiagonalRule rule, std::uint32_t source,
                             std::uint32_t target, std::uint64_t limit, BudgetMeter& meter,
                             Telemetry& t) {
    const SearchOutcome out = search_grid(setup, rule, local_, source, target, limit, meter);
    ++t.local_searches;
    t.local_expansions += out.expansions;
    t.local_peak_cells = std::max<std::uint64_t>(t.local_peak_cells, out.generated);
    return out;
  }

  /// Weighted A* from start to goal with the query's weight, after R* hit its work cap or Γ its
  /// memory cap.
  PlanResult finish_with_wastar(const Grid& grid, const Query& query, BudgetMeter& meter,
                                PlanResult& result, Cap cap) {
    Telemetry& t = result.telemetry;
    t.cells = states_.size();
    meter.lift_soft_cap();
    if (cap == kMemoryCap) {
      // Γ is done with: let the weighted A* have its memory.
      release_vector(states_);
      release_vector(edges_);
      release_vector(paths_);
      release_vector(open_);
    }
    const SearchSetup setup{&grid, costs_, weight_, cell_costs_used_};
    const std::uint32_t source = grid.raw_index(query.start);
    const SearchOutcome out =
        local_search(setup, query.diagonal, source, goal_cell_, UINT64_MAX, meter, t);
    switch (out.end) {
      case SearchEnd::found:
        if (take_found_path(grid, local_, source, goal_cell_, out.cost, costs_, meter, result)) {
          result.message = cap == kWorkCap
                               ? "R* reached its work cap; the path was finished by weighted A*"
                               : "R* reached its memory cap; the path was finished by weighted A*";
        }
        return std::move(result);
      case SearchEnd::budget:
        result.status = meter.status();
        result.message = meter.why();
        return std::move(result);
      case SearchEnd::exhausted:
      case SearchEnd::limit:
        break;
    }
    result.status = Status::no_path;
    result.message = "the goal is not reachable from the start";
    return std::move(result);
  }

  template <class Rules>
  void connect_goal(BudgetMeter& meter) {
    meter.tick(states_.size() / 8);
    std::uint32_t best = kNone;
    Cost best_f = kInfiniteCost;
    for (std::uint32_t i = 0; i < states_.size(); ++i) {
      const State& s = states_[i];
      if (s.closed && !s.dead && s.g + s.h < best_f) {
        best_f = s.g + s.h;
        best = i;
      }
    }
    if (best == kNone) return;
    const std::uint32_t goal = state_at(goal_cell_);
    State& t = states_[goal];
    const Cost estimate = states_[best].h;
    edges_.push_back({best, goal, t.first_in, estimate});
    t.first_in = static_cast<std::uint32_t>(edges_.size() - 1);
    t.bp = t.first_in;
    t.g = states_[best].g + estimate;
    Rules::relabel(t, Relabel::new_predecessor, too_costly(t));
    push<Rules>(goal);
  }

  void begin_query() {
    if (query_stamp_ == UINT32_MAX) {
      cell_stamp_.zero();
      reach_.zero();
      query_stamp_ = 0;
    }
    ++query_stamp_;
    component_known_ = false;
    path_refused_ = false;
    avoid_labels_ = 0;
    states_.clear();
    edges_.clear();
    paths_.clear();
    open_.clear();
  }

  std::uint32_t goal_id() const {
    return cell_stamp_[goal_cell_] == query_stamp_ ? cell_state_[goal_cell_] : kNone;
  }

  std::uint32_t state_at(std::uint32_t cell) {
    if (cell_stamp_[cell] == query_stamp_) return cell_state_[cell];
    const auto id = static_cast<std::uint32_t>(states_.size());
    State s;
    s.cell = cell;
    s.xy = grid_->cell_of_raw(cell);
    s.h = costs_.dist(s.xy, goal_xy_);
    s.h_start = costs_.dist(start_xy_, s.xy);
    states_.push_back(s);
    cell_stamp_[cell] = query_stamp_;
    cell_state_[cell] = id;
    return id;
  }

  bool too_costly(const State& s) const {
    return static_cast<double>(s.g) > weight_ * static_cast<double>(s.h_start);
  }

  /// The state of the edge from s's current predecessor (untried when it has none).
  EdgeState bp_state(const State& s) const {
    return s.bp == kNone ? EdgeState::untried : edges_[s.bp].state;
  }

  template <class Rules>
  void push(std::uint32_t id) {
    State& s = states_[id];
    ++s.version;
    open_.push_back({Rules::avoided(s, bp_state(s), too_costly(s)), s.g + weigh(s.h, weight_), s.g,
                     id, s.version});
    std::push_heap(open_.begin(), open_.end(), Later{});
  }

  /// Applies a local search's outcome to the state and puts it back into OPEN. False when the
  /// state has been proved unreachable and dropped.
  template <class Rules>
  bool reevaluate(std::uint32_t id, const SearchOutcome& out, BudgetMeter& meter) {
    State& s = states_[id];
    Edge& e = edges_[s.bp];
    switch (out.end) {
      case SearchEnd::found:
        // The path has at most cost / c_hv + 1 cells: leave it unstored when Γ would pass its
        // cap (the caller then finishes with weighted A*).
        if (graph_full(static_cast<std::size_t>(out.cost / costs_.straight + 1) *
                       sizeof(std::uint32_t))) {
          path_refused_ = true;
          return true;
        }
        e.state = EdgeState::computed;
        e.clow = out.cost;
        e.path_begin = static_cast<std::uint32_t>(paths_.size());
        append_path(local_, states_[e.from].cell, s.cell, paths_);
        e.path_size = static_cast<std::uint32_t>(paths_.size()) - e.path_begin;
        break;
      case SearchEnd::limit:
        e.state = EdgeState::failed;
        e.clow = std::max(e.clow, out.open_lower_bound);
        ++avoid_labels_;
        break;
      case SearchEnd::exhausted:
        e.state = EdgeState::unreachable;
        s.dead = true;
        if (Rules::kLearnsComponent && !component_known_) learn_component(meter);
        return false;
      case SearchEnd::budget:
        break;
    }
    const bool reparent =
        e.state != EdgeState::computed ||
        static_cast<double>(states_[e.from].g + e.clow) > weight_ * static_cast<double>(s.h_start);
    if (reparent) s.bp = best_predecessor<Rules>(s, meter);
    s.g = states_[edges_[s.bp].from].g + edges_[s.bp].clow;
    Rules::relabel(s, reparent ? Relabel::reparented : Relabel::kept, too_costly(s));
    push<Rules>(id);
    return true;
  }

  /// The in-edge minimising g(pred) + estimate; with Rules::kFailedEdgesLast an edge whose
  /// limited search failed is taken only when no untried or computed edge is left.
  template <class Rules>
  std::uint32_t best_predecessor(const State& s, BudgetMeter& meter) const {
    std::uint32_t best = kNone;
    Cost best_g = kInfiniteCost;
    bool best_failed = true;
    std::uint64_t walked = 0;
    for (std::uint32_t in = s.first_in; in != kNone; in = edges_[in].next_in) {
      ++walked;
      const Edge& cand = edges_[in];
      if (cand.state == EdgeState::unreachable) continue;
      const bool failed = Rules::kFailedEdgesLast && cand.state == EdgeState::failed;
      const Cost g = states_[cand.from].g + cand.clow;
      if ((best_failed && !failed) || (failed == best_failed && g < best_g)) {
        best_g = g;
        best = in;
        best_failed = failed;
      }
    }
    meter.tick(walked / 8);
    return best;  // never kNone while the state has an edge that is not unreachable
  }

  /// After an exhausted local search from a reachable state, its CLOSED is the start's component.
  void learn_component(BudgetMeter& meter) {
    const SearchNode* nodes = local_.nodes();
    const std::uint32_t closed = local_.closed_stamp();
    const std::size_t n = grid_->padded_size();
    // A pass over every cell: checked in steps, and left unlearnt (it only saves work) when the
    // budget runs out on the way.
    constexpr std::size_t kStep = std::size_t{1} << 16;
    for (std::size_t i = 0; i < n; ++i) {
      if (nodes[i].stamp == closed) reach_[i] = query_stamp_;
      if ((i & (kStep - 1)) == kStep - 1 && !meter.tick(kStep / 16)) return;
    }
    component_known_ = true;
  }

  std::int32_t snap(std::int32_t v) const {
    return spacing_ == 1 ? v : ((v + spacing_ / 2) / spacing_) * spacing_;
  }

  template <class Rules>
  void expand(std::uint32_t id, Rng& rng, BudgetMeter& meter) {
    states_[id].closed = true;
    const Cell c = states_[id].xy;
    const std::uint32_t self = states_[id].cell;
    // The local searches' node stamps mark the cells drawn (no local search is running now).
    local_.begin(grid_->padded_size());
    SearchNode* mark = local_.nodes();
    const std::uint32_t mark_stamp = local_.open_stamp();
    // The circle is sorted by row: only its rows that fall inside the grid are visited, so a
    // radius far beyond the grid costs no more than the grid's height.
    const auto rows_from = std::lower_bound(circle_.begin(), circle_.end(), -c.y,
                                            [](Cell off, std::int32_t y) { return off.y < y; });
    const auto rows_to = std::lower_bound(rows_from, circle_.end(), grid_->height() - c.y,
                                          [](Cell off, std::int32_t y) { return off.y < y; });
    meter.tick(static_cast<std::uint64_t>(rows_to - rows_from) / 8 +
               static_cast<std::uint64_t>(params_.k));
    candidates_.clear();
    for (auto it = rows_from; it != rows_to; ++it) {
      const Cell off = *it;
      Cell x{c.x + off.x, c.y + off.y};
      if (!grid_->in_bounds(x)) continue;
      x = {snap(x.x), snap(x.y)};
      if (!grid_->is_free(x)) continue;
      const std::uint32_t cell = grid_->raw_index(x);
      if (cell == self || mark[cell].stamp == mark_stamp) continue;
      if (component_known_ && reach_[cell] != query_stamp_) continue;
      mark[cell].stamp = mark_stamp;
      candidates_.push_back(cell);
    }
    const auto n = static_cast<std::uint32_t>(candidates_.size());
    const std::uint32_t k = std::min<std::uint32_t>(static_cast<std::uint32_t>(params_.k), n);
    for (std::uint32_t i = 0; i < k; ++i) {
      std::swap(candidates_[i], candidates_[i + rng.below(n - i)]);
    }
    candidates_.resize(k);
    if (costs_.dist(c, goal_xy_) <= params_.delta && goal_cell_ != self &&
        std::find(candidates_.begin(), candidates_.end(), goal_cell_) == candidates_.end()) {
      candidates_.push_back(goal_cell_);
    }

    const Cost g = states_[id].g;
    std::uint32_t drawn = 0;
    for (const std::uint32_t cell : candidates_) {
      if ((++drawn & 255) == 0 && graph_full()) return;
      const std::uint32_t to = state_at(cell);  // may grow states_: no references across it
      State& t = states_[to];
      if (t.closed || t.dead) continue;
      const Cost estimate = costs_.dist(c, t.xy);
      const auto eid = static_cast<std::uint32_t>(edges_.size());
      edges_.push_back({id, to, t.first_in, estimate});
      t.first_in = eid;
      // With Rules::kFailedEdgesLast a fresh edge replaces a better one whose search failed.
      const bool supersedes = Rules::kFailedEdgesLast && bp_state(t) == EdgeState::failed;
      if (t.bp == kNone || g + estimate < t.g || supersedes) {
        t.bp = eid;
        t.g = g + estimate;
        Rules::relabel(t, Relabel::new_predecessor, too_costly(t));
        push<Rules>(to);
      }
    }
  }

  void extract(std::uint32_t goal, std::uint32_t start, PlanResult& result, BudgetMeter& meter) {
    chain_.clear();
    for (std::uint32_t s = goal; s != start; s = edges_[states_[s].bp].from)
      chain_.push_back(states_[s].bp);
    std::vector<Cell>& path = result.path;
    path.push_back(states_[start].xy);
    Cost cost = 0;
    for (auto it = chain_.rbegin(); it != chain_.rend(); ++it) {
      const Edge& e = edges_[*it];
      for (std::uint32_t i = e.path_begin; i < e.path_begin + e.path_size; ++i)
        path.push_back(grid_->cell_of_raw(paths_[i]));
      cost += e.clow;
      // Past the deadline the path is still finished: it is at most Γ's cap, a few milliseconds.
      meter.tick(e.path_size / 16);
    }
    set_found(result, costs_, cost);
  }

  std::size_t graph_bytes() const {
    return states_.capacity() * sizeof(State) + edges_.capacity() * sizeof(Edge) +
           paths_.capacity() * sizeof(std::uint32_t) + open_.capacity() * sizeof(OpenEntry) +
           candidates_.capacity() * sizeof(std::uint32_t) +
           chain_.capacity() * sizeof(std::uint32_t) + circle_.capacity() * sizeof(Cell);
  }
  std::size_t cell_bytes() const {
    return cell_stamp_.bytes() + cell_state_.bytes() + reach_.bytes();
  }
  /// Γ's bytes in use (graph_bytes() counts what it holds: at most twice this, as a vector's
  /// capacity is at most twice the most it has held).
  std::size_t graph_used_bytes() const {
    return states_.size() * sizeof(State) + edges_.size() * sizeof(Edge) +
           paths_.size() * sizeof(std::uint32_t) + open_.size() * sizeof(OpenEntry);
  }
  /// Checked after every expansion and local search, every 256 successors within an expansion,
  /// and before a local path is stored: Γ's use stays within half the cap plus 256 successors, so
  /// what it holds (a vector's capacity is at most twice its peak size) stays within kGraphBytes
  /// plus a little.
  bool graph_full(std::size_t more_bytes = 0) const {
    return graph_used_bytes() + more_bytes > kGraphBytes / 2;
  }

  // Per query.
  const Grid* grid_ = nullptr;
  CostModel costs_;
  ResolvedRStarParams params_;
  double weight_ = 3.0;
  std::int32_t spacing_ = 1;
  Cell start_xy_;
  Cell goal_xy_;
  std::uint32_t goal_cell_ = 0;
  std::uint64_t avoid_labels_ = 0;
  bool component_known_ = false;
  bool path_refused_ = false;   ///< a local path was not stored: Γ is at its cap
  CellCostTable cell_costs_{};  ///< the query's cost layer as a table (4 KiB)
  const CellCostTable* cell_costs_used_ = nullptr;  ///< &cell_costs_, or nullptr without costs

  // Reused across queries.
  GridSearchSpace& local_;
  std::vector<State> states_;
  std::vector<Edge> edges_;
  std::vector<std::uint32_t> paths_;
  std::vector<OpenEntry> open_;
  ZeroedArray<std::uint32_t> cell_stamp_;
  ZeroedArray<std::uint32_t> cell_state_;
  ZeroedArray<std::uint32_t> reach_;
  std::uint32_t query_stamp_ = 0;
  std::vector<Cell> circle_;
  std::int32_t circle_radius_ = -1;
  std::vector<std::uint32_t> candidates_;
  std::vector<std::uint32_t> chain_;
};

}  // namespace

std::unique_ptr<Planner> make_rstar_planner(GridSearchSpace& space) {
  return std::make_unique<RStarPlanner>(space);
}

}  // namespace rstar::core::detail
