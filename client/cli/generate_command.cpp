#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <system_error>

#include "cli/commands.hpp"
#include "cli/run_cli.hpp"
#include "common/input.hpp"
#include "common/report.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"

namespace rstar::cli {

CLI::App* add_generate_command(CLI::App& app, GenerateCommand& command) {
  CLI::App* generate = app.add_subcommand(
      "generate",
      "Write one of the seed paper's 501x501 testbed grids as a Moving AI .map, with its task "
      "as FILE.map.scen");
  generate->add_flag("--local", command.local, "Accepted for symmetry; generate always runs here");
  generate
      ->add_option("--type,-t", command.type,
                   "Obstacles: rect (random rectangles), tetris (tetrominoes), city (a Moving AI "
                   "street map, resampled)")
      ->required()
      ->check(CLI::IsMember({"rect", "tetris", "city"}));
  generate->add_option("--seed,-s", command.seed, "Seed; the same seed gives the same grid")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  generate
      ->add_option("--out,-o", command.out,
                   "Map file to write; the scenario goes to the same name plus .scen")
      ->required();
  generate
      ->add_option("--maps", command.maps,
                   "Folder of Moving AI street maps (*.map) for --type city")
      ->capture_default_str();
  generate->footer(
      "The scenario holds one problem (bucket 0): start on the left edge, goal on the right, and\n"
      "the optimal length by A* with octile costs and no corner cutting (the Moving AI rule).\n"
      "\n"
      "Examples:\n"
      "  rstar-client generate --type rect --seed 7 --out testbed/rect_7.map\n"
      "  rstar-client generate --type city --seed 1 --out city_1.map \\\n"
      "      --maps ../shared/maps/movingai/street\n"
      "\n"
      "Exit codes: 0 written, 1 A* found no path on the grid, 2 bad command line, unreadable\n"
      "--maps or unwritable output, 4 internal error.");
  return generate;
}

int run_generate(const GenerateCommand& command, Context& context) {
  core::TestbedOptions options;
  options.city_maps = command.maps;
  const core::TestbedType type = core::parse_testbed_type(command.type);
  core::TestbedTask task;
  try {
    task = core::generate_testbed(type, command.seed, options);
  } catch (const std::runtime_error& e) {
    throw InputError("cannot generate a " + command.type + " testbed: " + e.what());
  }
  context.log.debug("generated {} seed {}: {} blocked", command.type, command.seed,
                    task.grid.blocked_count());

  core::Query query;
  query.start = task.start;
  query.goal = task.goal;
  query.algorithm = core::Algorithm::astar;
  query.costs = core::CostModel::octile();
  query.diagonal = core::DiagonalRule::no_corner_cutting;
  core::Engine engine;
  const core::PlanResult result = engine.plan(task.grid, query);
  if (result.status != core::Status::ok) {
    context.err << "error: A* found no path on the generated grid: "
                << core::to_string(result.status) << ": " << result.message << '\n';
    return kExitNotOk;
  }

  const std::filesystem::path map_file = command.out;
  const std::filesystem::path scen_file = command.out + ".scen";
  core::ScenarioProblem problem;
  problem.bucket = 0;
  problem.map = map_file.filename().string();
  problem.map_width = task.grid.width();
  problem.map_height = task.grid.height();
  problem.start = task.start;
  problem.goal = task.goal;
  problem.optimal_length = core::path_length(result.path);
  try {
    if (map_file.has_parent_path()) std::filesystem::create_directories(map_file.parent_path());
    core::write_movingai_map(task.grid, map_file);
    core::write_movingai_scen({problem}, scen_file);
  } catch (const std::exception& e) {
    throw InputError("cannot write '" + map_file.string() + "': " + e.what());
  }

  context.out << "wrote " << map_file.string() << " (" << command.type << " seed " << command.seed
              << ", " << size_text(task.grid) << ", " << std::fixed << std::setprecision(1)
              << 100.0 * task.grid.blocked_fraction() << " % blocked) and " << scen_file.string()
              << " (start " << task.start.x << "," << task.start.y << ", goal " << task.goal.x
              << "," << task.goal.y << ", optimal " << format_number(problem.optimal_length)
              << ")\n";
  return kExitOk;
}

}  // namespace rstar::cli
