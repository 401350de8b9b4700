#include "c_convert.hpp"

#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace rstar::wire {
namespace {

// The bounds in messages.hpp are the IDL's.
static_assert(kMaxOccupancyCells == rstar_kMaxOccupancyCells);
static_assert(kMaxPathCells == rstar_kMaxPathCells);
static_assert(kMaxIdLength == rstar_kMaxIdLength && sizeof(rstar_Map::map_id) == kMaxIdLength + 1);
static_assert(kMaxNameLength == rstar_kMaxNameLength);
static_assert(kMaxHostLength == rstar_kMaxHostLength);
static_assert(kMaxMessageLength == rstar_kMaxMessageLength);
static_assert(sizeof(Guid) == sizeof(rstar_Guid));

// A path goes to and from the wire as one block: core::Cell and rstar_Cell are the same bytes.
static_assert(std::is_standard_layout_v<core::Cell> && std::is_trivially_copyable_v<core::Cell>);
static_assert(sizeof(core::Cell) == sizeof(rstar_Cell));
static_assert(offsetof(core::Cell, x) == offsetof(rstar_Cell, x));
static_assert(offsetof(core::Cell, y) == offsetof(rstar_Cell, y));

// Poses likewise: core::Pose2D and rstar_Pose2D are the same bytes.
static_assert(std::is_standard_layout_v<core::Pose2D> &&
              std::is_trivially_copyable_v<core::Pose2D>);
static_assert(sizeof(core::Pose2D) == sizeof(rstar_Pose2D));
static_assert(offsetof(core::Pose2D, x) == offsetof(rstar_Pose2D, x));
static_assert(offsetof(core::Pose2D, y) == offsetof(rstar_Pose2D, y));
static_assert(offsetof(core::Pose2D, yaw) == offsetof(rstar_Pose2D, yaw));

// StatusCode and rstar_StatusCode agree value for value.
static_assert(static_cast<int>(StatusCode::ok) == rstar_STATUS_OK);
static_assert(static_cast<int>(StatusCode::no_path) == rstar_STATUS_NO_PATH);
static_assert(static_cast<int>(StatusCode::start_invalid) == rstar_STATUS_START_INVALID);
static_assert(static_cast<int>(StatusCode::goal_invalid) == rstar_STATUS_GOAL_INVALID);
static_assert(static_cast<int>(StatusCode::timeout) == rstar_STATUS_TIMEOUT);
static_assert(static_cast<int>(StatusCode::cancelled) == rstar_STATUS_CANCELLED);
static_assert(static_cast<int>(StatusCode::invalid_params) == rstar_STATUS_INVALID_PARAMS);
static_assert(static_cast<int>(StatusCode::busy) == rstar_STATUS_BUSY);
static_assert(static_cast<int>(StatusCode::shutting_down) == rstar_STATUS_SHUTTING_DOWN);
static_assert(static_cast<int>(StatusCode::unknown_map) == rstar_STATUS_UNKNOWN_MAP);
static_assert(static_cast<int>(StatusCode::grid_too_large) == rstar_STATUS_GRID_TOO_LARGE);
static_assert(static_cast<int>(StatusCode::malformed) == rstar_STATUS_MALFORMED);
static_assert(static_cast<int>(StatusCode::internal) == rstar_STATUS_INTERNAL);
static_assert(static_cast<int>(StatusCode::forbidden) == rstar_STATUS_FORBIDDEN);

// ---- Helpers ------------------------------------------------------------------------------------

template <std::size_t N>
void copy_string(char (&dst)[N], const std::string& s, const char* what) {
  if (s.size() > N - 1) {
    throw std::length_error(std::string(what) + " has " + std::to_string(s.size()) +
                            " characters; the wire allows " + std::to_string(N - 1));
  }
  std::memcpy(dst, s.data(), s.size());
  dst[s.size()] = '\0';
}

/// Cuts at a UTF-8 character boundary.
template <std::size_t N>
void cut_string(char (&dst)[N], const std::string& s) {
  std::size_t n = s.size();
  if (n > N - 1) {
    n = N - 1;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80)
      --n;
  }
  std::memcpy(dst, s.data(), n);
  dst[n] = '\0';
}

