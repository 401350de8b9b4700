#include "map_store.hpp"

#include <utility>

namespace rstar::server {
namespace {

std::string versioned(const std::string& id, std::uint32_t version) {
  return "'" + id + "' version " + std::to_string(version);
}

}  // namespace

MapStore::Update MapStore::apply(const wire::Received<wire::MapMsg>& sample) {
  const wire::MapMsg& msg = sample.msg;
  Update u;
  if (!sample.alive) {
    const auto it = maps_.find(msg.map_id);
    if (it == maps_.end()) return u;
    if (it->second.grid) --grids_;
    maps_.erase(it);
    count_.store(maps_.size(), std::memory_order_relaxed);
    u.kind = Update::Kind::removed;
    u.message = "map '" + msg.map_id + "' withdrawn";
    return u;
  }
  const auto old = maps_.find(msg.map_id);
  const bool replacing = old != maps_.end();
  if (!replacing && maps_.size() >= kMaxIds) {
    u.kind = Update::Kind::refused;
    u.message = "map " + versioned(msg.map_id, msg.version) + " refused: this server remembers " +
                std::to_string(kMaxIds) + " map ids at most; withdraw maps first";
    return u;
  }
  Entry entry;
  entry.version = msg.version;
  if (!sample.problem.ok()) {
    entry.refused = sample.problem.message;
  } else if (msg.version == 0) {
    entry.refused = "version 0 is not a version (maps start at 1)";
  } else if (grids_ >= kMaxMaps && !(replacing && old->second.grid)) {
    entry.refused = "this server holds " + std::to_string(kMaxMaps) +
                    " maps, its most; withdraw one (Client::withdraw_map) to make room";
  } else if (auto grid = wire::to_grid(msg.grid, limits_); !grid) {
    entry.refused =
        std::string(wire::to_string(grid.problem().code)) + ": " + grid.problem().message;
  } else {
    entry.grid = std::make_shared<const core::Grid>(std::move(grid).value());
  }
  const std::uint32_t old_version = replacing ? old->second.version : 0;
  const bool had_grid = replacing && old->second.grid;
  if (entry.grid) {
    u.kind = replacing ? Update::Kind::replaced : Update::Kind::stored;
    u.message = "map " + versioned(msg.map_id, msg.version) + " (" +
                std::to_string(entry.grid->width()) + " x " + std::to_string(entry.grid->height()) +
                ")" +
                (replacing ? " replaces version " + std::to_string(old_version) : std::string());
  } else {
    u.kind = Update::Kind::refused;
    u.message = "map " + versioned(msg.map_id, msg.version) + " refused: " + entry.refused;
  }
  grids_ += (entry.grid ? 1 : 0);
  grids_ -= (had_grid ? 1 : 0);
  maps_.insert_or_assign(msg.map_id, std::move(entry));
  count_.store(maps_.size(), std::memory_order_relaxed);
  return u;
}

std::shared_ptr<const core::Grid> MapStore::find(const wire::MapRefMsg& ref) const {
  const auto it = maps_.find(ref.map_id);
  if (it == maps_.end()) return nullptr;
  if (ref.version != 0 && ref.version != it->second.version) return nullptr;
  return it->second.grid;
}

std::string MapStore::describe_miss(const wire::MapRefMsg& ref) const {
  const std::string asked =
      ref.version == 0 ? "'" + ref.map_id + "'" : versioned(ref.map_id, ref.version);
  const auto it = maps_.find(ref.map_id);
  if (it != maps_.end()) {
    const Entry& e = it->second;
    if (!e.grid) {
      return "map " + versioned(ref.map_id, e.version) + " was published but refused: " + e.refused;
    }
    return "map " + asked + " is not on this server; it holds version " +
           std::to_string(e.version) + " (ask for version 0 for the newest held)";
  }
  std::string known;
  constexpr std::size_t kListed = 8;
  std::size_t listed = 0;
  for (const auto& [id, e] : maps_) {
    if (!e.grid) continue;
    if (listed == kListed) {
      known += ", ...";
      break;
    }
    known += (listed++ == 0 ? "" : ", ") + versioned(id, e.version);
  }
  return "no map " + asked + " on this server; " +
         (known.empty() ? std::string("it holds no maps (publish it on the Map topic first)")
                        : "it holds " + known);
}

}  // namespace rstar::server
