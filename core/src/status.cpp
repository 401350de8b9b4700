#include "rstar/core/status.hpp"

#include <array>
#include <stdexcept>
#include <string>

#include "rstar/core/planner.hpp"

namespace rstar::core {
namespace {
constexpr std::array<std::string_view, 7> kStatusNames = {
    "ok", "no_path", "start_invalid", "goal_invalid", "timeout", "cancelled", "invalid_params"};
constexpr std::array<std::string_view, 3> kAlgorithmNames = {"astar", "wastar", "rstar"};
constexpr std::array<std::string_view, 2> kVariantNames = {"paper", "tail_safe"};
}  // namespace

std::string_view to_string(Status s) {
  return kStatusNames.at(static_cast<std::size_t>(s));
}

std::optional<Status> parse_status(std::string_view s) {
  for (std::size_t i = 0; i < kStatusNames.size(); ++i) {
    if (kStatusNames[i] == s) return static_cast<Status>(i);
  }
  return std::nullopt;
}

std::string_view to_string(Algorithm a) {
  return kAlgorithmNames.at(static_cast<std::size_t>(a));
}

Algorithm parse_algorithm(std::string_view s) {
  for (std::size_t i = 0; i < kAlgorithmNames.size(); ++i) {
    if (kAlgorithmNames[i] == s) return static_cast<Algorithm>(i);
  }
  throw std::invalid_argument("unknown algorithm '" + std::string(s) + "' (astar, wastar, rstar)");
}

std::string_view to_string(RStarVariant v) {
  return kVariantNames.at(static_cast<std::size_t>(v));
}

RStarVariant parse_rstar_variant(std::string_view s) {
  for (std::size_t i = 0; i < kVariantNames.size(); ++i) {
    if (kVariantNames[i] == s) return static_cast<RStarVariant>(i);
  }
  throw std::invalid_argument("unknown R* variant '" + std::string(s) + "' (paper, tail_safe)");
}

}  // namespace rstar::core
