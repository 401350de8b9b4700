// rstar-client: plan, run scenarios and generate testbeds from the command line (see --help).

#include <iostream>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return rstar::cli::run_cli(args, std::cout, std::cerr);
}
