// The robot's footprint on a grid, built and kept. See footprint.hpp.

#include "footprint.hpp"

#include <algorithm>
#include <utility>

namespace rstar::server {

FootprintSpec footprint_spec(const wire::RobotRequest& robot) {
  FootprintSpec s;
  const double res = robot.placement.resolution;
  if (!(res > 0)) return s;  // to_robot refuses metric members without a resolution
  s.radius_cells = robot.robot_radius / res;
  s.inflation_cells = robot.inflation_radius / res;
  s.scaling_per_cell = robot.cost_scaling_factor * res;
  return s;
}

Footprint build_footprint(const std::shared_ptr<const core::Grid>& grid, const FootprintSpec& spec,
                          const core::CellCosts* values) {
  Footprint f;
  if (!spec.any()) {
    f.inflated = grid;
    return f;
  }
  const core::DistanceField field = core::distance_field(*grid);
  if (spec.radius_cells > 0) {
    f.inflated = std::make_shared<const core::Grid>(core::inflate(field, spec.radius_cells));
    f.bytes += f.inflated->padded_size();
  } else {
    f.inflated = grid;
  }
  if (spec.has_costs()) {
    core::CellCosts costs = core::inflation_costs(field, spec.radius_cells, spec.inflation_cells,
                                                  spec.scaling_per_cell);
    if (spec.raised_to_values && values != nullptr && !values->empty()) costs.raise_to(*values);
    f.costs = std::make_shared<const core::CellCosts>(std::move(costs));
    f.bytes += core::cell_costs_bytes(grid->width(), grid->height());
  }
  return f;
}

std::size_t footprint_bytes(std::int32_t width, std::int32_t height, const FootprintSpec& spec) {
  if (!spec.any()) return 0;
  return core::inflate_bytes(width, height) +
         (spec.has_costs() ? core::cell_costs_bytes(width, height) : 0);
}

void FootprintCache::drop_expired() const {
  const auto gone = [](const Entry& e) { return e.grid.expired(); };
  for (const Entry& e : entries_)
    if (gone(e)) bytes_ -= e.footprint.bytes;
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), gone), entries_.end());
}

Footprint FootprintCache::get(const std::shared_ptr<const core::Grid>& grid,
                              const FootprintSpec& spec, const core::CellCosts* values) {
  {
    std::lock_guard lock(mutex_);
    drop_expired();
    for (Entry& e : entries_) {
      if (e.key == grid.get() && e.spec == spec) {
        e.last_used = ++clock_;
        ++reused_;
        return e.footprint;
      }
    }
  }
  Footprint built = build_footprint(grid, spec, values);  // outside the lock: O(cells)
  std::lock_guard lock(mutex_);
  ++built_;
  drop_expired();
  for (const Entry& e : entries_)
    if (e.key == grid.get() && e.spec == spec) return e.footprint;  // another worker kept one
  if (built.bytes > kMaxBytes) return built;
  while (!entries_.empty() &&
         (entries_.size() >= kMaxEntries || bytes_ + built.bytes > kMaxBytes)) {
    const auto oldest =
        std::min_element(entries_.begin(), entries_.end(),
                         [](const Entry& a, const Entry& b) { return a.last_used < b.last_used; });
    bytes_ -= oldest->footprint.bytes;
    entries_.erase(oldest);
  }
  entries_.push_back({grid, grid.get(), spec, built, ++clock_});
  bytes_ += built.bytes;
  return built;
}

std::size_t FootprintCache::bytes() const {
  std::lock_guard lock(mutex_);
  drop_expired();
  return bytes_;
}

std::uint64_t FootprintCache::built() const {
  std::lock_guard lock(mutex_);
  return built_;
}

std::uint64_t FootprintCache::reused() const {
  std::lock_guard lock(mutex_);
  return reused_;
}

}  // namespace rstar::server
