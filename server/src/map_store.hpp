#pragma once
// The maps a server holds, from the Map topic (transient-local: a server that starts late still
// receives every map still published): map id → the newest version received, as a core Grid.
// Used under the server's intake lock (its DDS thread and request listener); size() may be read
// from any thread.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "rstar/core/grid.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server {

class MapStore {
 public:
  /// Grids held at most: a map with a new id beyond them is refused (withdrawing one makes room).
  static constexpr std::size_t kMaxMaps = 64;
  /// Ids remembered at most, refused ones included (those say why a request found no grid);
  /// beyond, a new id is refused without being remembered.
  static constexpr std::size_t kMaxIds = 1024;

  explicit MapStore(wire::Limits limits) : limits_(limits) {}

  /// What happened to a sample, for the log.
  struct Update {
    enum class Kind { stored, replaced, removed, refused, ignored } kind = Kind::ignored;
    std::string message;
  };
  /// A sample from the MapReader: stores, replaces or (not alive) removes the map. A map that
  /// cannot become a Grid (malformed, over this server's limits) is refused, and requests naming
  /// it are told why.
  Update apply(const wire::Received<wire::MapMsg>& sample);

  /// The grid a reference names: version 0 = the version held, otherwise exactly that version.
  std::shared_ptr<const core::Grid> find(const wire::MapRefMsg& ref) const;
  /// Why find(ref) found nothing, with the versions this server holds.
  std::string describe_miss(const wire::MapRefMsg& ref) const;

  std::size_t size() const { return count_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    std::uint32_t version = 0;
    std::shared_ptr<const core::Grid> grid;  ///< nullptr when refused
    std::string refused;                     ///< why, when refused
  };
  wire::Limits limits_;
  std::map<std::string, Entry> maps_;
  std::size_t grids_ = 0;  ///< entries of maps_ with a grid
  std::atomic<std::size_t> count_{0};
};

}  // namespace rstar::server
