#pragma once
// How a command reaches a planner (ConnectionOptions) and the options of the command line that set
// it; service.hpp turns them into a client of the rstar servers.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace rstar::cli {

/// How to reach a planner: in this process (--local), or the rstar servers on a DDS domain.
struct ConnectionOptions {
  bool local = false;
  /// --domain, else RSTAR_DOMAIN, else CYCLONEDDS_URI's domain (as rstar-server resolves it).
  std::optional<std::uint32_t> domain;
  /// --partition (repeatable), else RSTAR_PARTITIONS (comma-separated); empty = the default.
  std::vector<std::string> partitions;
  /// --security DIR, else RSTAR_SECURITY_DIR: DDS Security's documents; empty = no security.
  std::string security;
  /// How long to wait for a server to match before giving up (exit kExitUnavailable).
  std::int64_t server_wait_ms = 5000;
  /// How long to wait for each reply; 0 = the planner's --timeout-ms + 10 s (70 s without one).
  std::int64_t reply_wait_ms = 0;
};

/// Adds --domain, --partition and --server-wait-ms under an option group "Service", and with
/// `planning` also --local and --reply-wait-ms.
void add_connection_options(CLI::App& app, ConnectionOptions& options, bool planning = true);

}  // namespace rstar::cli
