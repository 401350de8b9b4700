#pragma once
// The rstar-client command line as a library: run_cli parses the arguments, runs one command and
// returns the process exit code, writing results to `out` and errors to `err`. main() is a shim.

#include <ostream>
#include <span>
#include <string>

#include "common/context.hpp"  // the exit codes run_cli returns

namespace rstar::cli {

/// Runs `rstar-client args...` in-process. `args` excludes the program name. Never throws and never
/// calls exit().
int run_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace rstar::cli
