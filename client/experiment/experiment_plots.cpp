#include "experiment/experiment_plots.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/picture.hpp"
#include "common/report.hpp"
#include "experiment/experiment_run.hpp"

extern char** environ;

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;

constexpr Rgb kAStarColour{200, 0, 200};
constexpr Rgb kPaperColour{20, 90, 235};
constexpr Rgb kTailSafeColour{255, 140, 0};
constexpr Rgb kStartColour{0, 175, 60};
constexpr Rgb kGoalColour{220, 20, 30};
constexpr Rgb kOutlineColour{0, 0, 0};

/// A gnuplot single-quoted string: '' stands for one quote.
std::string gp_quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

std::vector<core::RStarVariant> plan_variants(const ExperimentPlan& plan) {
  std::vector<core::RStarVariant> out;
  for (const core::RStarVariant v : {core::RStarVariant::paper, core::RStarVariant::tail_safe}) {
    if (std::find(plan.design.variants.begin(), plan.design.variants.end(), v) !=
        plan.design.variants.end()) {
      out.push_back(v);
    }
  }
  return out;
}

/// Column of a metric (0 cells, 1 time, 2 length) for type position t (types.size() = all).
int column(std::size_t t, int metric) {
  return 2 + 3 * static_cast<int>(t) + metric;
}

void write_data(const fs::path& file, const ExperimentPlan& plan, const Aggregates& a, SeriesId s,
                core::RStarVariant v) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
  const auto& types = plan.design.types;
  out << "# " << series_info(s).title << ", R* " << core::to_string(v)
      << ": value, then cells, time_ms, length per type (";
  for (const core::TestbedType t : types)
    out << core::to_string(t) << ' ';
  out << "all)" << (s == SeriesId::dist ? ", then A*'s (all types)" : "")
      << "; means over runs that found a path; NaN where none did\n";
  out << std::setprecision(10);
  for (const double value : series_info(s).values) {
    out << format_number(value);
    for (std::size_t t = 0; t <= types.size(); ++t) {
      const std::optional<core::TestbedType> type =
          t < types.size() ? std::optional(types[t]) : std::nullopt;
      const GroupMetrics* g = a.find({s, value, v, type});
      if (g == nullptr || g->ok == 0) {
        out << " NaN NaN NaN";
      } else {
        out << ' ' << g->cells_stat.mean << ' ' << g->time_stat.mean << ' ' << g->length_stat.mean;
      }
    }
    if (s == SeriesId::dist) {
      // Each distance has its own grids, so A* is a line here, not a constant.
      const GroupMetrics* g = a.find({s, value, std::nullopt, std::nullopt});
      if (g == nullptr || g->ok == 0) {
        out << " NaN NaN NaN";
      } else {
        out << ' ' << g->cells_stat.mean << ' ' << g->time_stat.mean << ' ' << g->length_stat.mean;
      }
    }
    out << '\n';
  }
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
}

/// A*'s figures: constants, or (data_column > 0) columns of the data file from data_column on.
struct Reference {
  double cells = 0;
  double time_ms = 0;
  double length = 0;
  int data_column = 0;
};

Reference astar_reference(const Aggregates& a) {
  const GroupMetrics* g = a.find({SeriesId::reference, 1, std::nullopt, std::nullopt});
  if (g == nullptr || g->ok == 0) return {};
  return {g->cells_stat.mean, g->time_stat.mean, g->length_stat.mean};
}

const char* kMetricLabel[] = {"cells", "time (ms)", "length (cells)"};

