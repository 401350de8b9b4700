#pragma once
// Runs rstar-client's command line in-process and keeps what it printed: for the tests of the
// tool (they link rstar_cli).

#include <sstream>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"

namespace rstar::test {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

inline CliRun run(const std::vector<std::string>& args) {
  std::ostringstream out;
  std::ostringstream err;
  CliRun r;
  r.code = cli::run_cli(args, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

}  // namespace rstar::test
