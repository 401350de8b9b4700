#include "common/report.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <vector>

#include "common/planner_options.hpp"
#include "rstar/core/status.hpp"

namespace rstar::cli {
namespace {

// Fields in the order they are written: status first, the path last.
using json = nlohmann::ordered_json;

/// R*'s delta in the units the user gives it (cost units; cells with octile costs).
double delta_in_units(const Answer& a) {
  return a.query.costs.to_units(a.result.telemetry.rstar.delta);
}

bool is_rstar(const Answer& a) {
  return a.query.algorithm == core::Algorithm::rstar;
}

/// False when the query was rejected by validation and no search ran.
bool searched(const Answer& a) {
  const core::Status s = a.result.status;
  return s != core::Status::start_invalid && s != core::Status::goal_invalid &&
         s != core::Status::invalid_params;
}

std::optional<bool> path_valid(const Answer& a) {
  if (a.result.status != core::Status::ok) return std::nullopt;
  return a.path_problem.empty();
}

std::optional<double> ratio(const ScenRow& row) {
  if (row.answer.result.status != core::Status::ok || !(row.problem.optimal_length > 0)) {
    return std::nullopt;
  }
  return row.answer.result.telemetry.length / row.problem.optimal_length;
}

json parameters_json(const Answer& a) {
  const core::Telemetry& t = a.result.telemetry;
  return {{"algorithm", std::string(core::to_string(a.query.algorithm))},
          {"variant", std::string(core::to_string(a.query.variant))},
          {"weight", t.weight},
          {"K", t.rstar.k},
          {"delta", delta_in_units(a)},
          {"m", t.rstar.m},
          {"radius_cells", t.rstar.radius_cells},
          {"seed", t.seed},
          {"costs", a.query.costs.name()},
          {"diagonal", std::string(to_string(a.query.diagonal))}};
}

void add_telemetry(json& j, const core::Telemetry& t) {
  j["length"] = t.length;
  j["cost"] = t.cost;
  j["cells"] = t.cells;
  j["expansions"] = t.expansions;
  j["time_us"] = t.time_us;
  j["local_searches"] = t.local_searches;
  j["avoid_labels"] = t.avoid_labels;
  j["local_expansions"] = t.local_expansions;
  j["local_peak_cells"] = t.local_peak_cells;
}

json optional_json(const auto& value) {
  if (!value) return nullptr;
  return *value;
}

std::string csv_quote(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string quoted = "\"";
  for (const char c : s) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

/// Puts every array of plain numbers in indented JSON on one line: "[\n    3,\n    4\n  ]" →
/// "[3,4]".
std::string collapse_number_arrays(const std::string& text) {
  std::string result;
  result.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '[') {
      const std::size_t close = text.find_first_of("[]{}\"", i + 1);
      if (close != std::string::npos && text[close] == ']') {
        result += '[';
        for (std::size_t k = i + 1; k < close; ++k) {
          if (text[k] != ' ' && text[k] != '\n') result += text[k];
        }
        result += ']';
        i = close + 1;
        continue;
      }
    }
    result += text[i++];
  }
  return result;
}

std::string cell_text(core::Cell c) {
  return "(" + std::to_string(c.x) + "," + std::to_string(c.y) + ")";
}

}  // namespace

std::string format_number(double value) {
  std::array<char, 32> buffer{};
  const auto [ptr, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (ec != std::errc{}) return "nan";
  return {buffer.data(), ptr};
}

template <class Line>
void write_robot_text(std::ostream& /*out*/, const Answer& a, Line& line) {
  const RobotSummary& r = *a.robot;
  auto pose_text = [](const core::Pose2D& p) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << "(" << p.x << ", " << p.y << ", yaw " << p.yaw
      << ")";
    return s.str();
  };
  line("planned between") << cell_text(r.start_used) << " -> " << cell_text(r.goal_used) << '\n';
  if (!r.note.empty()) line("note") << r.note << '\n';
  if (a.result.status != core::Status::ok) return;
  std::ostringstream fixed;
  fixed << std::fixed << std::setprecision(4) << r.planned_length;
  line("planned length") << fixed.str() << " (before smoothing)\n";
  line("smoothing") << r.smoothing_us << " µs\n";
  if (r.poses.empty()) {
    line("poses") << "none (the grid has no resolution)\n";
  } else {
    line("poses") << r.poses.size() << " (map frame, metres, radians)\n";
    line("first pose") << pose_text(r.poses.front()) << '\n';
    line("last pose") << pose_text(r.poses.back()) << '\n';
  }
}