/// Up to the first NUL or the end of the array, whichever comes first.
template <std::size_t N>
std::string read_string(const char (&src)[N]) {
  return std::string(src, strnlen(src, N));
}

// A C enum or bool from the wire (or from a careless caller) may hold any bit pattern; loading it
// as the enum or bool type would be undefined, so read the bytes.
template <class E>
std::int32_t raw_enum(const E& e) {
  static_assert(std::is_enum_v<E> && sizeof(E) == sizeof(std::int32_t));
  std::int32_t v;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

bool raw_bool(const bool& b) {
  unsigned char v;
  std::memcpy(&v, &b, 1);
  return v != 0;
}

template <class Seq>
void borrow(Seq& seq, const void* data, std::size_t n) {
  using Elem = std::remove_pointer_t<decltype(seq._buffer)>;
  seq._maximum = static_cast<std::uint32_t>(n);
  seq._length = static_cast<std::uint32_t>(n);
  seq._buffer = static_cast<Elem*>(const_cast<void*>(data));
  seq._release = false;
}

void grid_to_c(const OccupancyGridMsg& g, rstar_OccupancyGrid& out) {
  if (g.data.size() > kMaxOccupancyCells) {
    throw std::length_error("occupancy has " + std::to_string(g.data.size()) +
                            " values; the wire allows " + std::to_string(kMaxOccupancyCells));
  }
  out.width = g.width;
  out.height = g.height;
  out.resolution = g.resolution;
  out.origin = {g.origin_x, g.origin_y, g.origin_yaw};
  out.occupied_threshold = g.occupied_threshold;
  out.unknown_is_free = g.unknown_is_free;
  borrow(out.data, g.data.data(), g.data.size());
}

Validation grid_from_c(const rstar_OccupancyGrid& in, OccupancyGridMsg& out) {
  out.width = in.width;
  out.height = in.height;
  out.resolution = in.resolution;
  out.origin_x = in.origin.x;
  out.origin_y = in.origin.y;
  out.origin_yaw = in.origin.yaw;
  out.occupied_threshold = in.occupied_threshold;
  out.unknown_is_free = raw_bool(in.unknown_is_free);
  const std::uint32_t n = in.data._length;
  if (n > kMaxOccupancyCells) {
    return Validation::fail(StatusCode::grid_too_large, "occupancy has " + std::to_string(n) +
                                                            " values; the wire allows " +
                                                            std::to_string(kMaxOccupancyCells));
  }
  if (n > 0 && in.data._buffer == nullptr) {
    return Validation::fail(StatusCode::malformed,
                            "occupancy claims " + std::to_string(n) + " values but carries none");
  }
  out.data.assign(in.data._buffer, in.data._buffer + n);
  return {};
}

rstar_Algorithm to_c(core::Algorithm a) {
  switch (a) {
    case core::Algorithm::astar:
      return rstar_ALGORITHM_ASTAR;
    case core::Algorithm::wastar:
      return rstar_ALGORITHM_WASTAR;
    case core::Algorithm::rstar:
      break;
  }
  return rstar_ALGORITHM_RSTAR;
}

rstar_RStarVariant to_c(core::RStarVariant v) {
  return v == core::RStarVariant::paper ? rstar_VARIANT_PAPER : rstar_VARIANT_TAIL_SAFE;
}

void copy_guid(const Guid& from, rstar_Guid& to) {
  std::memcpy(to, from.data(), sizeof(rstar_Guid));
}
void copy_guid(const rstar_Guid& from, Guid& to) {
  std::memcpy(to.data(), from, sizeof(rstar_Guid));
}

}  // namespace

// ---- Messages to C ------------------------------------------------------------------------------

