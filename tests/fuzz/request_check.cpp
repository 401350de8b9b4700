#include "request_check.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <iterator>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "c_convert.hpp"
#include "fuzz_support.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::fuzz {
namespace {

using wire::StatusCode;

/// The map every reference that names it ("stored", version 0 or 1) resolves to: 8 x 8 with a wall.
std::shared_ptr<const core::Grid> stored_map() {
  static const auto grid = [] {
    auto g = std::make_shared<core::Grid>(8, 8);
    for (std::int32_t y = 0; y < 7; ++y)
      g->set_blocked({4, y}, true);
    return std::shared_ptr<const core::Grid>(std::move(g));
  }();
  return grid;
}

std::shared_ptr<const core::Grid> lookup(const wire::MapRefMsg& ref) {
  if (ref.map_id == "stored" && ref.version <= 1) return stored_map();
  return nullptr;
}

/// Whether to_grid must accept the grid: an oracle written from convert.hpp's contract.
bool grid_acceptable(const wire::OccupancyGridMsg& g, const wire::Limits& limits) {
  if (g.width < 1 || g.height < 1 || g.width > core::Grid::kMaxSide ||
      g.height > core::Grid::kMaxSide) {
    return false;
  }
  const auto cells = static_cast<std::uint64_t>(g.width) * static_cast<std::uint64_t>(g.height);
  if (cells > limits.max_cells || cells > wire::kMaxOccupancyCells) return false;
  if (g.data.size() != cells || g.occupied_threshold < 0 || g.occupied_threshold > 100) {
    return false;
  }
  for (const std::int8_t v : g.data) {
    if (v < -1 || v > 100) return false;
  }
  return true;
}

/// Plain BFS under the diagonal rule: are a and b connected through free cells?
bool connected(const core::Grid& grid, core::Cell a, core::Cell b, core::DiagonalRule rule) {
  std::vector<std::uint8_t> seen(grid.cell_count(), 0);
  const auto at = [&](core::Cell c) -> std::uint8_t& {
    return seen[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(grid.width()) +
                static_cast<std::size_t>(c.x)];
  };
  std::deque<core::Cell> open{a};
  at(a) = 1;
  while (!open.empty()) {
    const core::Cell c = open.front();
    open.pop_front();
    if (c == b) return true;
    for (std::int32_t dy = -1; dy <= 1; ++dy) {
      for (std::int32_t dx = -1; dx <= 1; ++dx) {
        const core::Cell n{c.x + dx, c.y + dy};
        if ((dx == 0 && dy == 0) || !grid.is_free(n) || at(n) != 0) continue;
        if (dx != 0 && dy != 0) {
          const bool p = grid.is_free({c.x + dx, c.y});
          const bool q = grid.is_free({c.x, c.y + dy});
          if (rule == core::DiagonalRule::no_corner_cutting ? !(p && q) : !(p || q)) continue;
        }
        at(n) = 1;
        open.push_back(n);
      }
    }
  }
  return false;
}

template <class F>
bool same_bits(F a, F b) {
  return std::memcmp(&a, &b, sizeof(F)) == 0;
}

/// operator== except that floating-point fields compare bit for bit (a NaN is the NaN it was).
bool same_request(wire::PlanRequestMsg a, wire::PlanRequestMsg b) {
  // Every double bit for bit (a NaN is not == itself, and the conversions must keep it), then
  // zeroed so that == compares the rest.
  double* const da[] = {&a.weight,
                        &a.delta,
                        &a.start_pose.x,
                        &a.start_pose.y,
                        &a.start_pose.yaw,
                        &a.goal_pose.x,
                        &a.goal_pose.y,
                        &a.goal_pose.yaw,
                        &a.robot_radius,
                        &a.inflation_radius,
                        &a.cost_scaling_factor,
                        &a.goal_tolerance};
  double* const db[] = {&b.weight,
                        &b.delta,
                        &b.start_pose.x,
                        &b.start_pose.y,
                        &b.start_pose.yaw,
                        &b.goal_pose.x,
                        &b.goal_pose.y,
                        &b.goal_pose.yaw,
                        &b.robot_radius,
                        &b.inflation_radius,
                        &b.cost_scaling_factor,
                        &b.goal_tolerance};
  for (std::size_t i = 0; i < std::size(da); ++i) {
    if (!same_bits(*da[i], *db[i])) return false;
    *da[i] = *db[i] = 0;
  }
  auto* ga = std::get_if<wire::OccupancyGridMsg>(&a.grid);
  auto* gb = std::get_if<wire::OccupancyGridMsg>(&b.grid);
  if (ga != nullptr && gb != nullptr) {
    if (!same_bits(ga->resolution, gb->resolution) || !same_bits(ga->origin_x, gb->origin_x) ||
        !same_bits(ga->origin_y, gb->origin_y) || !same_bits(ga->origin_yaw, gb->origin_yaw)) {
      return false;
    }
    ga->resolution = gb->resolution = 0;
    ga->origin_x = gb->origin_x = ga->origin_y = gb->origin_y = 0;
    ga->origin_yaw = gb->origin_yaw = 0;
  }
  return a == b;
}

void check_grid_follows(const core::Grid& grid, const wire::OccupancyGridMsg& g) {
  RSTAR_FUZZ_REQUIRE(grid.width() == g.width && grid.height() == g.height,
                     "the grid is not of the stated size");
  const std::int8_t threshold = g.occupied_threshold == 0 ? std::int8_t{65} : g.occupied_threshold;
  std::size_t i = 0;
  for (std::int32_t y = 0; y < g.height; ++y) {
    for (std::int32_t x = 0; x < g.width; ++x, ++i) {
      const std::int8_t v = g.data[i];
      const bool blocked = v == -1 ? !g.unknown_is_free : v >= threshold;
      RSTAR_FUZZ_REQUIRE(grid.is_blocked({x, y}) == blocked,
                         "cell (" + std::to_string(x) + "," + std::to_string(y) +
                             ") disagrees with its occupancy value");
    }
  }
}

void check_plan(const core::Grid& grid, const core::Query& query) {
  // One engine for all inputs, as a server worker keeps one across requests.
  static core::Engine engine;
  core::Budget budget;
  budget.max_expansions = 20'000;
  const core::PlanResult result = engine.plan(grid, query, budget);
  switch (result.status) {
    case core::Status::ok: {
      const std::string why =
          core::check_path(grid, result.path, query.start, query.goal, query.diagonal);
      RSTAR_FUZZ_REQUIRE(why.empty(), "the planned path is invalid: " + why);
      RSTAR_FUZZ_REQUIRE(std::isfinite(result.telemetry.cost) && result.telemetry.cost >= 0,
                         "path cost not finite");
      break;
    }
    case core::Status::no_path:
      RSTAR_FUZZ_REQUIRE(!connected(grid, query.start, query.goal, query.diagonal),
                         "no_path, but start and goal are connected");
      break;
    case core::Status::timeout:
      break;
    default:
      RSTAR_FUZZ_REQUIRE(false, "a validated query planned to " +
                                    std::string(core::to_string(result.status)) + ": " +
                                    result.message);
  }
}

}  // namespace

