#include "convert.hpp"

#include <algorithm>
#include <utility>

namespace rstar::client {
namespace {

constexpr std::string_view kStatusNames[] = {"ok",
                                             "no_path",
                                             "start_invalid",
                                             "goal_invalid",
                                             "timeout",
                                             "cancelled",
                                             "invalid_params",
                                             "busy",
                                             "shutting_down",
                                             "unknown_map",
                                             "grid_too_large",
                                             "malformed",
                                             "internal",
                                             "no_server",
                                             "lost",
                                             "server_lost",
                                             "forbidden"};

// The wire's codes and the client's first thirteen statuses agree value for value.
static_assert(static_cast<int>(Status::ok) == static_cast<int>(wire::StatusCode::ok));
static_assert(static_cast<int>(Status::invalid_params) ==
              static_cast<int>(wire::StatusCode::invalid_params));
static_assert(static_cast<int>(Status::busy) == static_cast<int>(wire::StatusCode::busy));
static_assert(static_cast<int>(Status::unknown_map) ==
              static_cast<int>(wire::StatusCode::unknown_map));
static_assert(static_cast<int>(Status::internal) == static_cast<int>(wire::StatusCode::internal));
static_assert(std::size(kStatusNames) == static_cast<std::size_t>(Status::forbidden) + 1);

}  // namespace

std::string_view to_string(Status status) {
  const auto i = static_cast<std::size_t>(status);
  return i < std::size(kStatusNames) ? kStatusNames[i] : std::string_view("unknown");
}

std::optional<core::Status> to_core(Status status) {
  if (static_cast<int>(status) > static_cast<int>(Status::invalid_params)) return std::nullopt;
  return static_cast<core::Status>(status);
}

bool is_retryable(Status status) {
  return status == Status::busy || status == Status::shutting_down || status == Status::no_server ||
         status == Status::lost || status == Status::server_lost;
}

OccupancyGrid to_occupancy(const core::Grid& grid) {
  OccupancyGrid out;
  out.width = grid.width();
  out.height = grid.height();
  out.data.resize(grid.cell_count());
  // Row by row over the padded buffer: one pass, no per-cell bounds checks.
  const std::uint8_t* padded = grid.padded_data();
  const std::size_t width = static_cast<std::size_t>(grid.width());
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    const std::uint8_t* row = padded + grid.raw_index({0, y});
    std::int8_t* dst = out.data.data() + static_cast<std::size_t>(y) * width;
    std::transform(row, row + width, dst, [](std::uint8_t cell) {
      return cell == core::Grid::kFree ? std::int8_t{0} : std::int8_t{100};
    });
  }
  return out;
}