void to_c(const PlanRequestMsg& msg, rstar_PlanRequest& out) {
  copy_guid(msg.client_id, out.client_id);
  out.request_id = msg.request_id;
  if (const auto* g = std::get_if<OccupancyGridMsg>(&msg.grid)) {
    out.grid._d = rstar_GRID_INLINE;
    grid_to_c(*g, out.grid._u.grid);
  } else {
    const auto& ref = std::get<MapRefMsg>(msg.grid);
    out.grid._d = rstar_GRID_REFERENCE;
    copy_string(out.grid._u.map_ref.map_id, ref.map_id, "map id");
    out.grid._u.map_ref.version = ref.version;
  }
  out.start = {msg.start.x, msg.start.y};
  out.goal = {msg.goal.x, msg.goal.y};
  out.algorithm = to_c(msg.algorithm);
  out.weight = msg.weight;
  out.k = msg.k;
  out.delta = msg.delta;
  out.m = msg.m;
  out.variant = to_c(msg.variant);
  out.seed = msg.seed;
  out.costs = {msg.costs.octile, msg.costs.straight, msg.costs.diagonal};
  out.corner_cutting = msg.diagonal == core::DiagonalRule::corner_cutting;
  out.timeout_ms = msg.timeout_ms;
  out.use_poses = msg.use_poses;
  out.start_pose = {msg.start_pose.x, msg.start_pose.y, msg.start_pose.yaw};
  out.goal_pose = {msg.goal_pose.x, msg.goal_pose.y, msg.goal_pose.yaw};
  out.robot_radius = msg.robot_radius;
  out.inflation_radius = msg.inflation_radius;
  out.cost_scaling_factor = msg.cost_scaling_factor;
  out.costmap = msg.costmap;
  out.goal_tolerance = msg.goal_tolerance;
  out.smooth = msg.smooth;
}

void to_c(const PlanReplyMsg& msg, rstar_PlanReply& out) {
  if (msg.path.size() > kMaxPathCells) {
    throw std::length_error("path has " + std::to_string(msg.path.size()) +
                            " cells; the wire allows " + std::to_string(kMaxPathCells));
  }
  copy_guid(msg.client_id, out.client_id);
  out.request_id = msg.request_id;
  out.status = static_cast<rstar_StatusCode>(msg.status);
  cut_string(out.message, msg.message);
  borrow(out.path, msg.path.data(), msg.path.size());
  const core::Telemetry& t = msg.telemetry;
  out.telemetry = {t.cells,
                   t.expansions,
                   t.local_searches,
                   t.avoid_labels,
                   t.local_expansions,
                   t.local_peak_cells,
                   t.time_us,
                   t.length,
                   t.cost,
                   t.weight,
                   t.rstar.k,
                   t.rstar.delta,
                   t.rstar.m,
                   t.rstar.radius_cells,
                   t.seed};
  out.queue_wait_us = msg.queue_wait_us;
  copy_string(out.server_id, msg.server_id, "server id");
  out.transit_us = msg.transit_us;
  if (msg.poses.size() > kMaxPathCells) {
    throw std::length_error("reply has " + std::to_string(msg.poses.size()) +
                            " poses; the wire allows " + std::to_string(kMaxPathCells));
  }
  borrow(out.poses, msg.poses.data(), msg.poses.size());
  out.start_used = {msg.start_used.x, msg.start_used.y};
  out.goal_used = {msg.goal_used.x, msg.goal_used.y};
  out.planned_length = msg.planned_length;
  out.smoothing_us = msg.smoothing_us;
  cut_string(out.note, msg.note);
}

void to_c(const CancelMsg& msg, rstar_Cancel& out) {
  copy_guid(msg.client_id, out.client_id);
  out.request_id = msg.request_id;
}

void to_c(const MapMsg& msg, rstar_Map& out) {
  copy_string(out.map_id, msg.map_id, "map id");
  out.version = msg.version;
  grid_to_c(msg.grid, out.grid);
}

void to_c(const ServerStatusMsg& msg, rstar_ServerStatus& out) {
  copy_string(out.server_id, msg.server_id, "server id");
  copy_string(out.host, msg.host, "host name");
  out.pid = msg.pid;
  copy_string(out.version, msg.version, "version");
  out.workers = msg.workers;
  out.queue_depth = msg.queue_depth;
  out.queue_capacity = msg.queue_capacity;
  out.in_flight = msg.in_flight;
  out.served = msg.served;
  out.rejected = msg.rejected;
  out.latency_p50_us = msg.latency_p50_us;
  out.latency_p99_us = msg.latency_p99_us;
  out.max_cells = msg.max_cells;
  out.max_path_cells = msg.max_path_cells;
  copy_string(out.partition, msg.partition, "partition");
  out.clients = msg.clients;
  out.duplicates = msg.duplicates;
  out.abandoned = msg.abandoned;
  out.shed = msg.shed;
  out.reply_failures = msg.reply_failures;
  out.forbidden = msg.forbidden;
  out.maps_refused = msg.maps_refused;
  out.memory_in_use = msg.memory_in_use;
  out.memory_budget = msg.memory_budget;
}

