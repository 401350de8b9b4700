#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "cli/plan_picture.hpp"
#include "cli/run_cli.hpp"
#include "common/input.hpp"
#include "common/picture.hpp"
#include "common/planner_options.hpp"
#include "common/report.hpp"
#include "common/robot_options.hpp"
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

/// The reply to one request, logged.
client::Result ask(client::Client& service, client::Request request, const PlanCommand& command,
                   Context& context) {
  client::Result reply =
      service.plan(std::move(request), reply_wait(command.connection, command.planner));
  context.log.debug(
      "plan over DDS: {} from '{}', latency {} us, transit {} us, queue wait {} us, smoothing {} "
      "us",
      client::to_string(reply.status), reply.server_id, reply.latency.count(),
      reply.transit.count(), reply.queue_wait.count(), reply.smoothing.count());
  return reply;
}

/// The reply's plan into `result`; when the service did not plan, says why on err and returns the
/// exit code.
std::optional<int> take_plan(client::Result&& reply, Context& context, core::PlanResult& result) {
  const client::Status status = reply.status;
  const std::string failure = failure_text(reply);
  std::optional<core::PlanResult> planned = to_plan_result(std::move(reply));
  if (!planned) {
    context.err << "error: " << failure << '\n';
    return exit_code_for(status);
  }
  result = std::move(*planned);
  return std::nullopt;
}

}  // namespace

CLI::App* add_plan_command(CLI::App& app, PlanCommand& command) {
  CLI::App* plan = app.add_subcommand("plan", "Plan one path on a grid map and print the result");
  add_connection_options(*plan, command.connection);
  plan->add_option("--map", command.map, "Grid map: a Moving AI .map or a ROS map_server .yaml")
      ->required()
      ->check(CLI::ExistingFile);
  plan->add_option("--start", command.start,
                   "Start cell X,Y (column, row; 0,0 is top left); required unless --start-pose")
      ->type_name("X,Y")
      ->check(check_cell_text);
  plan->add_option("--goal", command.goal, "Goal cell X,Y; required unless --goal-pose")
      ->type_name("X,Y")
      ->check(check_cell_text);
  add_planner_options(*plan, command.planner);
  add_robot_options(*plan, command.robot, true);
  plan->add_option("--format,-f", command.format, "Output: text (readable) or json")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  plan->add_option("--png", command.png,
                   "Also draw the grid, the path (blue), start (green), goal (red) and R*'s "
                   "states (orange) to this PNG file; with robot options also the footprint band "
                   "(purple), the inflation cost (shaded towards it), the path before --smooth "
                   "(teal, planned again without it) and rings on the cells asked for where the "
                   "server planned between others");
  plan->footer(
      "Examples:\n"
      "  rstar-client plan --local --map ../shared/maps/movingai/street/Berlin_0_512.map \\\n"
      "      --start 10,10 --goal 500,490\n"
      "  rstar-client plan --local --map map.yaml --start 20,30 --goal 400,200 -a astar -f json\n"
      "  rstar-client plan --local --map small.map --start 0,0 --goal 9,9 --png plan.png\n"
      "  rstar-client plan --domain 7 --map small.map --start 0,0 --goal 9,9   # over DDS\n"
      "  rstar-client plan --domain 7 --map map.yaml --start-pose 1.5,2.0 --goal-pose 8.2,3.1,1.57 "
      "\\\n"
      "      --tolerance 0.3 --smooth   # poses in the YAML's map frame, metres\n"
      "\n"
      "Without --local the request goes to the rstar servers over DDS (see 'Service'); the\n"
      "output is the same. Over DDS, --timeout-ms 0 means the server's default timeout.\n"
      "The Robot options are planned by the server (not with --local). With them a ROS map is\n"
      "sent with its resolution and origin, rows flipped into nav_msgs/OccupancyGrid order\n"
      "(cells printed stay in the image's order, row 0 at the top).\n"
      "\n"
      "Exit codes: 0 status ok, 1 another planning status (no_path, start_invalid, timeout, ...),\n"
      "2 bad command line or input file, 3 no server (or no reply) in time, 4 internal error,\n"
      "5 the server refused the request (busy, shutting_down, grid_too_large, ...).");
  return plan;
}

