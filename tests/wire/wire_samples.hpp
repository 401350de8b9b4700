#pragma once
// Sample messages with every field away from its default, shared by the wire tests and the echo
// peer process (which does not link GoogleTest).

#include <cstdint>

#include "rstar/core/rng.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::wire::test {

/// Values -1..100 from a seeded generator: every occupancy value occurs.
inline OccupancyGridMsg random_grid(std::int32_t width, std::int32_t height, std::uint64_t seed) {
  core::Rng rng(seed);
  OccupancyGridMsg g;
  g.width = width;
  g.height = height;
  g.resolution = 0.05f;
  g.origin_x = -12.5;
  g.origin_y = 3.25;
  g.origin_yaw = 0.5;
  g.occupied_threshold = 70;
  g.unknown_is_free = true;
  g.data.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (auto& v : g.data)
    v = static_cast<std::int8_t>(static_cast<int>(rng.below(102)) - 1);
  return g;
}

/// A request with every field away from its default.
inline PlanRequestMsg full_request(std::int32_t side = 501) {
  PlanRequestMsg r;
  for (std::size_t i = 0; i < r.client_id.size(); ++i)
    r.client_id[i] = static_cast<std::uint8_t>(i + 1);
  r.request_id = 0x1234'5678'9ABC'DEF0ull;
  r.grid = random_grid(side, side, 42);
  r.start = {3, side - 4};
  r.goal = {side - 2, 1};
  r.algorithm = core::Algorithm::wastar;
  r.weight = 2.5;
  r.k = 17;
  r.delta = 123.5;
  r.m = 4242;
  r.variant = core::RStarVariant::paper;
  r.seed = 0xFEED'FACE'CAFE'BEEFull;
  r.costs = {false, 7, 9};
  r.diagonal = core::DiagonalRule::corner_cutting;
  r.timeout_ms = 2500;
  r.use_poses = true;
  r.start_pose = {1.25, -2.5, 0.75};
  r.goal_pose = {3.5, 4.125, -1.5};
  r.robot_radius = 0.3;
  r.inflation_radius = 0.55;
  r.cost_scaling_factor = 3.0;
  r.costmap = true;
  r.goal_tolerance = 0.2;
  r.smooth = true;
  return r;
}

/// A reply with every field away from its default.
inline PlanReplyMsg full_reply(const Guid& client, std::uint64_t request_id, std::size_t path_len) {
  PlanReplyMsg r;
  r.client_id = client;
  r.request_id = request_id;
  r.status = StatusCode::timeout;
  r.message = "budget of 2500 ms ran out";
  for (std::size_t i = 0; i < path_len; ++i) {
    r.path.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(2 * i + 1)});
  }
  core::Telemetry& t = r.telemetry;
  t.cells = 1;
  t.expansions = 2;
  t.local_searches = 3;
  t.avoid_labels = 4;
  t.local_expansions = 5;
  t.local_peak_cells = 6;
  t.time_us = 7;
  t.cost = 8.5;
  t.length = 9.25;
  t.weight = 3.5;
  t.rstar = {11, 12, 13, 14, 3.5};
  t.seed = 15;
  r.queue_wait_us = 16;
  r.server_id = "server-a";
  for (std::size_t i = 0; i < path_len; ++i) {
    r.poses.push_back({0.5 * static_cast<double>(i), -0.25 * static_cast<double>(i), 0.1});
  }
  r.start_used = {17, 18};
  r.goal_used = {19, 20};
  r.planned_length = 21.5;
  r.smoothing_us = 22;
  r.note = "goal moved";
  return r;
}

}  // namespace rstar::wire::test