void check_sample(const rstar_PlanRequest& sample, const wire::Limits& limits) {
  wire::PlanRequestMsg msg;
  const wire::Validation v = wire::from_c(sample, msg);
  if (!v.ok()) {
    RSTAR_FUZZ_REQUIRE(!v.message.empty(), "a refusal without a message");
    RSTAR_FUZZ_REQUIRE(v.code == StatusCode::invalid_params || v.code == StatusCode::malformed ||
                           v.code == StatusCode::grid_too_large,
                       "from_c refused with " + std::string(wire::to_string(v.code)));
    return;
  }
  // The message goes back to a C sample (borrowing its buffers) and reads back the same. The one
  // exception is documented: an unterminated map id is read to its array's end, one character
  // over the wire's bound, and to_c refuses that.
  const auto* ref = std::get_if<wire::MapRefMsg>(&msg.grid);
  const bool over_bound = ref != nullptr && ref->map_id.size() > wire::kMaxIdLength;
  if (over_bound) {
    RSTAR_FUZZ_REQUIRE(
        ref->map_id.size() == sizeof sample.grid._u.map_ref.map_id &&
            std::memchr(sample.grid._u.map_ref.map_id, '\0', ref->map_id.size()) == nullptr,
        "a map id over its bound from a terminated string");
  } else {
    rstar_PlanRequest back{};
    bool converts = true;
    try {
      wire::to_c(msg, back);
    } catch (const std::length_error&) {
      converts = false;
    }
    RSTAR_FUZZ_REQUIRE(converts, "an accepted sample does not convert back");
    wire::PlanRequestMsg again;
    const wire::Validation v2 = wire::from_c(back, again);
    RSTAR_FUZZ_REQUIRE(v2.ok() && same_request(again, msg),
                       "from_c / to_c / from_c changed the request");
  }
  check_request(msg, limits);
}