void write_plan_text(std::ostream& out, const Answer& a) {
  const core::PlanResult& r = a.result;
  const core::Telemetry& t = r.telemetry;
  auto line = [&out](std::string_view label) -> std::ostream& {
    return out << std::left << std::setw(18) << label;
  };
  line("status") << core::to_string(r.status) << '\n';
  if (!r.message.empty()) line("message") << r.message << '\n';
  line("start, goal") << cell_text(a.query.start) << " -> " << cell_text(a.query.goal) << '\n';
  if (r.status == core::Status::ok) {
    line("path") << r.path.size() << " cells, "
                 << (a.path_problem.empty() ? "valid" : "INVALID: " + std::string(a.path_problem))
                 << '\n';
    std::ostringstream fixed;
    fixed << std::fixed << std::setprecision(4) << t.length;
    line("length") << fixed.str()
                   << (a.robot != nullptr && a.robot->smoothed
                           ? " (smoothed: the Euclidean lengths of its segments)\n"
                           : " (straight + sqrt(2) x diagonal moves)\n");
    line("cost") << format_number(t.cost) << " (costs " << a.query.costs.name() << ")\n";
  }
  line("algorithm") << core::to_string(a.query.algorithm);
  if (is_rstar(a)) out << " (variant " << core::to_string(a.query.variant) << ")";
  if (!searched(a)) {
    // Rejected before searching: the telemetry is empty, so say what was asked.
    out << ", weight " << (a.query.weight == 0 ? "default" : format_number(a.query.weight))
        << ", seed " << a.query.seed << '\n';
    line("moves") << "costs " << a.query.costs.name() << ", " << to_string(a.query.diagonal)
                  << '\n';
    return;
  }
  out << ", weight " << format_number(t.weight) << '\n';
  if (is_rstar(a)) {
    line("R* parameters") << "K " << t.rstar.k << ", delta " << format_number(delta_in_units(a))
                          << " (radius " << t.rstar.radius_cells << " cells), m " << t.rstar.m
                          << '\n';
  }
  line("seed") << t.seed << '\n';
  line("moves") << "costs " << a.query.costs.name() << ", " << to_string(a.query.diagonal) << '\n';
  line("cells") << t.cells << " (states in OPEN and CLOSED)\n";
  line("expansions") << t.expansions << '\n';
  if (is_rstar(a)) {
    line("local searches") << t.local_searches << '\n';
    line("AVOID labels") << t.avoid_labels << '\n';
    line("local expansions") << t.local_expansions << '\n';
    line("local peak cells") << t.local_peak_cells << '\n';
  }
  line("time") << t.time_us << " µs\n";
  if (a.robot != nullptr) write_robot_text(out, a, line);
}

void write_plan_json(std::ostream& out, const Answer& a) {
  json j;
  j["status"] = std::string(core::to_string(a.result.status));
  j["message"] = a.result.message;
  j["start"] = {a.query.start.x, a.query.start.y};
  j["goal"] = {a.query.goal.x, a.query.goal.y};
  add_telemetry(j, a.result.telemetry);
  j["parameters"] = parameters_json(a);
  j["valid"] = optional_json(path_valid(a));
  if (!a.path_problem.empty()) j["path_problem"] = std::string(a.path_problem);
  // Indented, except that each cell list stays on one line: [[x,y],[x,y],...].
  std::string text = collapse_number_arrays(j.dump(2));
  text.erase(text.rfind('}'));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
    text.pop_back();
  auto cells_json = [](const std::vector<core::Cell>& cells) {
    json list = json::array();
    for (const core::Cell c : cells)
      list.push_back({c.x, c.y});
    return list.dump();
  };
  if (a.robot != nullptr) {
    const RobotSummary& r = *a.robot;
    json robot;
    robot["start_used"] = {r.start_used.x, r.start_used.y};
    robot["goal_used"] = {r.goal_used.x, r.goal_used.y};
    robot["planned_length"] = r.planned_length;
    robot["smoothing_us"] = r.smoothing_us;
    robot["note"] = r.note;
    text += ",\n  \"robot\": " + robot.dump();
    json poses = json::array();
    for (const core::Pose2D& p : r.poses)
      poses.push_back({p.x, p.y, p.yaw});
    text += ",\n  \"poses\": " + poses.dump();
  }
  text += ",\n  \"path\": " + cells_json(a.result.path);
  if (a.query.record_states) text += ",\n  \"states\": " + cells_json(a.result.states);
  out << text << "\n}\n";
}

void write_scen_csv_header(std::ostream& out) {
  out << "index,status,start_x,start_y,goal_x,goal_y,optimal,length,cost,cells,expansions,time_us,"
         "local_searches,avoid_labels,local_expansions,local_peak_cells,ratio,valid,weight,k,delta,"
         "m,radius_cells,message\n";
}

void write_scen_csv_row(std::ostream& out, const ScenRow& row) {
  const Answer& a = row.answer;
  const core::Telemetry& t = a.result.telemetry;
  const auto r = ratio(row);
  const auto valid = path_valid(a);
  out << row.index << ',' << core::to_string(a.result.status) << ',' << row.problem.start.x << ','
      << row.problem.start.y << ',' << row.problem.goal.x << ',' << row.problem.goal.y << ','
      << format_number(row.problem.optimal_length) << ',' << format_number(t.length) << ','
      << format_number(t.cost) << ',' << t.cells << ',' << t.expansions << ',' << t.time_us << ','
      << t.local_searches << ',' << t.avoid_labels << ',' << t.local_expansions << ','
      << t.local_peak_cells << ',' << (r ? format_number(*r) : "") << ','
      << (valid ? (*valid ? "1" : "0") : "") << ',' << format_number(t.weight) << ',' << t.rstar.k
      << ',' << format_number(delta_in_units(a)) << ',' << t.rstar.m << ',' << t.rstar.radius_cells
      << ',' << csv_quote(a.path_problem.empty() ? a.result.message : std::string(a.path_problem))
      << '\n';
}

void write_scen_json_row(std::ostream& out, const ScenRow& row) {
  const Answer& a = row.answer;
  const core::Telemetry& t = a.result.telemetry;
  json j;
  j["index"] = row.index;
  j["status"] = std::string(core::to_string(a.result.status));
  j["start_x"] = row.problem.start.x;
  j["start_y"] = row.problem.start.y;
  j["goal_x"] = row.problem.goal.x;
  j["goal_y"] = row.problem.goal.y;
  j["optimal"] = row.problem.optimal_length;
  add_telemetry(j, t);
  j["ratio"] = optional_json(ratio(row));
  j["valid"] = optional_json(path_valid(a));
  j["weight"] = t.weight;
  j["k"] = t.rstar.k;
  j["delta"] = delta_in_units(a);
  j["m"] = t.rstar.m;
  j["radius_cells"] = t.rstar.radius_cells;
  j["message"] = a.path_problem.empty() ? a.result.message : std::string(a.path_problem);
  out << j.dump();
}

}  // namespace rstar::cli
