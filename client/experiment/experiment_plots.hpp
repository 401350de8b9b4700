#pragma once
// The experiment's pictures: plots as in the paper's Fig. 2 (cells, time and length against each
// parameter, one line per grid type plus the average, A* as a reference line), drawn by gnuplot
// from a generated script as PNG and SVG, and one picture per grid type with A*'s and R*'s paths.

#include <filesystem>
#include <string>
#include <vector>

#include "experiment/experiment_plan.hpp"
#include "experiment/experiment_report.hpp"

namespace rstar::cli {

/// Writes `dir`/data/*.dat and `dir`/plots.gp, which draws `dir`/NAME.png and NAME.svg for every
/// name in plot_names(plan). Returns the script's path. Throws std::runtime_error when a file
/// cannot be written.
std::filesystem::path write_plot_script(const std::filesystem::path& dir,
                                        const ExperimentPlan& plan, const Aggregates& aggregates);

/// Runs `gnuplot script` (found on PATH) with its output in `log`. Empty on success, else what
/// went wrong, saying how to install gnuplot when it is missing.
std::string run_gnuplot(const std::filesystem::path& script, const std::filesystem::path& log);

/// Draws `dir`/TYPE.png for each grid type of the plan: its first grid, with A*'s path and R*'s
/// at the bindings (seed 1) for each variant. Plans these runs itself (they are not recorded).
void draw_path_pictures(const std::filesystem::path& dir, const ExperimentPlan& plan,
                        const std::filesystem::path& city_maps);

}  // namespace rstar::cli
