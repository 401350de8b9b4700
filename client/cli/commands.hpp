#pragma once
// The rstar-client commands. Each one adds its subcommand to the CLI11 app (binding the options to
// a struct) and runs from that struct once the command line has been parsed.

#include <cstddef>
#include <cstdint>
#include <string>

#include "common/connection_options.hpp"
#include "common/context.hpp"
#include "common/planner_options.hpp"
#include "common/robot_options.hpp"

namespace CLI {
class App;
}

namespace rstar::cli {

struct PlanCommand {
  ConnectionOptions connection;
  std::string map;
  std::string start;
  std::string goal;
  PlannerOptions planner;
  RobotCliOptions robot;
  std::string format = "text";
  std::string png;
};

struct ScenCommand {
  ConnectionOptions connection;
  std::string map;
  std::string scen;  ///< empty: map + ".scen"
  PlannerOptions planner;
  RobotCliOptions robot;  ///< no poses: a scenario's problems are cells
  std::size_t limit = 0;
  std::string format = "csv";
  std::size_t in_flight = 1;  ///< over DDS: requests sent ahead of the row being printed
};

/// `status`: the live servers and their figures.
struct StatusCommand {
  ConnectionOptions connection;
  std::string format = "text";
  std::int64_t wait_ms = 2000;
  /// Print the statuses as first received (a server publishes one per status period, so they
  /// can be that old) instead of waiting, within wait_ms, for each server's next one.
  bool cached = false;
};

struct GenerateCommand {
  bool local = false;  ///< accepted for symmetry; generate always runs in-process
  std::string type;
  std::uint64_t seed = 1;
  std::string out;
  std::string maps = "../shared/maps/movingai/street";
};

CLI::App* add_plan_command(CLI::App& app, PlanCommand& command);
CLI::App* add_scen_command(CLI::App& app, ScenCommand& command);
CLI::App* add_generate_command(CLI::App& app, GenerateCommand& command);
CLI::App* add_status_command(CLI::App& app, StatusCommand& command);

/// Each returns an exit code (see common/context.hpp) and throws InputError for bad input.
int run_plan(const PlanCommand& command, Context& context);
int run_scen(const ScenCommand& command, Context& context);
int run_generate(const GenerateCommand& command, Context& context);
int run_status(const StatusCommand& command, Context& context);

}  // namespace rstar::cli