void check_request(const wire::PlanRequestMsg& msg, const wire::Limits& limits) {
  const auto job = wire::to_job(msg, limits, lookup);
  const auto* inline_grid = std::get_if<wire::OccupancyGridMsg>(&msg.grid);
  if (!job) {
    const wire::Validation& p = job.problem();
    RSTAR_FUZZ_REQUIRE(p.code != StatusCode::ok && !p.message.empty(),
                       "a refusal without a code or message");
    RSTAR_FUZZ_REQUIRE(p.code != StatusCode::internal, "internal error: " + p.message);
    // A robot member that is not finite is malformed too (wire::to_robot), whatever the grid.
    const bool robot_finite =
        std::isfinite(msg.start_pose.x) && std::isfinite(msg.start_pose.y) &&
        std::isfinite(msg.start_pose.yaw) && std::isfinite(msg.goal_pose.x) &&
        std::isfinite(msg.goal_pose.y) && std::isfinite(msg.goal_pose.yaw) &&
        std::isfinite(msg.robot_radius) && std::isfinite(msg.inflation_radius) &&
        std::isfinite(msg.cost_scaling_factor) && std::isfinite(msg.goal_tolerance);
    if (inline_grid != nullptr && grid_acceptable(*inline_grid, limits)) {
      RSTAR_FUZZ_REQUIRE(p.code != StatusCode::grid_too_large,
                         "a well-formed grid was refused: " + p.message);
      RSTAR_FUZZ_REQUIRE(p.code != StatusCode::malformed || !robot_finite,
                         "a well-formed grid was refused: " + p.message);
    }
    if (inline_grid == nullptr && lookup(std::get<wire::MapRefMsg>(msg.grid)) != nullptr) {
      RSTAR_FUZZ_REQUIRE(p.code != StatusCode::unknown_map, "a stored map was not found");
    }
    return;
  }
  const core::Grid& grid = *job->grid;
  const core::Query& q = job->query;
  if (inline_grid != nullptr) {
    RSTAR_FUZZ_REQUIRE(grid_acceptable(*inline_grid, limits),
                       "a grid outside the contract was accepted");
    check_grid_follows(grid, *inline_grid);
    RSTAR_FUZZ_REQUIRE(grid.cell_count() <= limits.max_cells,
                       "an inline grid over the limits was accepted");
  } else {
    // (The map store applied the limits when the map arrived.)
    RSTAR_FUZZ_REQUIRE(job->grid == lookup(std::get<wire::MapRefMsg>(msg.grid)),
                       "a reference resolved to another map");
  }
  // A request whose endpoints the server chooses (poses, a goal tolerance) is checked on the
  // chosen cells, by Engine::plan in the worker.
  if (!job->robot.chooses_endpoints()) {
    RSTAR_FUZZ_REQUIRE(grid.in_bounds(q.start) && grid.is_free(q.start), "start out or blocked");
    RSTAR_FUZZ_REQUIRE(grid.in_bounds(q.goal) && grid.is_free(q.goal), "goal out or blocked");
  }
  RSTAR_FUZZ_REQUIRE(q.start == msg.start && q.goal == msg.goal && q.algorithm == msg.algorithm &&
                         q.variant == msg.variant && q.seed == msg.seed &&
                         q.diagonal == msg.diagonal,
                     "the query does not carry the request's fields");
  RSTAR_FUZZ_REQUIRE(std::isfinite(q.weight) && (q.weight == 0 || q.weight >= 1),
                     "an accepted weight outside its range");
  if (grid.cell_count() <= 4096 && !job->robot.chooses_endpoints()) check_plan(grid, q);
}

}  // namespace rstar::fuzz
