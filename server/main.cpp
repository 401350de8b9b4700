// rstar-server: the planning service (see --help).

#include <iostream>
#include <string>
#include <vector>

#include "rstar/server/run_server.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return rstar::server::run_server(args, std::cout, std::cerr);
}
