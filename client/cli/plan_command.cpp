#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "cli/run_cli.hpp"
#include "common/input.hpp"
#include "common/picture.hpp"
#include "common/planner_options.hpp"
#include "common/report.hpp"
#include "common/service.hpp"
#include "rstar/client/client.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::cli {
namespace {

std::string check_cell_text(const std::string& text) {
  try {
    (void)parse_cell(text);
    return {};
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

}  // namespace

CLI::App* add_plan_command(CLI::App& app, PlanCommand& command) {
  CLI::App* plan = app.add_subcommand("plan", "Plan one path on a grid map and print the result");
  add_connection_options(*plan, command.connection);
  plan->add_option("--map", command.map, "Grid map: a Moving AI .map or a ROS map_server .yaml")
      ->required()
      ->check(CLI::ExistingFile);
  plan->add_option("--start", command.start, "Start cell X,Y (column, row; 0,0 is top left)")
      ->required()
      ->type_name("X,Y")
      ->check(check_cell_text);
  plan->add_option("--goal", command.goal, "Goal cell X,Y")
      ->required()
      ->type_name("X,Y")
      ->check(check_cell_text);
  add_planner_options(*plan, command.planner);
  plan->add_option("--format,-f", command.format, "Output: text (readable) or json")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  plan->add_option("--png", command.png,
                   "Also draw the grid, the path, start (green), goal (red) and R*'s states "
                   "(orange) to this PNG file");
  plan->footer(
      "Examples:\n"
      "  rstar-client plan --local --map ../shared/maps/movingai/street/Berlin_0_512.map \\\n"
      "      --start 10,10 --goal 500,490\n"
      "  rstar-client plan --local --map map.yaml --start 20,30 --goal 400,200 -a astar -f json\n"
      "  rstar-client plan --local --map small.map --start 0,0 --goal 9,9 --png plan.png\n"
      "  rstar-client plan --domain 7 --map small.map --start 0,0 --goal 9,9   # over DDS\n"
      "\n"
      "Without --local the request goes to the rstar servers over DDS (see 'Service'); the\n"
      "output is the same. Over DDS, --timeout-ms 0 means the server's default timeout.\n"
      "\n"
      "Exit codes: 0 status ok, 1 another planning status (no_path, start_invalid, timeout, ...),\n"
      "2 bad command line or input file, 3 no server (or no reply) in time, 4 internal error,\n"
      "5 the server refused the request (busy, shutting_down, grid_too_large, ...).");
  return plan;
}

int run_plan(const PlanCommand& command, Context& context) {
  const bool local = command.connection.local;
  if (!local) check_remote_planner_options(command.planner);
  const core::Grid grid = load_grid(command.map);
  context.log.debug("map {}: {}x{}, {} blocked", command.map, grid.width(), grid.height(),
                    grid.blocked_count());
  const core::Cell start = cell_in_grid(command.start, grid, "--start");
  const core::Cell goal = cell_in_grid(command.goal, grid, "--goal");

  core::Query query = make_query(command.planner, start, goal);
  query.record_states = local && !command.png.empty();  // the service does not send the states
  core::PlanResult result;
  if (local) {
    core::Engine engine;
    result = engine.plan(grid, query, make_budget(command.planner));
  } else {
    const std::unique_ptr<client::Client> service = connect(command.connection, context.err);
    if (!service) return kExitUnavailable;
    client::Result reply = service->plan(make_request(query, grid, command.planner),
                                         reply_wait(command.connection, command.planner));
    context.log.debug("plan over DDS: {} from '{}', latency {} us, transit {} us, queue wait {} us",
                      client::to_string(reply.status), reply.server_id, reply.latency.count(),
                      reply.transit.count(), reply.queue_wait.count());
    const client::Status status = reply.status;
    const std::string failure = failure_text(reply);
    std::optional<core::PlanResult> planned = to_plan_result(std::move(reply));
    if (!planned) {
      context.err << "error: " << failure << '\n';
      return exit_code_for(status);
    }
    result = std::move(*planned);
  }
  const std::string path_problem =
      result.status == core::Status::ok
          ? core::check_path(grid, result.path, start, goal, query.diagonal)
          : std::string();
  context.log.debug("plan: {} in {} us", core::to_string(result.status), result.telemetry.time_us);

  const Answer answer{query, result, path_problem};
  if (command.format == "json") {
    write_plan_json(context.out, answer);
  } else {
    write_plan_text(context.out, answer);
  }

  if (!command.png.empty()) {
    try {
      draw_plan(grid, start, goal, result).write_png(command.png);
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    context.log.info("wrote {}", command.png);
  }

  if (!path_problem.empty()) {
    context.err << "internal error: the planner returned an invalid path: " << path_problem << '\n';
    return kExitInternal;
  }
  return result.status == core::Status::ok ? kExitOk : kExitNotOk;
}

}  // namespace rstar::cli
