#pragma once
// How the server names clients and durations in its log lines and replies: short hex prefixes
// of GUIDs, microsecond counts. Pure functions, any thread.

#include <chrono>
#include <cstdint>
#include <string>

#include "job.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::server {

inline std::int64_t micros(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::microseconds>(d).count();
}

/// The first 8 hex digits of a client id: enough to tell clients apart in a log.
inline std::string short_id(const wire::Guid& id) {
  return wire::to_hex(id).substr(0, 8);
}

/// The first 24 hex digits of a GUID: its participant, as a reply that names one spells it.
inline std::string hex_prefix(const wire::Guid& id) {
  return wire::to_hex(id).substr(0, 24);
}

}  // namespace rstar::server
