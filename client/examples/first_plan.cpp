// A robot's first plan: publish a map once, then plan on it by reference through the rstar
// servers on DDS domain N (argv[1], else 0). Exit 0 when a path came back.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "rstar/client/client.hpp"

int main(int argc, char** argv) {
  using namespace std::chrono_literals;
  namespace rc = rstar::client;
  const auto domain = static_cast<std::uint32_t>(argc > 1 ? std::stoul(argv[1]) : 0);

  rstar::core::Grid grid(64, 48);  // a room with a wall across it, open at the top
  for (std::int32_t y = 8; y < 48; ++y)
    grid.set_blocked({32, y}, true);

  rc::Client client({.domain = domain});  // its own participant; CYCLONEDDS_URI as usual
  if (!client.wait_for_server(5s)) {
    std::puts("no server matched");
    return 3;
  }
  client.publish_map("warehouse", 1, grid);  // transient-local: late servers get it too
  client.wait_for_maps(5s);                  // every matched server has it

  rc::Request request;
  request.grid = rc::MapRef{"warehouse", 1};  // or the grid itself, inline
  request.query.start = {4, 40};
  request.query.goal = {60, 40};  // R* with the bindings; algorithm, parameters, seed: query.*
  const rc::Result result = client.plan(request, 5s);

  std::printf("%s: %zu cells, length %.1f, %lld us planning, server %s\n",
              std::string(rc::to_string(result.status)).c_str(), result.path.size(),
              result.telemetry.length, static_cast<long long>(result.telemetry.time_us),
              result.server_id.c_str());
  return result.ok() ? 0 : 1;
}
