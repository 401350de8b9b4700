// The Moving AI .scen reader on any bytes. Invariants: a refusal is a MapFormatError naming the
// source; every problem that parses has its fields in the documented ranges (non-negative ids,
// a map size within the grid limits, start and goal inside it, a finite non-negative optimal
// length, a map name), formats, and reads back to the same problems, bit for bit.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "rstar/core/map_io.hpp"

namespace {

using rstar::core::ScenarioProblem;

bool same(const ScenarioProblem& a, const ScenarioProblem& b) {
  return a.bucket == b.bucket && a.map == b.map && a.map_width == b.map_width &&
         a.map_height == b.map_height && a.start == b.start && a.goal == b.goal &&
         // Bit for bit: the writer promises the shortest form that reads back to the same double.
         std::signbit(a.optimal_length) == std::signbit(b.optimal_length) &&
         a.optimal_length == b.optimal_length;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rstar::core;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<ScenarioProblem> problems;
  try {
    problems = parse_movingai_scen(text, "fuzz.scen");
  } catch (const MapFormatError& e) {
    const std::string_view what = e.what();
    RSTAR_FUZZ_REQUIRE(what.starts_with("fuzz.scen:"),
                       "error without its source: " + std::string(what));
    return 0;
  }
  for (const ScenarioProblem& p : problems) {
    RSTAR_FUZZ_REQUIRE(p.bucket >= 0 && !p.map.empty(), "bad bucket or empty map name");
    RSTAR_FUZZ_REQUIRE(p.map_width >= 1 && p.map_width <= Grid::kMaxSide && p.map_height >= 1 &&
                           p.map_height <= Grid::kMaxSide,
                       "map size outside the grid limits");
    const auto inside = [&](Cell c) {
      return c.x >= 0 && c.y >= 0 && c.x < p.map_width && c.y < p.map_height;
    };
    RSTAR_FUZZ_REQUIRE(inside(p.start) && inside(p.goal), "start or goal outside the map size");
    RSTAR_FUZZ_REQUIRE(std::isfinite(p.optimal_length) && p.optimal_length >= 0,
                       "optimal length not finite and non-negative");
  }

  std::string formatted;
  try {
    formatted = format_movingai_scen(problems);
  } catch (const std::invalid_argument& e) {
    // A name the format cannot hold (a tab or line break) cannot have come from the reader.
    RSTAR_FUZZ_REQUIRE(false, std::string("a parsed scenario does not format: ") + e.what());
  }
  std::vector<ScenarioProblem> again;
  try {
    again = parse_movingai_scen(formatted, "formatted.scen");
  } catch (const MapFormatError& e) {
    RSTAR_FUZZ_REQUIRE(false, std::string("the writer's output does not read back: ") + e.what());
  }
  RSTAR_FUZZ_REQUIRE(again.size() == problems.size(), "round trip changed the problem count");
  for (std::size_t i = 0; i < problems.size(); ++i) {
    RSTAR_FUZZ_REQUIRE(same(again[i], problems[i]),
                       "round trip changed problem " + std::to_string(i));
  }
  return 0;
}
