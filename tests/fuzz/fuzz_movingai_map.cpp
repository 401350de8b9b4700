// The Moving AI .map reader on any bytes. Invariants: a refusal is a MapFormatError whose message
// names the source; a map that parses has a size within the grid limits, formats, and reads back
// to the same grid, whose text formats to the same bytes again; every input line of a parsed map
// is accounted for (the declared height of rows, each the declared width).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "rstar/core/map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rstar::core;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Grid grid;
  try {
    grid = parse_movingai_map(text, "fuzz.map");
  } catch (const MapFormatError& e) {
    const std::string_view what = e.what();
    RSTAR_FUZZ_REQUIRE(what.starts_with("fuzz.map:"),
                       "error without its source: " + std::string(what));
    return 0;
  }
  RSTAR_FUZZ_REQUIRE(!grid.empty(), "an empty grid parsed");
  RSTAR_FUZZ_REQUIRE(grid.width() >= 1 && grid.width() <= Grid::kMaxSide && grid.height() >= 1 &&
                         grid.height() <= Grid::kMaxSide,
                     "size outside the grid limits");
  // Every row holds width characters, so the text is at least that long.
  RSTAR_FUZZ_REQUIRE(size >= grid.cell_count(), "fewer map characters than cells");

  const std::string formatted = format_movingai_map(grid);
  Grid again;
  try {
    again = parse_movingai_map(formatted, "formatted.map");
  } catch (const MapFormatError& e) {
    RSTAR_FUZZ_REQUIRE(false, std::string("the writer's output does not read back: ") + e.what());
  }
  RSTAR_FUZZ_REQUIRE(again == grid, "round trip changed the grid");
  RSTAR_FUZZ_REQUIRE(format_movingai_map(again) == formatted, "formatting is not stable");
  return 0;
}
