#pragma once
// The client's side of the boundary: its public types to the wire messages and back, once.

#include <cstdint>

#include "rstar/client/request.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::client::detail {

/// client::Status for a wire code (the first thirteen agree value for value).
Status from_wire(wire::StatusCode code);

/// The grid source as the wire carries it. An inline grid is copied (the occupancy values of a
/// core grid are computed row by row).
std::variant<wire::OccupancyGridMsg, wire::MapRefMsg> to_wire_grid(const GridSource& grid);
wire::OccupancyGridMsg to_wire(const OccupancyGrid& grid);
/// The request's robot members into msg, and for a core::Grid source its placement
/// (Request::grid_resolution, grid_origin) into msg's inline grid.
void add_robot(const Request& request, wire::PlanRequestMsg& msg);

/// Why the wire could not carry this grid source, or empty: a grid over the wire's cell bound is
/// grid_too_large, values that disagree with the size or a bad map id malformed.
struct Refusal {
  Status status = Status::ok;
  std::string message;
};
Refusal check_sendable(const GridSource& grid);

/// A reply's fields as a Result (latency is the caller's to fill).
Result to_result(wire::PlanReplyMsg&& reply);

ServerInfo to_server_info(const wire::ServerStatusMsg& status, std::int64_t source_time_ns);

}  // namespace rstar::client::detail