// ---- C to messages ------------------------------------------------------------------------------

Validation from_c(const rstar_PlanRequest& in, PlanRequestMsg& out) {
  copy_guid(in.client_id, out.client_id);
  out.request_id = in.request_id;
  out.start = {in.start.x, in.start.y};
  out.goal = {in.goal.x, in.goal.y};
  out.weight = in.weight;
  out.k = in.k;
  out.delta = in.delta;
  out.m = in.m;
  out.seed = in.seed;
  out.costs = {raw_bool(in.costs.octile), in.costs.straight, in.costs.diagonal};
  out.diagonal = raw_bool(in.corner_cutting) ? core::DiagonalRule::corner_cutting
                                             : core::DiagonalRule::no_corner_cutting;
  out.timeout_ms = in.timeout_ms;
  out.use_poses = raw_bool(in.use_poses);
  out.start_pose = {in.start_pose.x, in.start_pose.y, in.start_pose.yaw};
  out.goal_pose = {in.goal_pose.x, in.goal_pose.y, in.goal_pose.yaw};
  out.robot_radius = in.robot_radius;
  out.inflation_radius = in.inflation_radius;
  out.cost_scaling_factor = in.cost_scaling_factor;
  out.costmap = raw_bool(in.costmap);
  out.goal_tolerance = in.goal_tolerance;
  out.smooth = raw_bool(in.smooth);

  switch (const std::int32_t a = raw_enum(in.algorithm)) {
    case rstar_ALGORITHM_RSTAR:
      out.algorithm = core::Algorithm::rstar;
      break;
    case rstar_ALGORITHM_ASTAR:
      out.algorithm = core::Algorithm::astar;
      break;
    case rstar_ALGORITHM_WASTAR:
      out.algorithm = core::Algorithm::wastar;
      break;
    default:
      return Validation::fail(StatusCode::invalid_params,
                              "algorithm " + std::to_string(a) +
                                  " is not ALGORITHM_RSTAR (0), ALGORITHM_ASTAR (1) or "
                                  "ALGORITHM_WASTAR (2)");
  }
  switch (const std::int32_t v = raw_enum(in.variant)) {
    case rstar_VARIANT_TAIL_SAFE:
      out.variant = core::RStarVariant::tail_safe;
      break;
    case rstar_VARIANT_PAPER:
      out.variant = core::RStarVariant::paper;
      break;
    default:
      return Validation::fail(
          StatusCode::invalid_params,
          "R* variant " + std::to_string(v) + " is not VARIANT_TAIL_SAFE (0) or VARIANT_PAPER (1)");
  }

  switch (const std::int32_t kind = raw_enum(in.grid._d)) {
    case rstar_GRID_INLINE: {
      OccupancyGridMsg grid;
      Validation v = grid_from_c(in.grid._u.grid, grid);
      out.grid = std::move(grid);
      return v;
    }
    case rstar_GRID_REFERENCE:
      out.grid = MapRefMsg{read_string(in.grid._u.map_ref.map_id), in.grid._u.map_ref.version};
      return {};
    default:
      return Validation::fail(StatusCode::malformed,
                              "grid kind " + std::to_string(kind) +
                                  " is neither GRID_INLINE (0) nor GRID_REFERENCE (1)");
  }
}

