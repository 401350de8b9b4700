// rstar_wire_bench: the conversions a request and its reply go through on their way between the
// wire and the planner, for the grid sizes robots send (Google Benchmark; prints figures only).
//   rstar_wire_bench [--benchmark_filter=REGEX] [other Google Benchmark flags]

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "rstar/core/grid.hpp"
#include "rstar/core/testbed.hpp"
#include "rstar/wire/convert.hpp"

namespace {

using namespace rstar;

/// An occupancy grid as a robot sends it: the rect testbed's obstacles at 100, free cells at 0,
/// a band of unknown (-1) cells.
wire::OccupancyGridMsg robot_grid(std::int32_t side) {
  core::TestbedOptions o;
  o.size = side;
  const core::TestbedTask task = core::generate_testbed(core::TestbedType::rect, 1, o);
  wire::OccupancyGridMsg msg = wire::to_occupancy(task.grid);
  for (std::size_t i = 0; i < msg.data.size(); i += 97)
    if (msg.data[i] == 0) msg.data[i] = -1;
  msg.unknown_is_free = true;
  return msg;
}

/// Server side: a request's occupancy values to the planner's grid (validation included).
void occupancy_to_grid(benchmark::State& state) {
  const wire::OccupancyGridMsg msg = robot_grid(static_cast<std::int32_t>(state.range(0)));
  const wire::Limits limits;
  for (auto _ : state) {
    auto grid = wire::to_grid(msg, limits);
    if (!grid) state.SkipWithError("refused");
    benchmark::DoNotOptimize(grid->padded_data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * msg.data.size()));
}

/// Client side: the planner's grid to occupancy values (what Client::publish_map and an inline
/// request built from a core::Grid do).
void grid_to_occupancy(benchmark::State& state) {
  const core::TestbedTask task = core::generate_testbed(
      core::TestbedType::rect, 1, {.size = static_cast<std::int32_t>(state.range(0))});
  for (auto _ : state) {
    wire::OccupancyGridMsg msg = wire::to_occupancy(task.grid);
    benchmark::DoNotOptimize(msg.data.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * task.grid.cell_count()));
}

BENCHMARK(occupancy_to_grid)->Arg(501)->Arg(4096)->Unit(benchmark::kMicrosecond);
BENCHMARK(grid_to_occupancy)->Arg(501)->Arg(4096)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
