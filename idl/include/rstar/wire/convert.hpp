#pragma once
// Conversions between the wire messages (messages.hpp) and core's types, with the checks a
// server needs before it plans: a hostile message yields a Validation with the wire code to answer
// with, never a crash or an exception. (The conversions between the generated C structs and the
// messages are inside the wire library; nothing outside it sees a C sample.)

#include <cstdint>
#include <functional>
#include <memory>
#include <utility>

#include "rstar/core/costmap.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/core/map_frame.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::wire {

/// What a server accepts; ServerStatus advertises the same numbers.
struct Limits {
  std::uint64_t max_cells = kMaxOccupancyCells;  ///< width × height
  std::uint32_t max_path_cells = kMaxPathCells;
};

// ---- Server side: messages to core ----------------------------------------------------------

/// The grid as a core Grid. malformed: a non-positive width or height, data.size() ≠ width ×
/// height, or a value outside -1..100 (the message names the first such cell); grid_too_large:
/// a side over core::Grid::kMaxSide or width × height over limits.max_cells; invalid_params: an
/// occupied_threshold outside 0..100.
Checked<core::Grid> to_grid(const OccupancyGridMsg& msg, const Limits& limits = {});

/// The request's planning parameters as a core Query (the grid is not looked at).
/// invalid_params: a weight or delta that is not finite or negative, a negative K or m, a cost
/// spec outside 1 ≤ straight ≤ diagonal ≤ 2·straight, diagonal ≤ 10⁶. Ranges that depend on the
/// algorithm are core::validate's (see validate below).
Checked<core::Query> to_query(const PlanRequestMsg& msg);

/// core::validate() with its outcome as a wire code: start_invalid, goal_invalid, invalid_params,
/// or ok.
Validation validate(const core::Grid& grid, const core::Query& query);
/// core::validate_parameters() the same way: everything but the start and goal cells.
Validation validate_parameters(const core::Grid& grid, const core::Query& query);

/// Where a grid lies in the map frame (OccupancyGrid's resolution and origin); resolution 0 =
/// unknown (no poses).
struct GridPlacement {
  double resolution = 0;
  core::Pose2D origin;
  friend bool operator==(const GridPlacement&, const GridPlacement&) = default;
};
GridPlacement placement_of(const OccupancyGridMsg& grid);

/// The costs a grid's occupancy values carry, for costmap mode: core::costs_from_occupancy with
/// the grid's threshold (a value v with 0 < v < threshold costs 1..252, linearly; an unknown cell
/// of a grid whose unknown cells are free costs 252). Null when no value lies strictly between
/// free and the threshold and no unknown cell is free: such a grid costs nothing beyond its
/// obstacles. For a message to_grid accepted (throws std::invalid_argument otherwise). O(cells);
/// the layer holds core::cell_costs_bytes(width, height).
std::shared_ptr<const core::CellCosts> occupancy_costs(const OccupancyGridMsg& msg);

/// A grid the server holds, with its placement and the costs its values carry (null: none).
struct HeldGrid {
  HeldGrid(std::shared_ptr<const core::Grid> g = nullptr,  // NOLINT: implicit by design
           GridPlacement p = {}, std::shared_ptr<const core::CellCosts> c = nullptr)
      : grid(std::move(g)), placement(p), costs(std::move(c)) {}
  std::shared_ptr<const core::Grid> grid;
  GridPlacement placement;
  std::shared_ptr<const core::CellCosts> costs;
};

/// The server's map store: the grid a reference names, or a null grid when it has none.
using MapLookup = std::function<HeldGrid(const MapRefMsg&)>;

/// The bounds of a request's metric members: radius, inflation and tolerance at most this many
/// cells of the grid's resolution; the cost scaling factor at most kMaxCostScaling per metre.
inline constexpr double kMaxRadiusCells = 1000;
inline constexpr double kMaxCostScaling = 1e6;

/// A request's robot-ready members (issue 16), checked; all zero = a plan between the cells.
struct RobotRequest {
  bool use_poses = false;
  core::Pose2D start_pose;
  core::Pose2D goal_pose;
  double robot_radius = 0;  ///< metres
  double inflation_radius = 0;
  double cost_scaling_factor = 0;
  bool costmap = false;
  double goal_tolerance = 0;  ///< metres
  bool smooth = false;
  GridPlacement placement;  ///< the grid's (inline, or the held Map's)

  /// True when the server chooses the cells planned between (poses, a goal tolerance): the
  /// request's cells are then not checked before planning.
  bool chooses_endpoints() const { return use_poses || goal_tolerance > 0; }
  /// True when any member asks for more than a plan between the cells.
  bool any() const {
    return chooses_endpoints() || robot_radius > 0 || inflation_radius > 0 || costmap || smooth;
  }
};

/// The robot members of a request, checked against the grid's placement. malformed: a pose or
/// metric member that is not finite; invalid_params: a negative radius, inflation, scaling or
/// tolerance, one over its bound (kMaxRadiusCells cells, kMaxCostScaling), or poses / a metric
/// member > 0 on a grid whose resolution is not > 0.
Checked<RobotRequest> to_robot(const PlanRequestMsg& msg, const GridPlacement& placement);

/// A request made ready to plan: its grid (inline: to_grid; by reference: lookup, unknown_map
/// when it finds nothing or there is no lookup), to_query, to_robot and validate, in that order;
/// the first problem wins. When robot.chooses_endpoints(), only validate_parameters: the cells
/// are checked by Engine::plan once the server has chosen them.
struct PlanJob {
  std::shared_ptr<const core::Grid> grid;
  core::Query query;
  RobotRequest robot;
  /// With robot.costmap: the costs of the grid's values (occupancy_costs; a held map's kept
  /// with it); null otherwise, or when the values carry none.
  std::shared_ptr<const core::CellCosts> occupancy_costs;
};
Checked<PlanJob> to_job(const PlanRequestMsg& msg, const Limits& limits = {},
                        const MapLookup& lookup = {});

/// The reply to a request: its ids, the result's status, message, path and telemetry. A path over
/// limits.max_path_cells is not sent: the reply says grid_too_large and why.
PlanReplyMsg to_reply(const PlanRequestMsg& request, core::PlanResult result,
                      const Limits& limits = {});
/// A reply that carries no plan (busy, malformed, ...).
PlanReplyMsg to_reply(const Guid& client_id, std::uint64_t request_id, const Validation& problem);

// ---- Client side: core to messages ----------------------------------------------------------

/// The grid as occupancy values: 0 free, 100 blocked, threshold 0 (the default).
OccupancyGridMsg to_occupancy(const core::Grid& grid);

/// A request for the query on the given grid source; client_id is left zero (RequestWriter fills
/// it in); the robot members are left zero (the caller sets them). Throws std::invalid_argument for
/// a cost model the wire cannot carry (a scale other than 1 unless octile, or costs beyond int32).
/// record_states is not carried.
PlanRequestMsg to_request(const core::Query& query, std::variant<OccupancyGridMsg, MapRefMsg> grid,
                          std::uint64_t request_id, std::uint32_t timeout_ms = 0);

}  // namespace rstar::wire
