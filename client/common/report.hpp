#pragma once
// How planning results are printed: the plan command's text and JSON, the scen command's CSV and
// JSON rows. Shared by the local and the DDS path so both print the same thing.

#include <cstddef>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "rstar/core/map_frame.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::cli {

/// What a server said about a robot-ready request (issue 16): the reply's robot members, cells
/// in the tool's row order.
struct RobotSummary {
  std::vector<core::Pose2D> poses;
  core::Cell start_used;
  core::Cell goal_used;
  double planned_length = 0;
  std::int64_t smoothing_us = 0;
  std::string note;
  bool smoothed = false;  ///< the length is then the smoothed segments' (Euclidean)
};

/// One answered query: what was asked, what came back, and core::check_path's verdict on the path
/// (empty when valid or when there is no path); robot when robot options were given.
struct Answer {
  const core::Query& query;
  const core::PlanResult& result;
  std::string_view path_problem;
  const RobotSummary* robot = nullptr;
};

/// Shortest text that reads back as the same double ("0.5", "1.4142135623730951", "12").
std::string format_number(double value);

/// A readable multi-line summary: status, message, path, telemetry, parameters used; with a robot
/// summary the cells planned between, the first and last pose, the note, both lengths and the
/// smoothing time.
void write_plan_text(std::ostream& out, const Answer& answer);
/// One JSON object: status, message, every telemetry field, "parameters", "valid", "path"; with
/// a robot summary "robot" (start_used, goal_used, planned_length, smoothing_us, note) and every
/// pose in "poses" ([x, y, yaw], metres and radians).
void write_plan_json(std::ostream& out, const Answer& answer);

/// A scenario row: the problem, its position in the file and the answer.
struct ScenRow {
  std::size_t index = 0;
  const core::ScenarioProblem& problem;
  Answer answer;
};

/// `index,status,start_x,start_y,goal_x,goal_y,optimal,length,cost,cells,expansions,time_us,` then
/// `local_searches,avoid_labels,local_expansions,local_peak_cells,ratio,valid,weight,k,delta,m,`
/// `radius_cells,message`. ratio = length/optimal when ok and optimal > 0, else empty.
void write_scen_csv_header(std::ostream& out);
void write_scen_csv_row(std::ostream& out, const ScenRow& row);
/// The same fields as one JSON object (ratio and valid are null where the CSV leaves them empty).
void write_scen_json_row(std::ostream& out, const ScenRow& row);

}  // namespace rstar::cli
