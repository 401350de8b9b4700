#pragma once
// The rstar-client commands. Each one adds its subcommand to the CLI11 app (binding the options to
// a struct) and runs from that struct once the command line has been parsed.

#include <cstdint>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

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

/// How to reach a planner: in this process (--local), or the rstar servers on a DDS domain.
struct ConnectionOptions {
  bool local = false;
  /// --domain, else RSTAR_DOMAIN, else CYCLONEDDS_URI's domain (as rstar-server resolves it).
  std::optional<std::uint32_t> domain;
  /// --partition (repeatable), else RSTAR_PARTITIONS (comma-separated); empty = the default.
  std::vector<std::string> partitions;
  /// --security DIR, else RSTAR_SECURITY_DIR: DDS Security's documents; empty = no security.
  std::string security;
  /// How long to wait for a server to match before giving up (exit kExitUnavailable).
  std::int64_t server_wait_ms = 5000;
  /// How long to wait for each reply; 0 = the planner's --timeout-ms + 10 s (70 s without one).
  std::int64_t reply_wait_ms = 0;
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

/// Each returns an exit code (see run_cli.hpp) and throws InputError for bad input.
int run_plan(const PlanCommand& command, Context& context);
int run_scen(const ScenCommand& command, Context& context);
int run_generate(const GenerateCommand& command, Context& context);
int run_status(const StatusCommand& command, Context& context);

/// Adds --domain, --partition and --server-wait-ms under an option group "Service", and with
/// `planning` also --local and --reply-wait-ms.
void add_connection_options(CLI::App& app, ConnectionOptions& options, bool planning = true);

}  // namespace rstar::cli
