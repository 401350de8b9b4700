#pragma once
// The maps a server holds, from the Map topic (transient-local: a server that starts late still
// receives every map still published): map id → the newest version received, as a core Grid.
// A map id belongs to the participant that first published it while that participant lives:
// another participant's sample with that id is refused and never replaces or withdraws it. Each
// participant holds at most a quota of grids, so no one client locks the others out.
// Used under the server's intake lock (its DDS thread and request listener); size() and bytes()
// may be read from any thread.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "footprint.hpp"
#include "rstar/core/grid.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"
#include "senders.hpp"

namespace rstar::server {

class MapStore {
 public:
  /// Grids held at most: a map with a new id beyond them is refused (withdrawing one makes room).
  static constexpr std::size_t kMaxMaps = 64;
  /// Ids remembered at most, refused ones included (those say why a request found no grid);
  /// beyond, a new id is refused without being remembered.
  static constexpr std::size_t kMaxIds = 1024;

  /// Map ids one participant may have remembered at most (held or refused).
  static constexpr std::size_t kMaxIdsPerParticipant = 64;
  /// The default quota of grids per participant (ServerOptions::max_maps_per_client).
  static constexpr std::size_t kDefaultPerParticipant = 16;

  explicit MapStore(wire::Limits limits, std::size_t per_participant = kDefaultPerParticipant)
      : limits_(limits), per_participant_(per_participant) {}

  /// What happened to a sample, for the log.
  struct Update {
    enum class Kind { stored, replaced, removed, refused, ignored } kind = Kind::ignored;
    std::string message;
  };
  /// A sample from the MapReader: stores, replaces or (not alive) removes the map. A map that
  /// cannot become a Grid (malformed, over this server's limits) is refused, and requests naming
  /// it are told why.
  /// `sender` is the participant that wrote the sample (nullopt when DDS no longer knows the
  /// writer), `live` the participants with a map writer matched now: an id's owner holds it only
  /// while it is among them.
  Update apply(const wire::Received<wire::MapMsg>& sample, std::optional<ParticipantId> sender,
               const std::set<ParticipantId>& live);

  /// The grid a reference names: version 0 = the version held, otherwise exactly that version.
  /// (With its placement: the Map's resolution and origin.)
  wire::HeldGrid find(const wire::MapRefMsg& ref) const;
  /// Why find(ref) found nothing, with the versions this server holds.
  std::string describe_miss(const wire::MapRefMsg& ref) const;

  /// Grids held (refused ids, remembered for their message, are not counted).
  std::size_t size() const { return count_.load(std::memory_order_relaxed); }
  /// Ids remembered (held and refused).
  std::size_t ids() const { return maps_.size(); }
  /// Bytes of the grids held (with their values' costs) and of their footprints kept
  /// (footprints()).
  std::size_t bytes() const { return bytes_.load(std::memory_order_relaxed) + footprints_.bytes(); }
  /// The footprints of held grids, kept for requests by reference with a robot radius or an
  /// inflation (thread-safe; a cache, so reachable from a const store).
  FootprintCache& footprints() const { return footprints_; }
  std::size_t per_participant() const { return per_participant_; }

 private:
  struct Entry {
    std::uint32_t version = 0;
    std::shared_ptr<const core::Grid> grid;  ///< nullptr when refused
    wire::GridPlacement placement;
    /// The costs its values carry (costmap mode; wire::occupancy_costs), kept with the grid and
    /// counted in bytes(); null for a map of obstacles only, as most are.
    std::shared_ptr<const core::CellCosts> costs;
    std::string refused;                 ///< why, when refused
    std::optional<ParticipantId> owner;  ///< who published it first
  };
  void count_owner(const Entry& e, int delta);
  void publish_counts();

  wire::Limits limits_;
  std::size_t per_participant_;
  struct Owned {
    std::size_t ids = 0;
    std::size_t grids = 0;
  };
  std::map<ParticipantId, Owned> owned_;
  std::atomic<std::size_t> bytes_{0};
  std::size_t bytes_held_ = 0;
  std::map<std::string, Entry> maps_;
  std::size_t grids_ = 0;  ///< entries of maps_ with a grid
  std::atomic<std::size_t> count_{0};
  mutable FootprintCache footprints_;
};

}  // namespace rstar::server