/// The commands of one three-panel figure (without terminal and output).
std::string figure_commands(const ExperimentPlan& plan, const std::string& title,
                            const std::string& parameter, bool log_x,
                            const std::vector<std::pair<std::string, std::string>>& lines_by_file,
                            const Reference& ref, bool per_type) {
  std::ostringstream g;
  g << "set multiplot layout 1,3 title " << gp_quote(title) << " noenhanced\n";
  g << (log_x ? "set logscale x\n" : "unset logscale x\n");
  g << "set xlabel " << gp_quote(parameter) << '\n';
  g << "set key top left noenhanced\nset grid\n";
  const double ref_values[] = {ref.cells, ref.time_ms, ref.length};
  for (int metric = 0; metric < 3; ++metric) {
    g << "set ylabel " << gp_quote(kMetricLabel[metric]) << '\n';
    g << (metric < 2 ? "set logscale y\n" : "unset logscale y\n");
    g << "plot ";
    bool first = true;
    for (const auto& [label, file] : lines_by_file) {
      const auto& types = plan.design.types;
      if (per_type) {
        for (std::size_t t = 0; t < types.size(); ++t) {
          g << (first ? "" : ", ") << gp_quote(file) << " using 1:" << column(t, metric)
            << " with linespoints lw 1.5 pt 7 ps 0.6 title "
            << gp_quote(std::string(core::to_string(types[t])));
          first = false;
        }
      }
      g << (first ? "" : ", ") << gp_quote(file) << " using 1:" << column(types.size(), metric)
        << " with linespoints lw 3 pt 5 ps 0.8 " << (per_type ? "lc rgb 'black' " : "") << "title "
        << gp_quote(label);
      first = false;
    }
    if (ref.data_column > 0 && !lines_by_file.empty()) {
      g << ", " << gp_quote(lines_by_file.front().second) << " using 1:" << ref.data_column + metric
        << " with linespoints dt 2 lw 2 pt 6 lc rgb '#c000c0' title 'A*'";
    } else if (ref_values[metric] > 0) {
      g << ", " << ref_values[metric] << " with lines dt 2 lw 2 lc rgb '#c000c0' title 'A*'";
    }
    g << '\n';
  }
  g << "unset multiplot\n";
  return g.str();
}

void put_figure(std::ostream& script, const std::string& name, const std::string& commands) {
  script << "# ---- " << name << '\n';
  script << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
            "  set terminal pngcairo size 1500,460 font 'Sans,10' noenhanced\n"
            "} else {\n"
            "  set terminal png size 1500,460 noenhanced\n"
            "}\n";
  script << "set output " << gp_quote(name + ".png") << '\n' << commands;
  script << "set terminal svg size 1500,460 font 'Sans,10' noenhanced\n";
  script << "set output " << gp_quote(name + ".svg") << '\n' << commands;
  script << "set output\n";
}

/// The start and goal discs, drawn over the paths.
void draw_markers(Canvas& canvas, const PictureLayout& layout, core::Cell start, core::Cell goal) {
  for (const auto& [cell, colour] :
       {std::pair{start, kStartColour}, std::pair{goal, kGoalColour}}) {
    const double x = layout.margin + (cell.x + 0.5) * layout.scale;
    const double y = layout.margin + (cell.y + 0.5) * layout.scale;
    canvas.fill_disk(x, y, layout.marker_radius + 1.5, kOutlineColour);
    canvas.fill_disk(x, y, layout.marker_radius, colour);
  }
}

void draw_path(Canvas& canvas, const PictureLayout& layout, const std::vector<core::Cell>& path,
               double radius, Rgb colour) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double s = layout.scale;
    const double o = layout.margin;
    canvas.stroke(o + (path[i].x + 0.5) * s, o + (path[i].y + 0.5) * s,
                  o + (path[i + 1].x + 0.5) * s, o + (path[i + 1].y + 0.5) * s, radius, colour);
  }
}

}  // namespace

