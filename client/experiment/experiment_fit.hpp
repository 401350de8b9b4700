#pragma once
// `rstar-client experiment fit`: fits the coefficients of the bindings
//   Δ = dist/a,  K = max(b, Δ/c),  m = Δ/d,  and the weight w
// for R* tail_safe by a full-factorial search on training grids, then evaluates the paper's
// bindings, the best fit and the training Pareto front on disjoint test grids of every type and
// query distance, on the Moving AI maps, and against A*.
//
// The objective is deterministic, so the fit is the same on a busy machine as on an idle one:
//   J = geometric mean over queries of (expansions × length / optimal length),
// where R*'s expansions count its local searches. Worker CPU and wall time are measured and
// reported beside it, never used to choose.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rstar/core/planner.hpp"
#include "rstar/core/rstar_params.hpp"
#include "rstar/core/testbed.hpp"

namespace rstar::cli {

struct Context;

/// The values tried for each coefficient; the search space is their full cross product.
struct FitSpace {
  std::vector<double> a;
  std::vector<std::int32_t> b;
  std::vector<double> c;
  std::vector<double> d;
  std::vector<double> w;
  std::size_t size() const { return a.size() * b.size() * c.size() * d.size() * w.size(); }
};
/// Every combination once, a-major (then b, c, d, w), in the order of each list.
std::vector<core::RStarBindings> expand_space(const FitSpace& space);

/// Generated grids of the fit have indices from here on, apart from the reproduction's 0..69.
inline constexpr std::int32_t kFitFirstIndex = 1000;

/// Which grid indices train and which test: the pool kFitFirstIndex .. + train + test − 1,
/// shuffled by `seed`; the first `train` of it train, the rest test.
struct FitSplit {
  std::vector<std::int32_t> train;
  std::vector<std::int32_t> test;
};
FitSplit split_grids(std::int32_t train, std::int32_t test, std::uint64_t seed);

struct FitDesign {
  FitSpace space;
  std::vector<core::TestbedType> types = {core::TestbedType::rect, core::TestbedType::tetris,
                                          core::TestbedType::city};
  /// Query distances (costs 10/14) of the training and test grids, each on grids of side
  /// dist/10 + 1 with start and goal on opposite edges.
  std::vector<double> train_dists;
  std::vector<double> test_dists;
  std::int32_t train_grids = 0;  ///< per type and distance
  std::int32_t test_grids = 0;   ///< per type and distance
  /// Moving AI scenarios per map (evenly spaced over the lines of optimal length ≥ 50 cells).
  std::int32_t scen_per_map = 0;
  /// The split's shuffle and R*'s successor sampling.
  std::uint64_t seed = 1;
  core::RStarVariant variant = core::RStarVariant::tail_safe;
  std::int64_t run_timeout_ms = 5000;
};
/// The fit the committed report shows.
FitDesign full_fit_design();
/// CI's end-to-end run: a few configurations on small grids and a few scenarios per map.
FitDesign quick_fit_design();

struct FitCommand {
  std::string out;
  bool quick = false;
  std::uint64_t seed = 1;
  std::size_t jobs = 0;  ///< 0 = one worker per usable core
  std::string city_maps = "../shared/maps/movingai/street";
  /// Root of the Moving AI folders (street, maze, ...): every NAME.map with a NAME.map.scen.
  std::string movingai = "../shared/maps/movingai";
  bool quiet = false;
  bool no_plots = false;
};

/// What one fit chose, for the command's summary and the tests.
struct FitOutcome {
  core::RStarBindings best;
  double best_train_objective = 0;
  double paper_train_objective = 0;
  double best_test_objective = 0;
  double paper_test_objective = 0;
  std::size_t runs = 0;
  double wall_seconds = 0;
};

/// Runs the fit, writes report.md, configs.csv, runs.csv and plots/ into command.out. Throws
/// InputError for a missing folder or map. Exit code as run_experiment's.
int run_fit(const FitCommand& command, Context& context, FitOutcome* outcome = nullptr);

}  // namespace rstar::cli
