#pragma once
// `rstar-client load`: drives the rstar servers with a workload (closed or open loop) through the
// load engine and prints what it measured; `rstar-client report`: the same summary, or an export,
// from the records file a load run wrote.

#include <cstdint>
#include <stop_token>
#include <string>

#include "cli/commands.hpp"
#include "common/planner_options.hpp"

namespace CLI {
class App;
}

namespace rstar::cli {

struct LoadCommand {
  ConnectionOptions connection;
  std::size_t concurrency = 0;  ///< 0: 1, unless --rate
  double rate = 0;
  std::size_t max_in_flight = 10'000;
  std::uint64_t schedule_seed = 1;
  double duration_s = 0;
  std::uint64_t requests = 0;
  double warmup_s = 0;
  std::string map;
  std::string scen;
  std::size_t limit = 0;
  std::string testbed;
  std::size_t testbed_count = 10;
  std::uint64_t testbed_seed = 1;
  std::int32_t testbed_size = 501;
  std::string city_maps = "../shared/maps/movingai/street";
  bool map_ref = false;
  PlannerOptions planner;
  std::string records;
  std::string format = "text";
  bool quiet = false;
};

struct ReportCommand {
  std::string file;
  std::string format = "text";
};

CLI::App* add_load_command(CLI::App& app, LoadCommand& command);
CLI::App* add_report_command(CLI::App& app, ReportCommand& command);

/// Exit codes as common/context.hpp, from the run's outcome (see verdict in load/load_report.hpp);
/// a stop request ends the run early after the requests in flight (for tests).
int run_load_command(const LoadCommand& command, Context& context, std::stop_token stop = {});
/// text/json: the summary and the exit code the run had; csv/jsonl: the records, exit 0. A
/// damaged file is read up to the damage, said so on stderr, and exits kExitUsage.
int run_report(const ReportCommand& command, Context& context);

}  // namespace rstar::cli
