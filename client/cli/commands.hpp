#pragma once
// The rstar-client commands. Each one adds its subcommand to the CLI11 app (binding the options to
// a struct) and runs from that struct once the command line has been parsed.

#include <cstdint>
#include <ostream>
#include <stdexcept>
#include <string>

#include "cli/planner_options.hpp"

namespace CLI {
class App;
}
namespace spdlog {
class logger;
}

namespace rstar::cli {

/// Thrown by a command for a mistake in the command line or an input file; run_cli prints it and
/// returns kExitUsage.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a command writes: results to `out`, errors and summaries to `err`, diagnostics to `log`.
struct Context {
  std::ostream& out;
  std::ostream& err;
  spdlog::logger& log;
};

/// How to reach a planner. Only --local exists in this build; the DDS options join it here.
struct ConnectionOptions {
  bool local = false;
};

struct PlanCommand {
  ConnectionOptions connection;
  std::string map;
  std::string start;
  std::string goal;
  PlannerOptions planner;
  std::string format = "text";
  std::string png;
};

struct ScenCommand {
  ConnectionOptions connection;
  std::string map;
  std::string scen;  ///< empty: map + ".scen"
  PlannerOptions planner;
  std::size_t limit = 0;
  std::string format = "csv";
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

/// Each returns an exit code (see run_cli.hpp) and throws InputError for bad input.
int run_plan(const PlanCommand& command, Context& context);
int run_scen(const ScenCommand& command, Context& context);
int run_generate(const GenerateCommand& command, Context& context);

/// Adds --local (plan in this process) to a planning command.
void add_connection_options(CLI::App& app, ConnectionOptions& options);
/// Returns kExitOk when the options name a planner this build has, else prints why to `err` and
/// returns kExitUnavailable.
int check_connection(const ConnectionOptions& options, std::ostream& err);

}  // namespace rstar::cli