namespace detail {

Status from_wire(wire::StatusCode code) {
  if (code == wire::StatusCode::forbidden) return Status::forbidden;
  const auto value = static_cast<std::uint8_t>(code);
  if (value > static_cast<std::uint8_t>(wire::StatusCode::internal)) return Status::internal;
  return static_cast<Status>(value);
}

wire::OccupancyGridMsg to_wire(const OccupancyGrid& grid) {
  wire::OccupancyGridMsg msg;
  msg.width = grid.width;
  msg.height = grid.height;
  msg.resolution = grid.resolution;
  msg.origin_x = grid.origin_x;
  msg.origin_y = grid.origin_y;
  msg.origin_yaw = grid.origin_yaw;
  msg.occupied_threshold = grid.occupied_threshold;
  msg.unknown_is_free = grid.unknown_is_free;
  msg.data = grid.data;
  return msg;
}

void add_robot(const Request& request, wire::PlanRequestMsg& msg) {
  const RobotOptions& r = request.robot;
  msg.use_poses = r.use_poses;
  msg.start_pose = r.start_pose;
  msg.goal_pose = r.goal_pose;
  msg.robot_radius = r.robot_radius;
  msg.inflation_radius = r.inflation_radius;
  msg.cost_scaling_factor = r.cost_scaling_factor;
  msg.costmap = r.costmap;
  msg.goal_tolerance = r.goal_tolerance;
  msg.smooth = r.smooth;
  if (std::holds_alternative<core::Grid>(request.grid)) {
    auto& grid = std::get<wire::OccupancyGridMsg>(msg.grid);
    grid.resolution = static_cast<float>(request.grid_resolution);
    grid.origin_x = request.grid_origin.x;
    grid.origin_y = request.grid_origin.y;
    grid.origin_yaw = request.grid_origin.yaw;
  }
}

std::variant<wire::OccupancyGridMsg, wire::MapRefMsg> to_wire_grid(const GridSource& grid) {
  if (const auto* g = std::get_if<core::Grid>(&grid)) {
    OccupancyGrid values = to_occupancy(*g);
    wire::OccupancyGridMsg msg;
    msg.width = values.width;
    msg.height = values.height;
    msg.data = std::move(values.data);
    return msg;
  }
  if (const auto* o = std::get_if<OccupancyGrid>(&grid)) return to_wire(*o);
  const auto& ref = std::get<MapRef>(grid);
  return wire::MapRefMsg{ref.id, ref.version};
}

Refusal check_sendable(const GridSource& grid) {
  constexpr std::uint64_t kMaxCells = wire::kMaxOccupancyCells;
  const std::string bound = std::to_string(kMaxCells) + " cells (4096x4096)";
  if (const auto* g = std::get_if<core::Grid>(&grid)) {
    if (g->empty()) return {Status::malformed, "the request's grid is empty"};
    if (g->cell_count() > kMaxCells) {
      return {Status::grid_too_large, "a " + std::to_string(g->width()) + "x" +
                                          std::to_string(g->height()) +
                                          " grid is over the wire's bound of " + bound};
    }
    return {};
  }
  if (const auto* o = std::get_if<OccupancyGrid>(&grid)) {
    if (o->data.size() > kMaxCells) {
      return {Status::grid_too_large, std::to_string(o->data.size()) +
                                          " occupancy values are over the wire's bound of " +
                                          bound};
    }
    if (o->width > 0 && o->height > 0 &&
        static_cast<std::uint64_t>(o->width) * static_cast<std::uint64_t>(o->height) > kMaxCells) {
      return {Status::grid_too_large, "a " + std::to_string(o->width) + "x" +
                                          std::to_string(o->height) +
                                          " grid is over the wire's bound of " + bound};
    }
    return {};  // the server judges sizes and values, as for any client
  }
  const auto& ref = std::get<MapRef>(grid);
  if (ref.id.size() > wire::kMaxIdLength) {
    return {Status::malformed, "map id of " + std::to_string(ref.id.size()) +
                                   " characters; the wire carries at most " +
                                   std::to_string(wire::kMaxIdLength)};
  }
  return {};
}

Result to_result(wire::PlanReplyMsg&& reply) {
  Result r;
  r.status = from_wire(reply.status);
  r.message = std::move(reply.message);
  r.request_id = reply.request_id;
  r.path = std::move(reply.path);
  r.telemetry = reply.telemetry;
  r.queue_wait = std::chrono::microseconds(reply.queue_wait_us);
  r.server_id = std::move(reply.server_id);
  r.transit = std::chrono::microseconds(reply.transit_us);
  r.poses = std::move(reply.poses);
  r.start_used = reply.start_used;
  r.goal_used = reply.goal_used;
  r.planned_length = reply.planned_length;
  r.smoothing = std::chrono::microseconds(reply.smoothing_us);
  r.note = std::move(reply.note);
  return r;
}

ServerInfo to_server_info(const wire::ServerStatusMsg& s, std::int64_t source_time_ns) {
  ServerInfo info;
  info.id = s.server_id;
  info.host = s.host;
  info.pid = s.pid;
  info.version = s.version;
  info.workers = s.workers;
  info.queue_depth = s.queue_depth;
  info.queue_capacity = s.queue_capacity;
  info.in_flight = s.in_flight;
  info.served = s.served;
  info.rejected = s.rejected;
  info.latency_p50_us = s.latency_p50_us;
  info.latency_p99_us = s.latency_p99_us;
  info.max_cells = s.max_cells;
  info.max_path_cells = s.max_path_cells;
  info.partition = s.partition;
  info.clients = s.clients;
  info.duplicates = s.duplicates;
  info.abandoned = s.abandoned;
  info.shed = s.shed;
  info.reply_failures = s.reply_failures;
  info.forbidden = s.forbidden;
  info.maps_refused = s.maps_refused;
  info.memory_in_use = s.memory_in_use;
  info.memory_budget = s.memory_budget;
  info.updated_ns = source_time_ns;
  return info;
}

}  // namespace detail
}  // namespace rstar::client