int run_plan(const PlanCommand& command, Context& context) {
  const bool local = command.connection.local;
  if (!local) check_remote_planner_options(command.planner);
  const bool robot = command.robot.any();
  const client::RobotOptions robot_options = make_robot_options(command.robot);
  if (robot && local) {
    throw InputError(
        "--start-pose, --goal-pose, --radius, --inflation, --costmap, --tolerance and --smooth "
        "are planned by the server: leave out --local");
  }
  if (!command.robot.poses() && (command.start.empty() || command.goal.empty())) {
    throw InputError("--start and --goal are required (or --start-pose and --goal-pose)");
  }
  if (command.robot.poses() && (!command.start.empty() || !command.goal.empty())) {
    throw InputError("give cells (--start, --goal) or poses (--start-pose, --goal-pose), not both");
  }
  const core::Grid grid = load_grid(command.map);
  context.log.debug("map {}: {}x{}, {} blocked", command.map, grid.width(), grid.height(),
                    grid.blocked_count());
  const std::optional<core::RosMapMetadata> ros = robot ? ros_metadata(command.map) : std::nullopt;
  const bool metric = command.robot.poses() || robot_options.robot_radius > 0 ||
                      robot_options.inflation_radius > 0 || robot_options.goal_tolerance > 0;
  if (metric && !ros) {
    throw InputError(
        "--start-pose, --goal-pose, --radius, --inflation and --tolerance need a map "
        "with a resolution and origin: a ROS map_server .yaml (" +
        command.map + " has none)");
  }
  core::Cell start;
  core::Cell goal;
  if (!command.robot.poses()) {
    start = cell_in_grid(command.start, grid, "--start");
    goal = cell_in_grid(command.goal, grid, "--goal");
  }

  core::Query query = make_query(command.planner, start, goal);
  query.record_states = local && !command.png.empty();  // the service does not send the states
  core::PlanResult result;
  RobotSummary summary;
  std::optional<RobotLayers> layers;  // what a robot's picture adds
  if (local) {
    core::Engine engine;
    result = engine.plan(grid, query, make_budget(command.planner));
  } else {
    const std::unique_ptr<client::Client> service = connect(command.connection, context.err);
    if (!service) return kExitUnavailable;
    // With robot options a ROS map travels in OccupancyGrid row order with its placement
    // (robot_options.hpp); `ros` is set only then.
    client::Request request =
        ros ? make_request(query, ros_grid_for_wire(grid, *ros), command.planner)
            : make_request(query, grid, command.planner);
    if (ros) {
      request.query.start = flip_row(query.start, grid.height());
      request.query.goal = flip_row(query.goal, grid.height());
    }
    request.robot = robot_options;
    // Kept for the picture of a robot's plan, which asks again without smoothing.
    const std::optional<client::Request> sent =
        robot && !command.png.empty() ? std::optional(request) : std::nullopt;
    client::Result reply = ask(*service, std::move(request), command, context);
    if (robot) {
      summary.start_used = ros ? flip_row(reply.start_used, grid.height()) : reply.start_used;
      summary.goal_used = ros ? flip_row(reply.goal_used, grid.height()) : reply.goal_used;
      summary.planned_length = reply.planned_length;
      summary.smoothing_us = reply.smoothing.count();
      summary.note = reply.note;
      summary.smoothed = robot_options.smooth;
      summary.poses = std::move(reply.poses);
    }
    if (const std::optional<int> code = take_plan(std::move(reply), context, result)) return *code;
    if (sent) {
      std::vector<core::Cell> unsmoothed;
      if (robot_options.smooth && result.status == core::Status::ok) {
        client::Request again = *sent;
        again.robot.smooth = false;
        client::Result plain = ask(*service, std::move(again), command, context);
        if (plain.status == client::Status::ok) {
          unsmoothed = std::move(plain.path);
        } else {
          context.log.warn("--png: planning again without --smooth: {}", failure_text(plain));
        }
      }
      RobotPicture picture = robot_picture(*sent, result.path, unsmoothed, ros.has_value());
      if (!picture.raw_path_problem.empty()) {
        context.log.warn("--png: the plan before smoothing is not drawn: {}",
                         picture.raw_path_problem);
      }
      layers = std::move(picture.layers);
    }
    if (robot) {
      if (ros) {
        for (core::Cell& c : result.path)
          c = flip_row(c, grid.height());
      }
      // What the path is checked against and printed with: the cells the server planned between.
      // (The path starts at the requested start: a start led out of the footprint band keeps its
      // exit in front of the plan.)
      start = result.path.empty() ? summary.start_used : result.path.front();
      goal = summary.goal_used;
      if (command.robot.poses()) {
        query.start = start;
        query.goal = goal;
      }
    }
  }
  const std::string path_problem =
      result.status == core::Status::ok
          ? core::check_path(grid, result.path, start, goal, query.diagonal)
          : std::string();
  context.log.debug("plan: {} in {} us", core::to_string(result.status), result.telemetry.time_us);

  const Answer answer{query, result, path_problem, robot ? &summary : nullptr};
  if (command.format == "json") {
    write_plan_json(context.out, answer);
  } else {
    write_plan_text(context.out, answer);
  }

  if (!command.png.empty()) {
    try {
      // A robot's start is marked where the server planned from (the path may begin with the
      // start's way out of the footprint band, from the cell asked for: layers' ring).
      const core::Cell start_drawn = layers ? summary.start_used : start;
      draw_plan(grid, start_drawn, goal, result, layers ? &*layers : nullptr)
          .write_png(command.png);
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
