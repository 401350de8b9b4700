#pragma once
// `rstar-client experiment`: the seed paper's parameter study in one command — plan, run (on the
// local worker pool), resume, and write records, CSV, report and plots into --out.

#include <cstdint>
#include <functional>
#include <stop_token>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "experiment/experiment_plan.hpp"

namespace CLI {
class App;
}

namespace rstar::cli {

struct ExperimentCommand {
  bool local = false;  ///< the default; accepted for symmetry with the other commands
  /// Plan through the rstar servers on `connection` (experiment/experiment_remote.hpp).
  bool remote = false;
  ConnectionOptions connection;
  /// --remote: requests in flight; 0 = 2 × the servers' workers.
  std::size_t in_flight = 0;
  std::string out;
  bool quick = false;
  std::vector<std::string> series;
  std::vector<std::string> types;
  std::string grids;  ///< "N" (the first N per type) or "A-B" (indices A..B); empty = 70
  std::int32_t seeds = 1;
  /// Empty = tail_safe, or both with --quick: the full design with `paper` takes about 2,200
  /// CPU-seconds (its tail), far over the 10 minutes the default must keep.
  std::vector<std::string> variants;
  /// The bindings of the runs that take them (w and dist series): "paper" or "tuned".
  std::string params = "paper";
  std::int64_t run_timeout_ms = kDefaultRunTimeoutMs;
  std::size_t jobs = 0;  ///< 0 = one worker per usable core
  std::string maps = "../shared/maps/movingai/street";
  bool resume = false;
  bool quiet = false;
  bool no_plots = false;
  bool mask_times = false;
  /// --series fit: the split's and R*'s seed.
  std::uint64_t seed = 1;
};

/// The --series value that runs the fit of the bindings (experiment/experiment_fit.hpp) instead.
inline constexpr const char* kFitSeries = "fit";

/// In-process hooks for tests.
struct ExperimentHooks {
  /// Called on a worker thread just before each run is planned.
  std::function<void(const PlannedRun&)> before_run;
  /// Interrupts the experiment after the runs in flight, as a kill would (minus the torn record).
  std::stop_token stop;
};

CLI::App* add_experiment_command(CLI::App& app, ExperimentCommand& command);

/// The design the options describe. Throws InputError for a bad --grids, --series, --types or
/// --variants.
ExperimentDesign design_of(const ExperimentCommand& command);

/// Exit codes: 0 done; 1 interrupted (rerun with --resume); 2 bad options or records of another
/// design; 3 --remote with no server (or one lost mid-run: rerun with --resume), or gnuplot
/// missing (everything else is written); 4 an invalid path or an internal error; 5 --remote and
/// a server answered without planning (too large a grid, ...).
int run_experiment(const ExperimentCommand& command, Context& context,
                   const ExperimentHooks& hooks = {});

}  // namespace rstar::cli
