#include "rstar/wire/convert.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "rstar/core/map_io.hpp"

namespace rstar::wire {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string dims(std::int64_t w, std::int64_t h) {
  return std::to_string(w) + " x " + std::to_string(h);
}

/// Default occupied threshold (ROS map_server's 0.65).
constexpr std::int8_t kDefaultThreshold = core::OccupancyOptions{}.occupied_threshold;

}  // namespace

Checked<core::Grid> to_grid(const OccupancyGridMsg& msg, const Limits& limits) {
  const std::int64_t w = msg.width;
  const std::int64_t h = msg.height;
  if (w < 1 || h < 1) {
    return Validation::fail(StatusCode::malformed,
                            "grid is " + dims(w, h) + ": width and height must be at least 1");
  }
  if (w > core::Grid::kMaxSide || h > core::Grid::kMaxSide) {
    return Validation::fail(StatusCode::grid_too_large,
                            "grid is " + dims(w, h) + ": a side may have at most " +
                                std::to_string(core::Grid::kMaxSide) + " cells");
  }
  const auto cells = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  const std::uint64_t max_cells = std::min<std::uint64_t>(limits.max_cells, kMaxOccupancyCells);
  if (cells > max_cells) {
    return Validation::fail(StatusCode::grid_too_large,
                            "grid is " + dims(w, h) + " = " + std::to_string(cells) +
                                " cells; this server accepts at most " + std::to_string(max_cells));
  }
  if (msg.data.size() != cells) {
    return Validation::fail(StatusCode::malformed,
                            "occupancy has " + std::to_string(msg.data.size()) +
                                " values but width x height = " + dims(w, h) + " = " +
                                std::to_string(cells));
  }
  const std::int8_t threshold = msg.occupied_threshold;
  if (threshold < 0 || threshold > 100) {
    return Validation::fail(StatusCode::invalid_params,
                            "occupied_threshold " + std::to_string(threshold) +
                                " is outside 1..100 (0 = the default, " +
                                std::to_string(kDefaultThreshold) + ")");
  }
  core::OccupancyOptions options;
  if (threshold != 0) options.occupied_threshold = threshold;
  options.unknown_is_blocked = !msg.unknown_is_free;
  try {
    // It checks every value's range in the same vectorised pass that converts it; the bad value
    // is looked for only when there is one.
    return core::grid_from_occupancy(msg.data, msg.width, msg.height, options);
  } catch (const std::invalid_argument& e) {
    const auto bad = std::find_if(msg.data.begin(), msg.data.end(),
                                  [](std::int8_t v) { return v < -1 || v > 100; });
    if (bad == msg.data.end()) return Validation::fail(StatusCode::malformed, e.what());
    const auto i = static_cast<std::int64_t>(bad - msg.data.begin());
    return Validation::fail(StatusCode::malformed, "occupancy value " + std::to_string(*bad) +
                                                       " at cell (" + std::to_string(i % w) + "," +
                                                       std::to_string(i / w) +
                                                       ") is outside -1..100 (-1 = unknown)");
  }
}

Checked<core::Query> to_query(const PlanRequestMsg& msg) {
  core::Query q;
  q.start = msg.start;
  q.goal = msg.goal;
  q.algorithm = msg.algorithm;
  q.variant = msg.variant;
  q.seed = msg.seed;
  q.diagonal = msg.diagonal;
  if (!std::isfinite(msg.weight) || msg.weight < 0) {
    return Validation::fail(StatusCode::invalid_params,
                            "weight " + num(msg.weight) + " must be 0 (default) or >= 1");
  }
  if (!std::isfinite(msg.delta) || msg.delta < 0 || msg.k < 0 || msg.m < 0) {
    return Validation::fail(StatusCode::invalid_params,
                            "R* parameters K " + std::to_string(msg.k) + ", delta " +
                                num(msg.delta) + ", m " + std::to_string(msg.m) +
                                " must each be 0 (the bindings) or positive");
  }
  q.weight = msg.weight;
  q.rstar = {msg.k, msg.delta, msg.m};

  const CostSpecMsg& c = msg.costs;
  if (c.octile) {
    q.costs = core::CostModel::octile();
  } else if (c.straight == 0 && c.diagonal == 0) {
    q.costs = core::CostModel::paper();
  } else {
    const core::Cost s = c.straight;
    const core::Cost d = c.diagonal;
    if (s < 1 || d < s || d > 2 * s || d > 1'000'000) {
      return Validation::fail(StatusCode::invalid_params,
                              "costs straight " + std::to_string(s) + ", diagonal " +
                                  std::to_string(d) +
                                  ": need 1 <= straight <= diagonal <= 2 * straight, diagonal <= "
                                  "1000000 (or octile, or both 0 for 10 / 14)");
    }
    q.costs = {s, d, 1};
  }
  return q;
}

