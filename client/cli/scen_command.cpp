#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <deque>
#include <future>
#include <iomanip>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/run_cli.hpp"
#include "common/input.hpp"
#include "common/planner_options.hpp"
#include "common/report.hpp"
#include "common/robot_options.hpp"
#include "common/service.hpp"
#include "rstar/client/client.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::cli {
namespace {

void check_problem(const core::ScenarioProblem& p, std::size_t index, const core::Grid& grid,
                   const std::string& scen_file) {
  const std::string where = "scenario '" + scen_file + "' problem " + std::to_string(index);
  if (p.map_width != grid.width() || p.map_height != grid.height()) {
    throw InputError(where + " is for a " + std::to_string(p.map_width) + "x" +
                     std::to_string(p.map_height) + " map, the map is " + size_text(grid));
  }
  if (!grid.in_bounds(p.start) || !grid.in_bounds(p.goal)) {
    throw InputError(where + ": start or goal outside the " + size_text(grid) + " grid");
  }
}

/// The DDS path: keeps up to --in-flight requests outstanding and hands back the replies in the
/// order of the problems.
class Remote {
 public:
  Remote(client::Client* service, const core::Grid& grid, const ScenCommand& command)
      : service_(service), command_(command), robot_(make_robot_options(command.robot)) {
    if (service_ != nullptr) grid_ = client::to_occupancy(grid);  // converted once for all
  }

  /// Sends problems up to index `current` + in_flight − 1 that are not sent yet.
  void send_ahead(const std::vector<core::ScenarioProblem>& problems, std::size_t current) {
    const std::size_t end = std::min(problems.size(), current + command_.in_flight);
    for (; sent_ < end; ++sent_) {
      const core::ScenarioProblem& p = problems[sent_];
      const core::Query query = make_query(command_.planner, p.start, p.goal);
      client::Request request = make_request(query, grid_, command_.planner);
      request.robot = robot_;
      futures_.push_back(service_->plan_async(std::move(request),
                                              reply_wait(command_.connection, command_.planner)));
    }
  }

  /// The reply to the oldest outstanding request.
  client::Result next() {
    client::Result r = futures_.front().get();
    futures_.pop_front();
    return r;
  }

 private:
  client::Client* service_;
  const ScenCommand& command_;
  client::GridSource grid_;
  client::RobotOptions robot_;
  std::deque<std::future<client::Result>> futures_;
  std::size_t sent_ = 0;
};

}  // namespace

