#include "rstar/core/cost_model.hpp"

#include <charconv>
#include <stdexcept>

namespace rstar::core {

std::string CostModel::name() const {
  if (is_octile()) return "octile";
  return std::to_string(straight) + "," + std::to_string(diagonal);
}

CostModel CostModel::parse(const std::string& text) {
  if (text == "octile") return octile();
  const auto comma = text.find(',');
  auto number = [&](std::string_view s) {
    Cost v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || ptr != s.data() + s.size()) {
      throw std::invalid_argument("cost model '" + text + "': '" + std::string(s) +
                                  "' is not a whole number");
    }
    return v;
  };
  if (comma == std::string::npos) {
    throw std::invalid_argument("cost model '" + text +
                                "': expected 'octile' or 'STRAIGHT,DIAGONAL'");
  }
  const std::string_view all(text);
  const Cost s = number(all.substr(0, comma));
  const Cost d = number(all.substr(comma + 1));
  if (s < 1 || d < s || d > 2 * s || d > 1'000'000) {
    throw std::invalid_argument(
        "cost model '" + text +
        "': need 1 <= straight <= diagonal <= 2*straight, diagonal <= 1000000");
  }
  return {s, d, 1};
}

}  // namespace rstar::core
