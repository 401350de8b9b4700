// Uses the installed rstar::client: joins a DDS domain where no server runs, so a request must end
// no_server within its deadline. Exits 0 when it does.
//   rstar_consumer DOMAIN

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>

#include "rstar/client/client.hpp"
#include "rstar/core/grid.hpp"

int main(int argc, char** argv) {
  using namespace std::chrono_literals;
  if (argc != 2) {
    std::cerr << "usage: rstar_consumer DOMAIN\n";
    return 2;
  }
  rstar::client::ClientOptions options;
  options.domain = static_cast<std::uint32_t>(std::stoul(argv[1]));
  options.partitions = {"rstar-consumer-test"};
  rstar::client::Client client(options);

  rstar::client::Request request;
  request.grid = rstar::core::Grid(16, 16);
  request.query.start = {0, 0};
  request.query.goal = {15, 15};
  const rstar::client::Result result = client.plan(request, 300ms);
  std::cout << "status " << rstar::client::to_string(result.status) << " after "
            << result.latency.count() << " us: " << result.message << '\n';
  return result.status == rstar::client::Status::no_server && client.pending() == 0 ? 0 : 1;
}
