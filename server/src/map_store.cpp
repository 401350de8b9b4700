#include "map_store.hpp"

#include <algorithm>
#include <utility>

namespace rstar::server {
namespace {

std::string versioned(const std::string& id, std::uint32_t version) {
  return "'" + id + "' version " + std::to_string(version);
}

std::string who(const std::optional<ParticipantId>& p) {
  if (!p) return "a writer that has left";
  wire::Guid g{};
  std::copy(p->begin(), p->end(), g.begin());
  return "participant " + wire::to_hex(g).substr(0, 24);
}

}  // namespace

void MapStore::count_owner(const Entry& e, int delta) {
  const std::size_t grid_bytes =
      (e.grid ? e.grid->padded_size() : 0) +
      (e.costs ? core::cell_costs_bytes(e.costs->width(), e.costs->height()) : 0);
  if (delta > 0) {
    bytes_held_ += grid_bytes;
  } else {
    bytes_held_ -= grid_bytes;
  }
  grids_ = delta > 0 ? grids_ + (e.grid ? 1 : 0) : grids_ - (e.grid ? 1 : 0);
  if (!e.owner) return;
  Owned& o = owned_[*e.owner];
  if (delta > 0) {
    ++o.ids;
    o.grids += e.grid ? 1 : 0;
  } else {
    --o.ids;
    o.grids -= e.grid ? 1 : 0;
    if (o.ids == 0) owned_.erase(*e.owner);
  }
}

void MapStore::publish_counts() {
  count_.store(grids_, std::memory_order_relaxed);
  bytes_.store(bytes_held_, std::memory_order_relaxed);
}

MapStore::Update MapStore::apply(const wire::Received<wire::MapMsg>& sample,
                                 std::optional<ParticipantId> sender,
                                 const std::set<ParticipantId>& live) {
  const wire::MapMsg& msg = sample.msg;
  Update u;
  const auto old = maps_.find(msg.map_id);
  const bool replacing = old != maps_.end();
  // The id's owner keeps it while it lives: nobody else replaces or withdraws it.
  const bool owned_by_other = replacing && old->second.owner && live.contains(*old->second.owner) &&
                              sender != old->second.owner;
  if (!sample.alive) {
    if (!replacing) return u;
    if (owned_by_other) {
      u.kind = Update::Kind::refused;
      u.message = "withdrawal of map '" + msg.map_id + "' by " + who(sender) +
                  " refused: the map belongs to " + who(old->second.owner) + ", which is alive";
      return u;
    }
    count_owner(old->second, -1);
    maps_.erase(old);
    publish_counts();
    u.kind = Update::Kind::removed;
    u.message = "map '" + msg.map_id + "' withdrawn";
    return u;
  }
  if (owned_by_other) {
    u.kind = Update::Kind::refused;
    u.message = "map " + versioned(msg.map_id, msg.version) + " from " + who(sender) +
                " refused: the id belongs to " + who(old->second.owner) +
                ", which published it first and is alive; choose another id";
    return u;
  }
  if (!replacing && maps_.size() >= kMaxIds) {
    u.kind = Update::Kind::refused;
    u.message = "map " + versioned(msg.map_id, msg.version) + " refused: this server remembers " +
                std::to_string(kMaxIds) + " map ids at most; withdraw maps first";
    return u;
  }
  // What the sender holds besides this id.
  Owned mine;
  if (sender) {
    if (const auto o = owned_.find(*sender); o != owned_.end()) mine = o->second;
    if (replacing && old->second.owner == sender) {
      --mine.ids;
      mine.grids -= old->second.grid ? 1 : 0;
    }
  }
  if (mine.ids >= kMaxIdsPerParticipant) {
    u.kind = Update::Kind::refused;
    u.message = "map " + versioned(msg.map_id, msg.version) + " refused: " + who(sender) + " has " +
                std::to_string(kMaxIdsPerParticipant) +
                " map ids on this server, its most; withdraw maps first";
    return u;
  }
  Entry entry;
  entry.version = msg.version;
  entry.owner = sender;
  const bool had_grid = replacing && old->second.grid;
  if (!sample.problem.ok()) {
    entry.refused = sample.problem.message;
  } else if (msg.version == 0) {
    entry.refused = "version 0 is not a version (maps start at 1)";
  } else if (mine.grids >= per_participant_) {
    entry.refused = who(sender) + " holds " + std::to_string(mine.grids) +
                    " maps here, its quota (--max-maps-per-client " +
                    std::to_string(per_participant_) + "); withdraw one to make room";
  } else if (grids_ - (had_grid ? 1 : 0) >= kMaxMaps) {
    entry.refused = "this server holds " + std::to_string(kMaxMaps) +
                    " maps, its most; withdraw one (Client::withdraw_map) to make room";
  } else if (auto grid = wire::to_grid(msg.grid, limits_); !grid) {
    entry.refused =
        std::string(wire::to_string(grid.problem().code)) + ": " + grid.problem().message;
  } else {
    entry.grid = std::make_shared<const core::Grid>(std::move(grid).value());
    entry.placement = wire::placement_of(msg.grid);
    entry.costs = wire::occupancy_costs(msg.grid);
  }
  const std::uint32_t old_version = replacing ? old->second.version : 0;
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
  if (replacing) count_owner(old->second, -1);
  count_owner(entry, +1);
  maps_.insert_or_assign(msg.map_id, std::move(entry));
  publish_counts();
  return u;
}

wire::HeldGrid MapStore::find(const wire::MapRefMsg& ref) const {
  const auto it = maps_.find(ref.map_id);
  if (it == maps_.end()) return {};
  if (ref.version != 0 && ref.version != it->second.version) return {};
  return {it->second.grid, it->second.placement, it->second.costs};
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
