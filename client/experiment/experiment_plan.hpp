#pragma once
// The experiment's design as data: which series exist, which values they take, and the pure
// expansion of a design into the list of runs. Everything else in the experiment (execution,
// resume, report) works from the plan this produces.
//
// The seed paper (Yakovlev, Baskin & Hramoin 2014) counts 25 R* configurations per grid, 70 grids
// of each of 3 types, 5,250 R* runs: series 1 (m, 8 values), series 2 (K, 8 values) and series 3
// (Δ with m = Δ/5 and K = Δ/20, 9 values). The preliminary weight series (5 values with the
// bindings) and series 3 with the binding K = max(10, Δ/20) are run as well and counted apart, as
// are the A* and WA*(3) references (one of each per grid; they take no seed).
//
// Beyond the paper, the opt-in series `dist` runs R* with the bindings at query distances from
// 500 to 10,000 on grids of side dist/10 + 1 (start and goal on opposite edges, as in the
// testbed), each grid with its own A*.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"

namespace rstar::cli {

enum class SeriesId : std::uint8_t {
  w,          ///< preliminary: the weight, with the bindings
  m,          ///< series 1: Δ = 500, K = 50, m varies
  k,          ///< series 2: Δ = 500, m = 100, K varies
  delta,      ///< series 3: m = Δ/5, K = Δ/20
  delta_k10,  ///< series 3 with the binding K = max(10, Δ/20)
  dist,       ///< beyond the paper, opt-in: the bindings at other query distances
  reference,  ///< A* and WA*(3)
};

struct SeriesInfo {
  SeriesId id;
  std::string_view name;       ///< as in --series, the CSV and the records
  std::string_view parameter;  ///< the varied parameter as the report writes it
  std::string_view title;
  /// One of the paper's 25 configurations per grid.
  bool in_paper_count;
  /// Run when --series is not given.
  bool by_default;
  std::vector<double> values;
};

/// Every series, in report order (w, m, k, delta, delta_k10, dist, reference).
std::span<const SeriesInfo> all_series();
const SeriesInfo& series_info(SeriesId id);
/// "w", "m", "k", "delta", "delta_k10", "dist"; also "1", "2", "3", "3b", "prelim", "K". Throws
/// std::invalid_argument naming the accepted spellings.
SeriesId parse_series(std::string_view text);

/// The testbed the paper used: 501×501, dist(s,g) = 5000 under costs 10/14.
inline constexpr std::int32_t kPaperGridSize = 501;
inline constexpr std::int32_t kPaperGridsPerType = 70;
inline constexpr std::int32_t kQuickGridsPerType = 1;
inline constexpr std::int64_t kDefaultRunTimeoutMs = 10'000;
inline constexpr double kReferenceWeight = 3.0;

/// What to run. The defaults are the full design with both R* variants and one seed.
struct ExperimentDesign {
  std::vector<SeriesId> series;  ///< R* series; empty = the five of the paper's design.
  std::vector<core::TestbedType> types = {core::TestbedType::rect, core::TestbedType::tetris,
                                          core::TestbedType::city};
  std::int32_t first_grid = 0;
  std::int32_t grids = kPaperGridsPerType;  ///< grids per type, from first_grid
  std::int32_t seeds = 1;                   ///< each R* run repeated with seeds 1..seeds
  std::vector<core::RStarVariant> variants = {core::RStarVariant::paper,
                                              core::RStarVariant::tail_safe};
  std::int32_t grid_size = kPaperGridSize;
  std::int64_t run_timeout_ms = kDefaultRunTimeoutMs;
  /// The named bindings (core::parse_bindings) of the runs that take them: the w and dist series.
  std::string params = "paper";

  /// The R* series to run, in report order (all but dist when `series` is empty).
  std::vector<SeriesId> r_star_series() const;
  /// A canonical text of everything that changes the runs: a resumed experiment must match it.
  std::string fingerprint() const;
};

/// The grid a run is planned on: the testbed generator's seed is grid_index + 1.
struct GridId {
  core::TestbedType type = core::TestbedType::rect;
  std::int32_t index = 0;
  /// Side of the grid; 0 = the design's grid_size (the dist series sets its own).
  std::int32_t size = 0;
  std::uint64_t seed() const { return static_cast<std::uint64_t>(index) + 1; }
  /// "rect/12", or "rect/12@1001" for a grid of its own size.
  std::string name() const;
  friend bool operator==(const GridId&, const GridId&) = default;
};

/// One run of the plan: a query on a generated grid, minus start and goal (the grid's own).
struct PlannedRun {
  std::uint32_t index = 0;  ///< position in the plan
  SeriesId series = SeriesId::reference;
  double value = 0;  ///< the series' parameter
  GridId grid;
  core::Algorithm algorithm = core::Algorithm::rstar;
  core::RStarVariant variant = core::RStarVariant::paper;  ///< meaningful for R* only
  std::uint64_t seed = 1;
  double weight = 0;         ///< 0 = bindings / algorithm default
  core::RStarParams params;  ///< 0 = bindings

  /// Stable identity within a plan, e.g. "k=25/rect/3/paper/s1" or "ref:astar/city/0".
  std::string key() const;
  bool counts_in_paper_design() const { return series_info(series).in_paper_count; }
};

struct ExperimentPlan {
  ExperimentDesign design;
  /// The design's grids, type-major then index; then the dist series' grids, if any.
  std::vector<GridId> grids;
  std::vector<PlannedRun> runs;  ///< grid-major, references first: a grid's runs are contiguous
};

/// Expands a design into its runs. Pure and deterministic. Throws std::invalid_argument for an
/// empty or out-of-range design.
ExperimentPlan expand_plan(const ExperimentDesign& design);

/// The side of the dist series' grid for a query distance: dist/10 + 1 (costs 10/14).
std::int32_t dist_grid_size(double dist);

/// R*'s query parameters for one series value (Δ in the paper's cost units).
struct SeriesPoint {
  double weight = 0;
  core::RStarParams params;
};
SeriesPoint series_point(SeriesId series, double value);

/// Counts, for tests and the report's design section.
struct PlanCounts {
  std::size_t paper_design = 0;  ///< R* runs among the paper's 25 configurations per grid
  std::size_t extra_rstar = 0;   ///< w, delta_k10 and dist series
  std::size_t references = 0;    ///< A* and WA* (the dist series' A* included)
  std::size_t total() const { return paper_design + extra_rstar + references; }
};
PlanCounts count_runs(const ExperimentPlan& plan,
                      std::optional<core::RStarVariant> variant = std::nullopt);

}  // namespace rstar::cli