namespace {

template <typename Check>
Validation checked_by(Check check, const core::Grid& grid, const core::Query& query) {
  std::string message;
  core::Status status = core::Status::ok;
  try {
    status = check(grid, query, &message);
  } catch (const std::exception& e) {
    return Validation::fail(StatusCode::internal, std::string("validate: ") + e.what());
  }
  if (status == core::Status::ok) return {};
  if (message.empty()) message = std::string(core::to_string(status));
  return Validation::fail(to_wire(status), std::move(message));
}

}  // namespace

Validation validate(const core::Grid& grid, const core::Query& query) {
  return checked_by(core::validate, grid, query);
}

Validation validate_parameters(const core::Grid& grid, const core::Query& query) {
  return checked_by(core::validate_parameters, grid, query);
}

GridPlacement placement_of(const OccupancyGridMsg& grid) {
  return {core::decimal_resolution(grid.resolution),
          {grid.origin_x, grid.origin_y, grid.origin_yaw}};
}

Checked<RobotRequest> to_robot(const PlanRequestMsg& msg, const GridPlacement& placement) {
  RobotRequest r;
  r.use_poses = msg.use_poses;
  r.start_pose = msg.start_pose;
  r.goal_pose = msg.goal_pose;
  r.robot_radius = msg.robot_radius;
  r.inflation_radius = msg.inflation_radius;
  r.cost_scaling_factor = msg.cost_scaling_factor;
  r.costmap = msg.costmap;
  r.goal_tolerance = msg.goal_tolerance;
  r.smooth = msg.smooth;
  r.placement = placement;
  if (msg.use_poses) {
    for (const auto& [name, p] :
         {std::pair{"start_pose", msg.start_pose}, std::pair{"goal_pose", msg.goal_pose}}) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw)) {
        return Validation::fail(StatusCode::malformed, std::string(name) + " (" + num(p.x) + ", " +
                                                           num(p.y) + ", " + num(p.yaw) +
                                                           ") is not finite");
      }
    }
  }
  const double res = placement.resolution;
  const bool placed = std::isfinite(res) && res > 0 && std::isfinite(placement.origin.x) &&
                      std::isfinite(placement.origin.y) && std::isfinite(placement.origin.yaw);
  const double max_m = placed ? kMaxRadiusCells * res : 0;
  for (const auto& [name, v] : {std::pair{"robot_radius", msg.robot_radius},
                                std::pair{"inflation_radius", msg.inflation_radius},
                                std::pair{"goal_tolerance", msg.goal_tolerance}}) {
    if (!std::isfinite(v)) {
      return Validation::fail(StatusCode::malformed, std::string(name) + " is not finite");
    }
    if (v < 0) {
      return Validation::fail(StatusCode::invalid_params,
                              std::string(name) + " " + num(v) + " m is negative (0 = none)");
    }
    if (v > 0 && !placed) {
      return Validation::fail(StatusCode::invalid_params,
                              std::string(name) + " " + num(v) +
                                  " m needs the grid's resolution (metres per cell, > 0) and a "
                                  "finite origin; the grid has resolution " +
                                  num(res));
    }
    if (v > max_m) {
      return Validation::fail(StatusCode::invalid_params, std::string(name) + " " + num(v) +
                                                              " m is over " + num(kMaxRadiusCells) +
                                                              " cells of " + num(res) + " m (" +
                                                              num(max_m) + " m)");
    }
  }
  if (!std::isfinite(msg.cost_scaling_factor)) {
    return Validation::fail(StatusCode::malformed, "cost_scaling_factor is not finite");
  }
  if (msg.cost_scaling_factor < 0 || msg.cost_scaling_factor > kMaxCostScaling) {
    return Validation::fail(StatusCode::invalid_params,
                            "cost_scaling_factor " + num(msg.cost_scaling_factor) +
                                " per metre is outside 0.." + num(kMaxCostScaling) +
                                " (0 = no inflation cost)");
  }
  if (msg.use_poses && !placed) {
    return Validation::fail(StatusCode::invalid_params,
                            "use_poses needs the grid's resolution (metres per cell, > 0) and a "
                            "finite origin; the grid has resolution " +
                                num(res) + ": send the map's resolution and origin, or cells");
  }
  return r;
}

std::shared_ptr<const core::CellCosts> occupancy_costs(const OccupancyGridMsg& msg) {
  const std::int8_t threshold =
      msg.occupied_threshold == 0 ? kDefaultThreshold : msg.occupied_threshold;
  const bool unknown_free = msg.unknown_is_free;
  const bool any = std::any_of(msg.data.begin(), msg.data.end(), [&](std::int8_t v) {
    return (v > 0 && v < threshold) || (v < 0 && unknown_free);
  });
  if (!any) return nullptr;
  core::OccupancyCostOptions options;
  options.free_threshold = 0;
  options.occupied_threshold = threshold;
  options.unknown_cost = core::CellCosts::kMaxCost;
  return std::make_shared<const core::CellCosts>(
      core::costs_from_occupancy(msg.data, msg.width, msg.height, options));
}

