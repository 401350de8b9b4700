#pragma once
// The wire messages as plain C++ structs: what the server and the clients hold once a sample has
// crossed the boundary. One struct per IDL type in rstar.idl, same fields, same meaning, with
// std::vector / std::string / std::variant in place of bounded sequences, strings and the union;
// where a wire type equals a core type (cells, telemetry, algorithm) the core type is used.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "rstar/core/cost_model.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/map_frame.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/status.hpp"

namespace rstar::wire {

// The bounds of rstar.idl; a message over one cannot be sent.
inline constexpr std::uint32_t kMaxOccupancyCells = 16'777'216;  ///< 4096²
inline constexpr std::uint32_t kMaxPathCells = 1'048'576;
inline constexpr std::size_t kMaxIdLength = 255;   ///< map ids
inline constexpr std::size_t kMaxNameLength = 63;  ///< server ids, versions
inline constexpr std::size_t kMaxHostLength = 255;
inline constexpr std::size_t kMaxMessageLength = 1023;  ///< longer status messages are cut

/// A client's identity: the GUID of its PlanRequest writer.
using Guid = std::array<std::uint8_t, 16>;
/// 32 lowercase hex digits.
std::string to_hex(const Guid& guid);

/// How a request ended: core's planning outcomes 1:1, then the service's codes.
enum class StatusCode : std::uint8_t {
  ok,
  no_path,
  start_invalid,
  goal_invalid,
  timeout,
  cancelled,
  invalid_params,
  busy,            ///< queue full: retry later
  shutting_down,   ///< this server is stopping: retry on another
  unknown_map,     ///< no such map id / version here
  grid_too_large,  ///< over this server's limits
  malformed,       ///< the request contradicts itself; do not retry
  internal,        ///< a server bug
  forbidden,       ///< the client id is not the sender's (answered to the sender); never planned
};
/// "ok", "no_path", ..., "internal".
std::string_view to_string(StatusCode code);
/// True for busy and shutting_down: the same request may succeed later or elsewhere.
bool is_retryable(StatusCode code);
StatusCode to_wire(core::Status status);
/// The planning outcome for the first seven codes; nullopt for the service's codes.
std::optional<core::Status> to_core(StatusCode code);

/// A grid as nav_msgs/OccupancyGrid carries it: row-major values, row 0 first, 0..100 the
/// probability of occupancy in percent, -1 unknown.
struct OccupancyGridMsg {
  std::int32_t width = 0;
  std::int32_t height = 0;
  float resolution = 0;  ///< metres per cell (informational)
  double origin_x = 0;   ///< pose of cell (0,0)'s corner in the map frame (informational)
  double origin_y = 0;
  double origin_yaw = 0;
  /// Blocked when value ≥ this; 1..100, 0 = core's default (65).
  std::int8_t occupied_threshold = 0;
  bool unknown_is_free = false;
  std::vector<std::int8_t> data;

  friend bool operator==(const OccupancyGridMsg&, const OccupancyGridMsg&) = default;
};

/// A Map by id; version 0 = the newest the server holds.
struct MapRefMsg {
  std::string map_id;
  std::uint32_t version = 0;

  friend bool operator==(const MapRefMsg&, const MapRefMsg&) = default;
};

/// Move costs as the wire gives them: octile, or integers straight / diagonal; all zero = paper.
struct CostSpecMsg {
  bool octile = false;
  std::int32_t straight = 0;
  std::int32_t diagonal = 0;

  friend bool operator==(const CostSpecMsg&, const CostSpecMsg&) = default;
};

/// One planning problem (rstar::PlanRequest). Zero / default fields ask for the defaults.
struct PlanRequestMsg {
  Guid client_id{};  ///< RequestWriter fills in its own GUID when this is all zero
  std::uint64_t request_id = 0;
  std::variant<OccupancyGridMsg, MapRefMsg> grid;
  core::Cell start;
  core::Cell goal;
  core::Algorithm algorithm = core::Algorithm::rstar;
  double weight = 0;  ///< 0 = 1 for A*, 3 for WA* and R*
  std::int32_t k = 0;
  double delta = 0;
  std::int64_t m = 0;
  core::RStarVariant variant = core::RStarVariant::tail_safe;
  std::uint64_t seed = 0;
  CostSpecMsg costs;
  core::DiagonalRule diagonal = core::DiagonalRule::no_corner_cutting;
  std::uint32_t timeout_ms = 0;  ///< 0 = the server's default
  // Robot-ready plans (issue 16); all zero = a plan between the cells, as before. Poses are in
  // the map frame (metres, radians) through the grid's origin and resolution.
  bool use_poses = false;  ///< plan between the poses; start and goal are ignored
  core::Pose2D start_pose;
  core::Pose2D goal_pose;          ///< its yaw becomes the last reply pose's
  double robot_radius = 0;         ///< metres; 0 = a point
  double inflation_radius = 0;     ///< metres; 0 = no inflation cost
  double cost_scaling_factor = 0;  ///< per metre
  bool costmap = false;            ///< values between free and the threshold are costs
  double goal_tolerance = 0;       ///< metres
  bool smooth = false;             ///< line-of-sight shortcuts after planning

