#pragma once
// What a client asks the planning service and what it gets back: a core::Query with its grid
// (inline or a map the servers hold), and a result with the service's status, the path, the
// planner's telemetry and the client's own latency figure. Plain C++: no DDS type, no wire type.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "rstar/core/grid.hpp"
#include "rstar/core/map_frame.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/status.hpp"

namespace rstar::client {

/// How a request ended. The first seven are core's planning outcomes (1:1 with core::Status);
/// then the service's answers, chosen by what to do next; then the two the client decides alone.
enum class Status : std::uint8_t {
  ok,
  no_path,
  start_invalid,
  goal_invalid,
  timeout,         ///< the planning budget ran out
  cancelled,       ///< a cancel arrived, the server stopped the request, or the client went away
  invalid_params,  ///< algorithm, weight, K, delta, m, costs or threshold out of range
  busy,            ///< the server's queue is full: retry later
  shutting_down,   ///< the server is stopping: retry on another
  unknown_map,     ///< no map with that id / version on the server
  grid_too_large,  ///< over the server's or the wire's limits
  malformed,       ///< the request contradicts itself (sizes, values): do not retry
  internal,        ///< a bug in the server or the client; the message says what
  no_server,       ///< no server was reachable before the deadline; nothing was sent
  lost,            ///< sent, but no reply came before the deadline
  /// the server it was sent to went away (liveliness lost, status disposed) and no other live
  /// server could take it before the deadline
  server_lost,
  /// the server refused to act: the request's client id is not its sender's (a request written
  /// by hand with another participant's id); never retried
  forbidden,
};

/// "ok", "no_path", ..., "no_server", "lost", "server_lost", "forbidden".
std::string_view to_string(Status status);
/// The planning outcome for the first seven statuses; nullopt for the service's and the client's.
std::optional<core::Status> to_core(Status status);
/// busy, shutting_down, no_server, lost and server_lost: the same request may succeed later or
/// elsewhere.
bool is_retryable(Status status);

/// An occupancy grid as nav_msgs/OccupancyGrid carries it: row-major values, row 0 first,
/// 0..100 the probability of occupancy in percent, -1 unknown. Planning is in cells; resolution
/// and origin place the grid in the map frame for pose requests and the reply's poses (row 0 at
/// the origin, rows along the origin's +y: a map_server image's rows go the other way, flip them).
struct OccupancyGrid {
  std::int32_t width = 0;
  std::int32_t height = 0;
  float resolution = 0;  ///< metres per cell
  double origin_x = 0;   ///< pose of cell (0,0)'s corner in the map frame
  double origin_y = 0;
  double origin_yaw = 0;
  /// A cell is blocked when its value is ≥ this; 1..100, 0 = the server's default (65).
  std::int8_t occupied_threshold = 0;
  bool unknown_is_free = false;
  std::vector<std::int8_t> data;  ///< width × height values
};

/// The occupancy values of a core grid: 0 free, 100 blocked.
OccupancyGrid to_occupancy(const core::Grid& grid);

/// A map the servers hold, by id; version 0 = the newest they have.
struct MapRef {
  std::string id;
  std::uint32_t version = 0;
};

/// Where a request's grid comes from: carried inline (as a core grid or as occupancy values), or a
/// map published earlier (Client::publish_map, or any other publisher of the map topic).
using GridSource = std::variant<core::Grid, OccupancyGrid, MapRef>;

/// What a robot asks beyond a plan between two cells (issue 16; PlanRequest's robot members).
/// All zero = a plan between query.start and query.goal, as before. Metric members need the
/// grid's resolution (OccupancyGrid::resolution, Request::grid_resolution or the Map's).
struct RobotOptions {
  /// Plan between start_pose and goal_pose (map frame, metres / radians, through the grid's
  /// origin and resolution); query.start and query.goal are then ignored.
  bool use_poses = false;
  core::Pose2D start_pose;
  core::Pose2D goal_pose;          ///< its yaw becomes the last reply pose's
  double robot_radius = 0;         ///< metres; 0 = a point
  double inflation_radius = 0;     ///< metres; 0 = no inflation cost
  double cost_scaling_factor = 0;  ///< per metre
  bool costmap = false;            ///< occupancy between free and the threshold are traversal costs
  double goal_tolerance = 0;       ///< metres: a blocked goal may move to a free cell this close
  bool smooth = false;             ///< line-of-sight shortcuts after planning
};

/// One planning problem.
struct Request {
  /// Start, goal, algorithm and parameters. record_states is not carried.
  core::Query query;
  GridSource grid;
  /// The server's planning budget, counted from when the server takes the request (so its queue
  /// wait counts); 0 = the server's default. This is not how long the client waits: see
  /// Client::plan.
  std::chrono::milliseconds planning_timeout{0};
  /// 0: the client numbers the request. Otherwise an id from Client::new_request_id(), so that
  /// the caller can cancel the request while it is in flight.
  std::uint64_t id = 0;
  RobotOptions robot;
  /// For a grid given as a core::Grid (which has no placement): metres per cell (0 = none) and
  /// the pose of cell (0,0)'s outer corner, row 0 at the origin. An OccupancyGrid carries its
  /// own; a Map the servers hold, the Map's.
  double grid_resolution = 0;
  core::Pose2D grid_origin;
};

/// How a request ended, and what came back with it.
struct Result {
  Status status = Status::internal;
  /// For a person; empty when ok.
  std::string message;
  std::uint64_t request_id = 0;
  /// Start to goal, consecutive cells 8-adjacent; empty unless ok.
  std::vector<core::Cell> path;
  /// As the server's planner measured it (time_us is its planning time). The wire carries one
  /// weight: telemetry.rstar.weight equals telemetry.weight for R* and keeps its default otherwise.
  /// For a request refused before any search (start_invalid, goal_invalid, invalid_params) it
  /// holds the seed and weight asked for, as core::Engine reports them.
  core::Telemetry telemetry;
  /// Time the request waited in the server's queue before planning started.
  std::chrono::microseconds queue_wait{0};
  /// The server that answered; empty when none did.
  std::string server_id;
  /// From the call that submitted the request to the moment its reply was taken, on this
  /// client's steady clock: the service's latency as the caller sees it.
  std::chrono::microseconds latency{0};
  /// How often the request was re-sent (same ids) to another server because the one it was
  /// sent to went away: 0 when the first server answered.
  std::uint32_t failovers = 0;
  /// The request's time in transit, from its source timestamp (this client's clock) to its
  /// arrival at the server (the server's clock): only as exact as the two clocks agree; -1 when
  /// the server could not tell, 0 from a server that predates it. A large inline grid shows here.
  std::chrono::microseconds transit{0};
  // Robot-ready plans (empty / zero from a server that predates them):
  /// One per path cell, map frame, with the yaw of its segment; empty unless ok and the grid has
  /// a resolution.
  std::vector<core::Pose2D> poses;
  core::Cell start_used;  ///< the cells the server planned between
  core::Cell goal_used;
  double planned_length = 0;  ///< the planner's length before smoothing (cells)
  std::chrono::microseconds smoothing{0};
  std::string note;  ///< what the server chose for the robot (a moved goal, a start led out)