CLI::App* add_scen_command(CLI::App& app, ScenCommand& command) {
  CLI::App* scen = app.add_subcommand(
      "scen", "Run every problem of a Moving AI scenario file and print one row per problem");
  add_connection_options(*scen, command.connection);
  scen->add_option("--map", command.map, "The scenario's map (Moving AI .map)")
      ->required()
      ->check(CLI::ExistingFile);
  scen->add_option("--scen", command.scen, "Moving AI scenario file (default: MAP.scen)")
      ->check(CLI::ExistingFile);
  add_planner_options(*scen, command.planner);
  add_robot_options(*scen, command.robot, false);
  scen->add_option("--limit,-n", command.limit, "Run only the first N problems; 0 = all")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  scen->add_option("--format,-f", command.format,
                   "Output: csv (a header, then one row per problem) or json (an array)")
      ->check(CLI::IsMember({"csv", "json"}))
      ->capture_default_str();
  scen->add_option("--in-flight", command.in_flight,
                   "Over DDS: requests sent ahead of the one being printed (rows stay in order)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{256}))
      ->capture_default_str()
      ->group("Service");
  scen->footer(
      "Columns: index,status,start_x,start_y,goal_x,goal_y,optimal,length,cost,cells,expansions,\n"
      "time_us,local_searches,avoid_labels,local_expansions,local_peak_cells,ratio,valid,weight,k,"
      "\n"
      "delta,m,radius_cells,message. ratio = length/optimal (ok rows with optimal > 0); valid = "
      "the\n"
      "path passed core::check_path. A summary line goes to stderr.\n"
      "\n"
      "Examples:\n"
      "  rstar-client scen --local --map ../shared/maps/movingai/street/Berlin_0_512.map \\\n"
      "      --limit 100 > berlin_rstar.csv\n"
      "  rstar-client scen --local --map maze.map --scen maze.map.scen -a astar --costs octile\n"
      "\n"
      "Without --local the problems go to the rstar servers over DDS; the rows are the same. A\n"
      "request the service does not plan (busy, no reply, ...) ends the run after the rows so "
      "far.\n"
      "\n"
      "Exit codes: 0 every problem ok, 1 some problem not ok, 2 bad command line or input file,\n"
      "3 no server (or no reply) in time, 4 internal error (an invalid path), 5 the server "
      "refused\n"
      "a request (busy, shutting_down, grid_too_large, ...).");
  return scen;
}

int run_scen(const ScenCommand& command, Context& context) {
  const bool local = command.connection.local;
  if (!local) check_remote_planner_options(command.planner);
  if (command.robot.any() && local) {
    throw InputError(
        "--radius, --inflation, --costmap, --tolerance and --smooth are planned by the server: "
        "leave out --local");
  }
  if (command.robot.radius > 0 || !command.robot.inflation.empty() || command.robot.tolerance > 0) {
    throw InputError(
        "--radius, --inflation and --tolerance are in metres and need a map with a "
        "resolution; a Moving AI map has none (use plan with a ROS map_server .yaml)");
  }
  if (command.robot.costmap) {
    throw InputError(
        "--costmap costs the levels between free and occupied; a Moving AI map has none (use plan "
        "with a scale or raw ROS map_server .yaml)");
  }
  (void)make_robot_options(command.robot);  // fails before the first row
  const std::string scen_file = command.scen.empty() ? command.map + ".scen" : command.scen;
  const core::Grid grid = load_grid(command.map);
  std::vector<core::ScenarioProblem> problems = load_scenario(scen_file);
  if (command.limit > 0 && problems.size() > command.limit) problems.resize(command.limit);
  for (std::size_t i = 0; i < problems.size(); ++i)
    check_problem(problems[i], i, grid, scen_file);
  // Fails before the first row if the options are unusable.
  (void)make_query(command.planner, {}, {});

  std::unique_ptr<client::Client> service;
  if (!local) {
    service = connect(command.connection, context.err);
    if (!service) return kExitUnavailable;
  }
  Remote remote{service.get(), grid, command};

  const bool json = command.format == "json";
  if (json) {
    context.out << "[";
  } else {
    write_scen_csv_header(context.out);
  }

  core::Engine engine;
  std::size_t ok = 0;
  std::size_t invalid = 0;
  std::size_t ratio_count = 0;
  double ratio_sum = 0;
  double time_sum = 0;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const core::ScenarioProblem& problem = problems[i];
    const core::Query query = make_query(command.planner, problem.start, problem.goal);
    core::PlanResult result;
    if (local) {
      result = engine.plan(grid, query, make_budget(command.planner));
    } else {
      remote.send_ahead(problems, i);
      client::Result reply = remote.next();
      if (!reply.ok() && !client::to_core(reply.status)) {
        if (json) context.out << (i == 0 ? "]\n" : "\n]\n");
        context.out.flush();
        context.err << "error: problem " << i << ": " << failure_text(reply) << '\n';
        return exit_code_for(reply.status);
      }
      result = std::move(*to_plan_result(std::move(reply)));
    }
    std::string path_problem;
    if (result.status == core::Status::ok) {
      ++ok;
      path_problem =
          core::check_path(grid, result.path, problem.start, problem.goal, query.diagonal);
      if (!path_problem.empty()) {
        ++invalid;
        context.log.error("problem {}: invalid path: {}", i, path_problem);
      }
      if (problem.optimal_length > 0) {
        ratio_sum += result.telemetry.length / problem.optimal_length;
        ++ratio_count;
      }
    }
    time_sum += static_cast<double>(result.telemetry.time_us);
    context.log.debug("problem {}: {} length {} in {} us", i, core::to_string(result.status),
                      result.telemetry.length, result.telemetry.time_us);

    const ScenRow row{i, problem, Answer{query, result, path_problem}};
    if (json) {
      context.out << (i == 0 ? "\n  " : ",\n  ");
      write_scen_json_row(context.out, row);
    } else {
      write_scen_csv_row(context.out, row);
    }
  }
  if (json) context.out << (problems.empty() ? "]\n" : "\n]\n");
  context.out.flush();

  std::ostringstream summary;
  summary << std::fixed << "scen: " << problems.size() << " problems, " << ok << " ok";
  if (invalid > 0) summary << ", " << invalid << " INVALID paths";
  summary << std::setprecision(1) << ", mean time "
          << (problems.empty() ? 0.0 : time_sum / static_cast<double>(problems.size())) << " µs";
  if (ratio_count > 0) {
    summary << std::setprecision(4) << ", mean length/optimal "
            << ratio_sum / static_cast<double>(ratio_count);
  }
  summary << " (" << command.planner.algorithm;
  if (command.planner.algorithm == "rstar") summary << " " << command.planner.variant;
  summary << ", costs " << command.planner.costs << ", seed " << command.planner.seed << ")";
  context.err << summary.str() << '\n';

  if (invalid > 0) return kExitInternal;
  return ok == problems.size() ? kExitOk : kExitNotOk;
}

}  // namespace rstar::cli