fs::path write_plot_script(const fs::path& dir, const ExperimentPlan& plan,
                           const Aggregates& aggregates) {
  const fs::path data = dir / "data";
  fs::create_directories(data);
  const fs::path script_file = dir / "plots.gp";
  std::ofstream script(script_file);
  if (!script) throw std::runtime_error("cannot write '" + script_file.string() + "'");
  script << "# Generated by rstar-client experiment: the paper's Fig. 2 for each series.\n"
            "# Run from this folder: gnuplot plots.gp\n"
            "set encoding utf8\n";
  const Reference ref = astar_reference(aggregates);
  const std::vector<core::RStarVariant> variants = plan_variants(plan);
  for (const SeriesId s : plan.design.r_star_series()) {
    const SeriesInfo& info = series_info(s);
    const bool log_x = s != SeriesId::w;
    std::vector<std::pair<std::string, std::string>> averages;
    for (const core::RStarVariant v : variants) {
      const std::string name = std::string(info.name) + "_" + std::string(core::to_string(v));
      const fs::path file = data / (name + ".dat");
      write_data(file, plan, aggregates, s, v);
      const std::string title =
          std::string(info.title) + " - R* " + std::string(core::to_string(v));
      Reference series_ref = ref;
      if (s == SeriesId::dist) {
        series_ref = {};
        series_ref.data_column = column(plan.design.types.size() + 1, 0);
      }
      put_figure(script, name,
                 figure_commands(plan, title, std::string(info.parameter), log_x,
                                 {{"average", "data/" + name + ".dat"}}, series_ref, true));
      averages.emplace_back("R* " + std::string(core::to_string(v)) + " (average)",
                            "data/" + name + ".dat");
    }
    if (variants.size() > 1 && s != SeriesId::dist) {
      put_figure(script, std::string(info.name) + "_variants",
                 figure_commands(plan, std::string(info.title) + " - the variants side by side",
                                 std::string(info.parameter), log_x, averages, ref, false));
    }
  }
  if (!script) throw std::runtime_error("cannot write '" + script_file.string() + "'");
  return script_file;
}

std::string run_gnuplot(const fs::path& script, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log_name = fs::absolute(log).string();
  const std::string folder = fs::absolute(script).parent_path().string();
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_name.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  // The script names its files relative to its folder.
  posix_spawn_file_actions_addchdir_np(&actions, folder.c_str());
  std::string program = "gnuplot";
  std::string script_name = fs::absolute(script).string();
  char* argv[] = {program.data(), script_name.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    if (spawned == ENOENT) {
      return "gnuplot is not on PATH, so no plots were drawn (Debian: apt-get install "
             "gnuplot-nox); the script is " +
             script_name;
    }
    return "cannot start gnuplot: " + std::string(std::strerror(spawned));
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return "waiting for gnuplot failed: " + std::string(std::strerror(errno));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
  std::ifstream in(log);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.size() > 600) text = "…" + text.substr(text.size() - 600);
  const std::string how = WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                            : "signal " + std::to_string(WTERMSIG(status));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    return "gnuplot is not on PATH, so no plots were drawn (Debian: apt-get install gnuplot-nox)";
  }
  return "gnuplot failed (" + how + ") on " + script_name + ": " + text;
}

void draw_path_pictures(const fs::path& dir, const ExperimentPlan& plan,
                        const fs::path& city_maps) {
  fs::create_directories(dir);
  core::Engine engine;
  for (const core::TestbedType type : plan.design.types) {
    const GridId grid{type, plan.design.first_grid};
    const core::TestbedTask task = make_grid(grid, plan.design, city_maps);
    PlannedRun astar;
    astar.grid = grid;
    astar.algorithm = core::Algorithm::astar;
    const core::PlanResult a = engine.plan(task.grid, make_run_query(astar, task));
    const PictureLayout layout = picture_layout(task.grid);
    Canvas canvas = draw_plan(task.grid, task.start, task.goal, core::PlanResult{});
    const double radius = std::max(1.2, layout.scale * 0.18);
    draw_path(canvas, layout, a.path, radius, kAStarColour);
    for (const core::RStarVariant v : plan_variants(plan)) {
      PlannedRun rstar;
      rstar.grid = grid;
      rstar.algorithm = core::Algorithm::rstar;
      rstar.variant = v;
      rstar.seed = 1;
      const auto deadline = std::chrono::milliseconds(plan.design.run_timeout_ms);
      const core::PlanResult r = engine.plan(
          task.grid, make_run_query(rstar, task, core::parse_bindings(plan.design.params)),
          core::Budget::with_timeout(deadline));
      draw_path(canvas, layout, r.path, radius,
                v == core::RStarVariant::paper ? kPaperColour : kTailSafeColour);
    }
    draw_markers(canvas, layout, task.start, task.goal);
    canvas.write_png(dir / (std::string(core::to_string(type)) + ".png"));
  }
}

}  // namespace rstar::cli
