#pragma once
// The rstar-client command line as a library: run_cli parses the arguments, runs one command and
// returns the process exit code, writing results to `out` and errors to `err`. main() is a shim.

#include <ostream>
#include <span>
#include <string>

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

/// Runs `rstar-client args...` in-process. `args` excludes the program name. Never throws and never
/// calls exit().
int run_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace rstar::cli
