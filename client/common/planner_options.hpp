#pragma once
// The planner options every planning command shares (plan, scen, load, locally and over DDS), and
// the one mapping from those options to a core::Query and core::Budget.

#include <cstdint>
#include <stop_token>
#include <string>

#include "rstar/core/grid.hpp"
#include "rstar/core/planner.hpp"

namespace CLI {
class App;
}

namespace rstar::cli {

/// What the user asked for, as parsed; 0 means "the default" wherever the core says so.
struct PlannerOptions {
  std::string algorithm = "rstar";
  std::string variant = "tail_safe";
  /// The bindings that set what K, delta, m and weight leave at 0: "paper" or "tuned".
  std::string params = "paper";
  std::int32_t k = 0;
  double delta = 0;
  std::int64_t m = 0;
  double weight = 0;
  std::uint64_t seed = 1;
  std::string costs = "10,14";
  bool corner_cutting = false;
  std::int64_t timeout_ms = 0;
  std::uint64_t max_expansions = 0;
};

/// Adds --algorithm, --variant, --params, --K, --delta, --m, --weight, --seed, --costs,
/// --corner-cutting,
/// --timeout-ms and --max-expansions, validated by CLI11, under an option group "Planner".
void add_planner_options(CLI::App& app, PlannerOptions& options);

/// The query the options describe. Throws std::invalid_argument for an unknown algorithm, variant,
/// parameter set or cost model; numeric ranges are left to core::validate (Engine reports
/// invalid_params). For R* with a parameter set other than the paper's, the set is resolved here
/// for dist(start, goal), so the query carries explicit K, delta, m and weight (and travels as
/// such to a server, which knows only the paper's bindings).
core::Query make_query(const PlannerOptions& options, core::Cell start, core::Cell goal);

/// The budget the options describe, with the deadline counted from now: call it just before
/// planning.
core::Budget make_budget(const PlannerOptions& options, std::stop_token stop = {});

/// Parses "X,Y" (whole numbers, optional spaces around them). Throws std::invalid_argument saying
/// what is wrong.
core::Cell parse_cell(const std::string& text);

/// "no_corner_cutting" or "corner_cutting".
std::string_view to_string(core::DiagonalRule rule);

}  // namespace rstar::cli
