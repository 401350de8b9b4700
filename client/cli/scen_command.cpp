#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iomanip>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/input.hpp"
#include "cli/planner_options.hpp"
#include "cli/report.hpp"
#include "cli/run_cli.hpp"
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
  scen->add_option("--limit,-n", command.limit, "Run only the first N problems; 0 = all")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  scen->add_option("--format,-f", command.format,
                   "Output: csv (a header, then one row per problem) or json (an array)")
      ->check(CLI::IsMember({"csv", "json"}))
      ->capture_default_str();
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
      "Exit codes: 0 every problem ok, 1 some problem not ok, 2 bad command line or input file,\n"
      "3 mode not available (use --local), 4 internal error (an invalid path).");
  return scen;
}

int run_scen(const ScenCommand& command, Context& context) {
  if (const int code = check_connection(command.connection, context.err); code != kExitOk) {
    return code;
  }
  const std::string scen_file = command.scen.empty() ? command.map + ".scen" : command.scen;
  const core::Grid grid = load_grid(command.map);
  std::vector<core::ScenarioProblem> problems = load_scenario(scen_file);
  if (command.limit > 0 && problems.size() > command.limit) problems.resize(command.limit);
  for (std::size_t i = 0; i < problems.size(); ++i)
    check_problem(problems[i], i, grid, scen_file);
  // Fails before the first row if the options are unusable.
  (void)make_query(command.planner, {}, {});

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
    const core::PlanResult result = engine.plan(grid, query, make_budget(command.planner));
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