Validation from_c(const rstar_PlanReply& in, PlanReplyMsg& out) {
  copy_guid(in.client_id, out.client_id);
  out.request_id = in.request_id;
  out.message = read_string(in.message);
  const rstar_Telemetry& t = in.telemetry;
  core::Telemetry& o = out.telemetry;
  o.cells = t.cells;
  o.expansions = t.expansions;
  o.local_searches = t.local_searches;
  o.avoid_labels = t.avoid_labels;
  o.local_expansions = t.local_expansions;
  o.local_peak_cells = t.local_peak_cells;
  o.time_us = t.planning_us;
  o.length = t.length;
  o.cost = t.cost;
  o.weight = t.weight;
  o.rstar.k = t.k;
  o.rstar.delta = t.delta;
  o.rstar.m = t.m;
  o.rstar.radius_cells = t.radius;
  o.rstar.weight = (t.k != 0 || t.delta != 0 || t.m != 0 || t.radius != 0)
                       ? t.weight
                       : core::ResolvedRStarParams{}.weight;
  o.seed = t.seed;
  out.queue_wait_us = in.queue_wait_us;
  out.server_id = read_string(in.server_id);
  out.transit_us = in.transit_us;
  out.start_used = {in.start_used.x, in.start_used.y};
  out.goal_used = {in.goal_used.x, in.goal_used.y};
  out.planned_length = in.planned_length;
  out.smoothing_us = in.smoothing_us;
  out.note = read_string(in.note);

  const std::int32_t status = raw_enum(in.status);
  if (status < rstar_STATUS_OK || status > rstar_STATUS_FORBIDDEN) {
    out.status = StatusCode::internal;
    return Validation::fail(StatusCode::malformed,
                            "reply status " + std::to_string(status) + " is not a StatusCode");
  }
  out.status = static_cast<StatusCode>(status);

  const std::uint32_t n = in.path._length;
  if (n > kMaxPathCells || (n > 0 && in.path._buffer == nullptr)) {
    return Validation::fail(
        StatusCode::malformed,
        "reply path claims " + std::to_string(n) + " cells but carries " +
            (in.path._buffer == nullptr ? "none" : "more than the wire allows"));
  }
  out.path.resize(n);
  // core::Cell is trivially copyable, just not trivial (it has default member values).
  if (n > 0)
    std::memcpy(static_cast<void*>(out.path.data()), in.path._buffer, n * sizeof(rstar_Cell));
  const std::uint32_t poses = in.poses._length;
  if (poses > kMaxPathCells || (poses > 0 && in.poses._buffer == nullptr)) {
    return Validation::fail(
        StatusCode::malformed,
        "reply claims " + std::to_string(poses) + " poses but carries " +
            (in.poses._buffer == nullptr ? "none" : "more than the wire allows"));
  }
  out.poses.resize(poses);
  if (poses > 0) {
    std::memcpy(static_cast<void*>(out.poses.data()), in.poses._buffer,
                poses * sizeof(rstar_Pose2D));
  }
  return {};
}

Validation from_c(const rstar_Cancel& in, CancelMsg& out) {
  copy_guid(in.client_id, out.client_id);
  out.request_id = in.request_id;
  return {};
}

Validation from_c(const rstar_Map& in, MapMsg& out) {
  out.map_id = read_string(in.map_id);
  out.version = in.version;
  return grid_from_c(in.grid, out.grid);
}

Validation from_c(const rstar_ServerStatus& in, ServerStatusMsg& out) {
  out.server_id = read_string(in.server_id);
  out.host = read_string(in.host);
  out.pid = in.pid;
  out.version = read_string(in.version);
  out.workers = in.workers;
  out.queue_depth = in.queue_depth;
  out.queue_capacity = in.queue_capacity;
  out.in_flight = in.in_flight;
  out.served = in.served;
  out.rejected = in.rejected;
  out.latency_p50_us = in.latency_p50_us;
  out.latency_p99_us = in.latency_p99_us;
  out.max_cells = in.max_cells;
  out.max_path_cells = in.max_path_cells;
  out.partition = read_string(in.partition);
  out.clients = in.clients;
  out.duplicates = in.duplicates;
  out.abandoned = in.abandoned;
  out.shed = in.shed;
  out.reply_failures = in.reply_failures;
  out.forbidden = in.forbidden;
  out.maps_refused = in.maps_refused;
  out.memory_in_use = in.memory_in_use;
  out.memory_budget = in.memory_budget;
  return {};
}

}  // namespace rstar::wire