Checked<PlanJob> to_job(const PlanRequestMsg& msg, const Limits& limits, const MapLookup& lookup) {
  PlanJob job;
  GridPlacement placement;
  if (const auto* inline_grid = std::get_if<OccupancyGridMsg>(&msg.grid)) {
    auto grid = to_grid(*inline_grid, limits);
    if (!grid) return grid.problem();
    job.grid = std::make_shared<const core::Grid>(std::move(grid).value());
    placement = placement_of(*inline_grid);
    if (msg.costmap) job.occupancy_costs = occupancy_costs(*inline_grid);
  } else {
    const auto& ref = std::get<MapRefMsg>(msg.grid);
    if (lookup) {
      HeldGrid held = lookup(ref);
      job.grid = std::move(held.grid);
      placement = held.placement;
      if (msg.costmap) job.occupancy_costs = std::move(held.costs);
    }
    if (!job.grid) {
      return Validation::fail(
          StatusCode::unknown_map,
          "no map '" + ref.map_id + "'" +
              (ref.version == 0 ? std::string() : " version " + std::to_string(ref.version)) +
              " on this server");
    }
  }
  auto query = to_query(msg);
  if (!query) return query.problem();
  job.query = std::move(query).value();
  auto robot = to_robot(msg, placement);
  if (!robot) return robot.problem();
  job.robot = std::move(robot).value();
  // The cells the server chooses (poses, a tolerance) are checked by Engine::plan once chosen;
  // the parameters are checked here all the same, so that a bad one never takes a queue slot.
  const Validation v = job.robot.chooses_endpoints() ? validate_parameters(*job.grid, job.query)
                                                     : validate(*job.grid, job.query);
  if (!v.ok()) return v;
  return job;
}

PlanReplyMsg to_reply(const PlanRequestMsg& request, core::PlanResult result,
                      const Limits& limits) {
  PlanReplyMsg reply;
  reply.client_id = request.client_id;
  reply.request_id = request.request_id;
  reply.status = to_wire(result.status);
  reply.message = std::move(result.message);
  reply.telemetry = result.telemetry;
  const std::uint32_t max_path = std::min(limits.max_path_cells, kMaxPathCells);
  if (result.path.size() > max_path) {
    reply.status = StatusCode::grid_too_large;
    reply.message = "the path found has " + std::to_string(result.path.size()) +
                    " cells; a reply from this server carries at most " + std::to_string(max_path);
  } else {
    reply.path = std::move(result.path);
  }
  return reply;
}

PlanReplyMsg to_reply(const Guid& client_id, std::uint64_t request_id, const Validation& problem) {
  PlanReplyMsg reply;
  reply.client_id = client_id;
  reply.request_id = request_id;
  reply.status = problem.code;
  reply.message = problem.message;
  return reply;
}

OccupancyGridMsg to_occupancy(const core::Grid& grid) {
  OccupancyGridMsg msg;
  msg.width = grid.width();
  msg.height = grid.height();
  msg.data.resize(grid.cell_count());
  // Row by row from the padded cells, branch-free (vectorised): maps are published by the
  // megabyte.
  const auto w = static_cast<std::size_t>(grid.width());
  std::int8_t* out = msg.data.data();
  for (std::int32_t y = 0; y < grid.height(); ++y, out += w) {
    const std::uint8_t* row = grid.padded_data() + grid.raw_index({0, y});
    for (std::size_t x = 0; x < w; ++x)
      out[x] = static_cast<std::int8_t>(row[x] == core::Grid::kBlocked ? 100 : 0);
  }
  return msg;
}

PlanRequestMsg to_request(const core::Query& query, std::variant<OccupancyGridMsg, MapRefMsg> grid,
                          std::uint64_t request_id, std::uint32_t timeout_ms) {
  PlanRequestMsg msg;
  msg.request_id = request_id;
  msg.grid = std::move(grid);
  msg.start = query.start;
  msg.goal = query.goal;
  msg.algorithm = query.algorithm;
  msg.weight = query.weight;
  msg.k = query.rstar.k;
  msg.delta = query.rstar.delta;
  msg.m = query.rstar.m;
  msg.variant = query.variant;
  msg.seed = query.seed;
  msg.diagonal = query.diagonal;
  msg.timeout_ms = timeout_ms;
  const core::CostModel& c = query.costs;
  if (c.is_octile()) {
    msg.costs.octile = true;
  } else {
    constexpr core::Cost kMax = std::numeric_limits<std::int32_t>::max();
    if (c.scale != 1 || c.straight < 1 || c.diagonal < 1 || c.straight > kMax ||
        c.diagonal > kMax) {
      throw std::invalid_argument("cost model " + c.name() + " (scale " + std::to_string(c.scale) +
                                  ") cannot be sent: the wire carries octile or integer costs");
    }
    msg.costs.straight = static_cast<std::int32_t>(c.straight);
    msg.costs.diagonal = static_cast<std::int32_t>(c.diagonal);
  }
  return msg;
}

}  // namespace rstar::wire
