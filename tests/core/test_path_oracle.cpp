// The independent path oracle (tests/support/path_oracle.hpp) on hand-made paths: it must reject
// each broken rule, or the oracle tests that lean on it would pass on wrong paths.

#include <gtest/gtest.h>

#include "path_oracle.hpp"

namespace rstar::test::oracle {
namespace {

// 4 × 3, one blocked cell at (1, 1):
//   . . . .
//   . @ . .
//   . . . .
PlainGrid grid() {
  PlainGrid g{4, 3, std::vector<bool>(12, false)};
  g.blocked[1 * 4 + 1] = true;
  return g;
}

PathVerdict judge(const std::vector<PlainCell>& path, Diagonals rule = Diagonals::both_sides_free) {
  return judge_path(grid(), path, path.empty() ? PlainCell{0, 0} : path.front(),
                    path.empty() ? PlainCell{0, 0} : path.back(), 10, 14, rule);
}

TEST(PathOracle, AValidPathIsCostedFromItsSteps) {
  const PathVerdict v = judge({{0, 0}, {1, 0}, {2, 0}, {3, 1}, {3, 2}});
  EXPECT_TRUE(v.ok()) << v.error;
  EXPECT_EQ(v.straight_steps, 3);
  EXPECT_EQ(v.diagonal_steps, 1);
  EXPECT_EQ(v.cost, 3 * 10 + 14);
  EXPECT_NEAR(v.length, 3 + 1.41421356, 1e-6);
  const PathVerdict one = judge({{2, 2}});
  EXPECT_TRUE(one.ok()) << one.error;
  EXPECT_EQ(one.cost, 0);
}

TEST(PathOracle, EachBrokenRuleIsNamed) {
  EXPECT_NE(judge({{0, 0}, {1, 1}, {2, 2}}).error.find("blocked"), std::string::npos);
  EXPECT_NE(judge({{0, 0}, {2, 0}}).error.find("not next to"), std::string::npos);
  EXPECT_NE(judge({{0, 0}, {0, 0}, {1, 0}}).error.find("repeats"), std::string::npos);
  EXPECT_NE(judge({{3, 2}, {4, 2}}).error.find("outside"), std::string::npos);
  EXPECT_FALSE(judge({}).ok());
  const auto g = grid();
  EXPECT_NE(judge_path(g, {{0, 0}, {1, 0}}, {0, 0}, {2, 0}, 10, 14, Diagonals::both_sides_free)
                .error.find("goal"),
            std::string::npos);
  EXPECT_NE(judge_path(g, {{1, 0}, {2, 0}}, {0, 0}, {2, 0}, 10, 14, Diagonals::both_sides_free)
                .error.find("start"),
            std::string::npos);
}

TEST(PathOracle, TheDiagonalRuleIsTheReadmes) {
  // (0,1) -> (1,0) passes between (1,1), blocked, and (0,0), free.
  const std::vector<PlainCell> cut = {{0, 1}, {1, 0}};
  EXPECT_NE(judge(cut).error.find("corner"), std::string::npos);
  EXPECT_TRUE(judge(cut, Diagonals::one_side_free).ok());
  // Between two diagonally touching blocked cells: refused by both rules.
  PlainGrid g = grid();
  g.blocked[0 * 4 + 2] = true;  // (2,0) and (1,1) touch at a corner
  for (const Diagonals rule : {Diagonals::both_sides_free, Diagonals::one_side_free}) {
    EXPECT_FALSE(judge_path(g, {{1, 0}, {2, 1}}, {1, 0}, {2, 1}, 10, 14, rule).ok());
  }
}

}  // namespace
}  // namespace rstar::test::oracle
