// rstar-client: plan, run scenarios and generate testbeds from the command line (see --help).

#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"
#include "rstar/client/client.hpp"

int main(int argc, char** argv) {
  // Inline grids are buffers of hundreds of kB per request: keep them on the heap (client.hpp).
  try {
    (void)rstar::client::tune_allocator_for_large_grids();
  } catch (const std::invalid_argument& e) {
    std::cerr << "rstar-client: " << e.what() << "\n";
    return 2;  // a bad command line or environment, as run_cli's exit codes say
  }
  const std::vector<std::string> args(argv + 1, argv + argc);
  return rstar::cli::run_cli(args, std::cout, std::cerr);
}
