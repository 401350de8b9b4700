#pragma once
// Move costs on the 8-connected grid and the octile metric that is every search's heuristic.

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "rstar/core/grid.hpp"

namespace rstar::core {

/// Path costs are integers: exact, and they keep bucket queues available.
using Cost = std::int64_t;
inline constexpr Cost kInfiniteCost = INT64_MAX / 4;

enum class DiagonalRule : std::uint8_t {
  /// A diagonal step needs both orthogonal neighbours free (the Moving AI rule). The default.
  no_corner_cutting,
  /// A diagonal step needs its target and at least one orthogonal neighbour free: it may cut a
  /// corner but never squeezes between two diagonally touching obstacles.
  corner_cutting,
};

/// Straight and diagonal step costs as integers, and the scale back to user-facing cost units.
/// The paper's model is 10 / 14 with scale 1. The octile model is straight 1, diagonal sqrt(2),
/// stored as 1'000'000 / 1'414'214: the rounding error (0.44e-6 per diagonal step) is far below the
/// 1e-4 tolerance of Moving AI's published optimal lengths.
struct CostModel {
  Cost straight = 10;
  Cost diagonal = 14;
  /// Internal integer units per user-facing cost unit.
  Cost scale = 1;

  static constexpr CostModel paper() { return {10, 14, 1}; }
  static constexpr CostModel octile() { return {1'000'000, 1'414'214, 1'000'000}; }

  bool is_octile() const { return *this == octile(); }
  /// "10,14" or "octile".
  std::string name() const;
  /// Parses "octile" or "S,D" with 1 <= S <= D <= 2*S <= 1'000'000; throws std::invalid_argument.
  static CostModel parse(const std::string& text);

  /// dist(a,b) = c_d·min(Δx,Δy) + c_hv·(max(Δx,Δy) − min(Δx,Δy)).
  constexpr Cost dist(Cell a, Cell b) const {
    const Cost dx = std::abs(a.x - b.x);
    const Cost dy = std::abs(a.y - b.y);
    const Cost lo = std::min(dx, dy);
    return diagonal * lo + straight * (std::max(dx, dy) - lo);
  }
  double to_units(Cost c) const { return static_cast<double>(c) / static_cast<double>(scale); }

  friend constexpr bool operator==(const CostModel&, const CostModel&) = default;
};

}  // namespace rstar::core