  friend bool operator==(const PlanRequestMsg&, const PlanRequestMsg&) = default;
};

/// Stop a queued or running request (rstar::Cancel).
struct CancelMsg {
  Guid client_id{};
  std::uint64_t request_id = 0;

  friend bool operator==(const CancelMsg&, const CancelMsg&) = default;
};

/// The answer to one request (rstar::PlanReply).
struct PlanReplyMsg {
  Guid client_id{};
  std::uint64_t request_id = 0;
  StatusCode status = StatusCode::ok;
  std::string message;           ///< for a person; cut to kMaxMessageLength on the wire
  std::vector<core::Cell> path;  ///< start to goal; empty unless ok
  /// The wire carries one weight: telemetry.rstar.weight is set from telemetry.weight when the
  /// R* parameters are non-zero, and left at its default otherwise.
  core::Telemetry telemetry;
  std::int64_t queue_wait_us = 0;
  std::string server_id;
  /// The request's source timestamp to its arrival at the server (two hosts' clocks: only as
  /// good as their synchronisation); -1 when DDS gave no timestamp.
  std::int64_t transit_us = 0;
  // Robot-ready plans (an older server's reply leaves them empty / zero):
  /// One per path cell, map frame, each with its segment's yaw; empty unless ok and the grid's
  /// resolution > 0.
  std::vector<core::Pose2D> poses;
  core::Cell start_used;  ///< the cells actually planned between
  core::Cell goal_used;
  double planned_length = 0;      ///< the planner's length before smoothing
  std::int64_t smoothing_us = 0;  ///< not part of telemetry.time_us
  std::string note;  ///< what the server chose (a moved goal, a start led out of the band)
};

/// A map servers hold so that requests can name it (rstar::Map, keyed by map_id).
struct MapMsg {
  std::string map_id;
  std::uint32_t version = 0;  ///< ≥ 1, increases with every change
  OccupancyGridMsg grid;

  friend bool operator==(const MapMsg&, const MapMsg&) = default;
};

/// A server's health and limits (rstar::ServerStatus, keyed by server_id).
struct ServerStatusMsg {
  std::string server_id;
  std::string host;
  std::uint32_t pid = 0;
  std::string version;
  std::uint32_t workers = 0;
  std::uint32_t queue_depth = 0;
  std::uint32_t queue_capacity = 0;
  std::uint32_t in_flight = 0;
  std::uint64_t served = 0;
  std::uint64_t rejected = 0;
  std::uint64_t latency_p50_us = 0;
  std::uint64_t latency_p99_us = 0;
  std::uint64_t max_cells = 0;
  std::uint32_t max_path_cells = 0;
  /// The server's own request partition: a request written there reaches this server alone.
  std::string partition;
  std::uint32_t clients = 0;     ///< clients with work queued or running
  std::uint64_t duplicates = 0;  ///< requests ignored as already held (same client + request id)
  std::uint64_t abandoned = 0;   ///< queued requests dropped because their client went away
  /// Requests dropped unanswered while the server already held its limit of replies waiting to
  /// be written (a client that does not take its replies holds the reply writer back).
  std::uint64_t shed = 0;
  std::uint64_t reply_failures = 0;  ///< replies DDS did not accept (client gone, write timed out)
  std::uint64_t forbidden = 0;       ///< requests and cancels whose client id was not the sender's
  std::uint64_t maps_refused = 0;    ///< map samples refused (another participant's id, a quota)
  std::uint64_t memory_in_use = 0;   ///< bytes committed: held maps, held grids, workspaces
  std::uint64_t memory_budget = 0;   ///< beyond it requests are answered busy

  friend bool operator==(const ServerStatusMsg&, const ServerStatusMsg&) = default;
};

/// The outcome of checking a message: ok, or the wire code to answer with and a message a person
/// can act on.
struct Validation {
  StatusCode code = StatusCode::ok;
  std::string message;

  bool ok() const { return code == StatusCode::ok; }
  static Validation fail(StatusCode code, std::string message) {
    return {code, std::move(message)};
  }
};

/// A value, or the Validation that says why there is none.
template <class T>
class Checked {
 public:
  Checked(T value) : value_(std::move(value)) {}                 // NOLINT: implicit by design
  Checked(Validation problem) : problem_(std::move(problem)) {}  // NOLINT: implicit by design

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  /// Precondition: ok().
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  /// Why there is no value; code ok when there is one.
  const Validation& problem() const { return problem_; }

 private:
  std::optional<T> value_;
  Validation problem_;
};

}  // namespace rstar::wire