  bool ok() const { return status == Status::ok; }
};

/// A running server as its latest ServerStatus describes it.
struct ServerInfo {
  std::string id;
  std::string host;
  std::uint32_t pid = 0;
  std::string version;
  std::uint32_t workers = 0;
  std::uint32_t queue_depth = 0;     ///< requests waiting
  std::uint32_t queue_capacity = 0;  ///< BUSY beyond this
  std::uint32_t in_flight = 0;       ///< requests being planned
  std::uint64_t served = 0;          ///< replies sent since start
  std::uint64_t rejected = 0;        ///< replies other than planning outcomes since start
  std::uint64_t latency_p50_us = 0;  ///< request arrival to reply, over the server's last window
  std::uint64_t latency_p99_us = 0;
  std::uint64_t max_cells = 0;  ///< largest width × height accepted
  std::uint32_t max_path_cells = 0;
  /// The server's own request partition (empty for a server that predates scale-out).
  std::string partition;
  std::uint32_t clients = 0;     ///< clients with work queued or running there
  std::uint64_t duplicates = 0;  ///< requests it ignored as already held
  std::uint64_t abandoned = 0;   ///< queued requests it dropped because their client went away
  /// Requests it dropped unanswered because its limit of replies waiting to be written was
  /// reached (a client that does not take its replies holds every reply back); 0 on a healthy
  /// server, and on one that predates this field.
  std::uint64_t shed = 0;
  std::uint64_t reply_failures = 0;  ///< replies DDS did not accept (client gone, write timed out)
  /// Requests and cancels it refused because their client id was not their sender's.
  std::uint64_t forbidden = 0;
  /// Map samples it refused: an id another live participant published first, or over the
  /// per-client quota.
  std::uint64_t maps_refused = 0;
  std::uint64_t memory_in_use = 0;  ///< bytes committed to maps, held grids and workspaces
  std::uint64_t memory_budget = 0;  ///< its --max-memory; 0 from a server that predates it
  /// When the server wrote this status, by its clock (ns since the Unix epoch).
  std::int64_t updated_ns = 0;
};

}  // namespace rstar::client
