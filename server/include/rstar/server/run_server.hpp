#pragma once
// The rstar-server command line as a library: parse the options (flags, else RSTAR_* environment
// variables, else defaults), serve until SIGINT or SIGTERM, return the exit code. main() is a shim.

#include <optional>
#include <ostream>
#include <span>
#include <string>

#include "rstar/server/server.hpp"

namespace rstar::server {

/// Clean shutdown (after SIGINT / SIGTERM), or --help / --version.
inline constexpr int kExitOk = 0;
/// DDS could not be set up, or an unexpected error.
inline constexpr int kExitFailure = 1;
/// A bad option or environment variable.
inline constexpr int kExitUsage = 2;

struct CommandLine {
  ServerOptions options;
  /// trace, debug, info, warn, error, critical or off.
  std::string log_level = "info";
};

/// Parses `rstar-server args...` (args excludes the program name). nullopt when the process should
/// exit at once with `exit_code`: kExitOk after printing help or the version to `out`, kExitUsage
/// after printing the problem to `err`.
std::optional<CommandLine> parse_command_line(std::span<const std::string> args, std::ostream& out,
                                              std::ostream& err, int& exit_code);

/// Parses, starts a Server and serves until SIGINT or SIGTERM, then stops gracefully (see
/// Server::request_stop) and returns kExitOk. Blocks SIGINT and SIGTERM in the calling thread
/// before any thread is started, so that every thread (Cyclone's too) inherits the mask, and
/// waits for them in a dedicated thread with sigwait(); they stay blocked in the calling thread
/// on return. A second signal while stopping is logged and otherwise ignored. Never throws.
int run_server(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace rstar::server
