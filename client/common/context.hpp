#pragma once
// What every part of rstar-client shares, whichever room it lives in: the process exit codes, the
// InputError a command throws for a bad command line or input file, and where a command writes
// (Context). run_cli maps InputError to kExitUsage.

#include <ostream>
#include <stdexcept>

namespace spdlog {
class logger;
}

namespace rstar::cli {

/// The exit codes of every rstar-client command.
inline constexpr int kExitOk = 0;
/// A planning outcome other than ok (no_path, start_invalid, goal_invalid, timeout, cancelled,
/// invalid_params); for scen, at least one problem was not ok.
inline constexpr int kExitNotOk = 1;
/// The command line or an input file is wrong: bad option, bad coordinate, unreadable or malformed
/// map or scenario, unwritable output.
inline constexpr int kExitUsage = 2;
/// What the command needs is not available: no rstar server matched within --server-wait-ms, a
/// request got no reply in time, DDS could not be set up (or, for experiment, gnuplot is missing).
inline constexpr int kExitUnavailable = 3;
/// A bug: an unexpected exception, a server's internal error, or a path that fails
/// core::check_path.
inline constexpr int kExitInternal = 4;
/// The service answered without planning: busy, shutting_down, unknown_map, grid_too_large or
/// malformed (the message says which and why).
inline constexpr int kExitRejected = 5;

/// Thrown by a command for a mistake in the command line or an input file; run_cli prints it and
/// returns kExitUsage.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a command writes: results to `out`, errors and summaries to `err`, diagnostics to `log`.
struct Context {
  std::ostream& out;
  std::ostream& err;
  spdlog::logger& log;
};

}  // namespace rstar::cli
