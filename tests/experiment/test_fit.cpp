// The fit of the bindings (`rstar-client experiment --series fit`) and the parameter sets it
// offers: the split is disjoint, the search space is the stated cross product, `--params tuned`
// resolves to the stated coefficients and scales with dist(s,g), and a quick fit runs end to end
// on the real Moving AI maps (CI has them: there it must not skip).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "cli/experiment_command.hpp"
#include "cli/run_cli.hpp"
#include "common/planner_options.hpp"
#include "experiment/experiment_fit.hpp"
#include "experiment/experiment_run.hpp"
#include "rstar/core/rstar_params.hpp"
#include "test_support.hpp"

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, sep);)
    out.push_back(f);
  return out;
}

TEST(FitSplit, IsDisjointCoversThePoolAndFollowsTheSeed) {
  std::set<std::vector<std::int32_t>> distinct_train;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const FitSplit s = split_grids(6, 10, seed);
    ASSERT_EQ(s.train.size(), 6u);
    ASSERT_EQ(s.test.size(), 10u);
    std::set<std::int32_t> all(s.train.begin(), s.train.end());
    for (const std::int32_t i : s.test)
      EXPECT_TRUE(all.insert(i).second) << "grid " << i << " in both sets, seed " << seed;
    EXPECT_EQ(all.size(), 16u);
    EXPECT_EQ(*all.begin(), kFitFirstIndex);
    EXPECT_EQ(*all.rbegin(), kFitFirstIndex + 15);
    const FitSplit again = split_grids(6, 10, seed);
    EXPECT_EQ(again.train, s.train);
    EXPECT_EQ(again.test, s.test);
    distinct_train.insert(s.train);
  }
  EXPECT_GT(distinct_train.size(), 15u);  // the seed moves the split
  // The fit's grids stay clear of the reproduction's (indices 0..69).
  EXPECT_GE(kFitFirstIndex, 70);
  EXPECT_THROW(split_grids(0, 3, 1), std::invalid_argument);
}

TEST(FitSpace, ExpandsToTheFullCrossProductAsStated) {
  const FitDesign d = full_fit_design();
  EXPECT_EQ(d.space.a, (std::vector<double>{4, 6, 8, 10, 13, 16, 20}));
  EXPECT_EQ(d.space.b, (std::vector<std::int32_t>{5, 10, 15, 25}));
  EXPECT_EQ(d.space.c, (std::vector<double>{10, 20, 40}));
  EXPECT_EQ(d.space.d, (std::vector<double>{2, 3.5, 5, 7, 10}));
  EXPECT_EQ(d.space.w, (std::vector<double>{1.5, 2, 3, 5}));
  const std::vector<core::RStarBindings> all = expand_space(d.space);
  ASSERT_EQ(all.size(), 7u * 4 * 3 * 5 * 4);
  EXPECT_EQ(all.size(), d.space.size());
  std::set<std::tuple<double, std::int32_t, double, double, double>> seen;
  for (const core::RStarBindings& b : all)
    EXPECT_TRUE(seen.insert({b.a, b.b, b.c, b.d, b.w}).second) << "duplicate";
  for (const double a : d.space.a)
    for (const std::int32_t b : d.space.b)
      for (const double c : d.space.c)
        for (const double dd : d.space.d)
          for (const double w : d.space.w)
            EXPECT_TRUE(seen.count({a, b, c, dd, w}) == 1);
  EXPECT_NE(std::find(all.begin(), all.end(), core::kPaperBindings), all.end());
  EXPECT_NE(std::find(all.begin(), all.end(), core::kTunedBindings), all.end());
  // The quick space holds the paper's too (the fit compares against it).
  const std::vector<core::RStarBindings> quick = expand_space(quick_fit_design().space);
  EXPECT_EQ(quick.size(), quick_fit_design().space.size());
  EXPECT_NE(std::find(quick.begin(), quick.end(), core::kPaperBindings), quick.end());
  // Train and test distances: the test ones span 500..10,000.
  EXPECT_EQ(d.test_dists.front(), 500);
  EXPECT_EQ(d.test_dists.back(), 10000);
}

TEST(ParamsTuned, ResolvesToTheStatedCoefficientsAndScalesWithDist) {
  const core::RStarBindings t = core::parse_bindings("tuned");
  // The coefficients tests/experiment/results/fit/report.md chose.
  EXPECT_EQ(t, (core::RStarBindings{10, 10, 40, 7, 5}));
  EXPECT_EQ(core::parse_bindings("paper"), core::kPaperBindings);
  EXPECT_THROW((void)core::parse_bindings("best"), std::invalid_argument);

  PlannerOptions o;
  o.params = "tuned";
  for (const std::int32_t dx : {500, 1000}) {
    const core::Query q = make_query(o, {0, 0}, {dx, 0});
    const double dist = 10.0 * dx;  // costs 10/14 along a row
    const double delta = std::floor(dist / t.a);
    EXPECT_DOUBLE_EQ(q.rstar.delta, delta) << dx;
    const auto k = std::max(t.b, static_cast<std::int32_t>(delta / t.c));
    EXPECT_EQ(q.rstar.k,
              std::min(k, core::circle_cell_count(static_cast<std::int32_t>(delta / 10))));
    EXPECT_EQ(q.rstar.m, std::max(static_cast<std::int64_t>(delta / t.d),
                                  static_cast<std::int64_t>(delta / 10)));
    EXPECT_DOUBLE_EQ(q.weight, t.w);
  }
  const core::Query near = make_query(o, {0, 0}, {500, 0});
  const core::Query far = make_query(o, {0, 0}, {1000, 0});
  EXPECT_DOUBLE_EQ(far.rstar.delta, 2 * near.rstar.delta);  // Δ scales with dist
  EXPECT_EQ(far.rstar.m, 2 * near.rstar.m);

  // What the user gives wins over the set; other algorithms and the paper's set are untouched.
  o.k = 7;
  o.weight = 2;
  const core::Query given = make_query(o, {0, 0}, {500, 0});
  EXPECT_EQ(given.rstar.k, 7);
  EXPECT_DOUBLE_EQ(given.weight, 2);
  o = {};
  const core::Query paper = make_query(o, {0, 0}, {500, 0});
  EXPECT_EQ(paper.rstar.k, 0);  // left to the core's bindings (the paper's, as on a server)
  EXPECT_EQ(paper.rstar.delta, 0);
  o.algorithm = "astar";
  o.params = "tuned";
  EXPECT_EQ(make_query(o, {0, 0}, {500, 0}).rstar.delta, 0);

  // The explicit request resolves, in the core, to what the set gives directly.
  for (const core::Cost dist : {500, 5000, 10000, 33333}) {
    const core::ResolvedRStarParams direct =
        core::resolve_rstar_params({}, 0, dist, core::CostModel::paper(), t);
    const core::BoundRequest b = core::bind_rstar_params({}, 0, dist, core::CostModel::paper(), t);
    const core::ResolvedRStarParams via =
        core::resolve_rstar_params(b.params, b.weight, dist, core::CostModel::paper());
    EXPECT_EQ(via.delta, direct.delta);
    EXPECT_EQ(via.k, direct.k);
    EXPECT_EQ(via.m, direct.m);
    EXPECT_DOUBLE_EQ(via.weight, direct.weight);
  }

  // The experiment's runs that take the bindings take the chosen set.
  PlannedRun run;
  run.algorithm = core::Algorithm::rstar;
  core::TestbedTask task;
  task.start = {0, 250};
  task.goal = {500, 250};
  const core::Query e = make_run_query(run, task, t);
  const core::ResolvedRStarParams ran =
      core::resolve_rstar_params(e.rstar, e.weight, 5000, core::CostModel::paper());
  EXPECT_EQ(ran.delta, static_cast<core::Cost>(std::floor(5000 / t.a)));
  EXPECT_EQ(ran.m,
            std::max(static_cast<std::int64_t>(std::floor(5000 / t.a) / t.d), std::int64_t{50}));
  EXPECT_DOUBLE_EQ(ran.weight, t.w);
}

/// The number after "NAME": in plan's JSON, or -1. (No std::regex: g++ 12 warns inside it under
/// the sanitizers.)
double json_number(const std::string& json, const std::string& name) {
  const std::string key = "\"" + name + "\":";
  const std::size_t at = json.find(key);
  if (at == std::string::npos) return -1;
  return std::strtod(json.c_str() + at + key.size(), nullptr);
}

TEST(ParamsTuned, PlanRunsTheTunedSetForItsQuery) {
  const auto maps = test::maps_dir();
  if (!maps)
    GTEST_SKIP() << "RSTAR_MAPS_DIR is not set or missing: this test plans on Berlin_0_512";
  const std::string map = (*maps / "movingai" / "street" / "Berlin_0_512.map").string();
  auto plan = [&](const std::string& params) {
    std::ostringstream out;
    std::ostringstream err;
    const std::vector<std::string> args = {"plan",     "--local", "--map",    map,
                                           "--start",  "10,10",   "--goal",   "500,490",
                                           "--params", params,    "--format", "json"};
    EXPECT_EQ(run_cli(args, out, err), kExitOk) << err.str();
    return out.str();
  };
  const double dist = static_cast<double>(core::CostModel::paper().dist({10, 10}, {500, 490}));
  for (const auto& [name, b] : {std::pair{std::string("tuned"), core::kTunedBindings},
                                std::pair{std::string("paper"), core::kPaperBindings}}) {
    const std::string json = plan(name);
    const double delta = std::floor(dist / b.a);
    EXPECT_DOUBLE_EQ(json_number(json, "delta"), delta) << name;
    EXPECT_DOUBLE_EQ(json_number(json, "K"), std::max<double>(b.b, std::floor(delta / b.c)))
        << name;
    EXPECT_DOUBLE_EQ(json_number(json, "m"), std::floor(delta / b.d)) << name;
    EXPECT_DOUBLE_EQ(json_number(json, "weight"), b.w) << name;
    EXPECT_NE(json.find("\"status\": \"ok\""), std::string::npos) << json;
  }
}

TEST(ExperimentDefaults, TheFullDesignRunsTailSafeAloneAndParamsChangeTheFingerprint) {
  // The default must finish in 10 minutes: R* paper's tail alone takes ~2,200 CPU-s.
  ExperimentCommand c;
  EXPECT_EQ(design_of(c).variants, std::vector<core::RStarVariant>{core::RStarVariant::tail_safe});
  EXPECT_EQ(design_of(c).grids, kPaperGridsPerType);
  c.quick = true;  // one grid per type: both variants
  EXPECT_EQ(design_of(c).variants.size(), 2u);
  c.quick = false;
  c.variants = {"paper", "tail_safe"};
  EXPECT_EQ(design_of(c).variants.size(), 2u);
  // A resumed experiment must not mix parameter sets; the paper's keeps old records valid.
  ExperimentDesign d;
  const std::string paper = d.fingerprint();
  EXPECT_EQ(paper.find("params="), std::string::npos);
  d.params = "tuned";
  EXPECT_NE(d.fingerprint(), paper);
  d.params = "best";
  EXPECT_THROW((void)expand_plan(d), std::invalid_argument);
}

TEST(ExperimentFit, QuickFitRunsEndToEnd) {
  const auto maps = test::maps_dir();
  if (!maps)
    GTEST_SKIP() << "RSTAR_MAPS_DIR is not set or missing: the fit needs the Moving AI maps";
  const fs::path dir = fs::temp_directory_path() / ("rstar_fit_quick_" + std::to_string(getpid()));
  fs::remove_all(dir);
  std::ostringstream out;
  std::ostringstream err;
  const std::vector<std::string> args = {
      "experiment", "--series",   "fit",    "--quick",
      "--out",      dir.string(), "--maps", (*maps / "movingai" / "street").string(),
      "-q"};
  const int code = run_cli(args, out, err);
  // Exit 3 with "gnuplot is not on PATH" means the machine lacks gnuplot-nox, which CI installs.
  ASSERT_EQ(code, kExitOk) << err.str() << out.str();
  EXPECT_NE(out.str().find("fit: "), std::string::npos) << out.str();

  // configs.csv: A* and every configuration of the quick space, with its training score.
  const FitDesign d = quick_fit_design();
  const std::vector<std::string> lines = split(slurp(dir / "configs.csv"), '\n');
  ASSERT_EQ(lines.size(), 1 + 1 + d.space.size());
  const std::vector<std::string> header = split(lines[0], ',');
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t objective = col("train_objective");
  ASSERT_LT(objective, header.size());
  const std::size_t train_runs = col("train_runs");
  double best = 1e300;
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const std::vector<std::string> f = split(lines[i], ',');
    // Every configuration ran on every training query: types × distances × grids.
    EXPECT_EQ(std::stoul(f[train_runs]), d.types.size() * d.train_dists.size() * d.train_grids);
    if (f[objective] != "inf") best = std::min(best, std::stod(f[objective]));
  }
  ASSERT_LT(best, 1e300);

  // runs.csv: every set, test queries of every type, Moving AI scenarios of every folder.
  const std::string runs = slurp(dir / "runs.csv");
  for (const char* s : {"\ntrain,rect,", "\ntrain,tetris,", "\ntrain,city,", "\ntest,rect,",
                        "\ntest,tetris,", "\ntest,city,", "\nmovingai,street,", "\nmovingai,maze,",
                        "\nmovingai,random,", "\nmovingai,room,", "\nmovingai,dao,"}) {
    EXPECT_NE(runs.find(s), std::string::npos) << s;
  }
  // A* on the Moving AI scenarios reproduces their published optimal lengths.
  for (const std::string& line : split(runs, '\n')) {
    const std::vector<std::string> f = split(line, ',');
    if (f.size() < 10 || f[0] != "movingai" || f[5] != "astar") continue;
    ASSERT_EQ(f[6], "1") << line;
    EXPECT_NEAR(std::stod(f[9]), std::stod(f[4]), 1e-3) << line;
  }

  const std::string report = slurp(dir / "report.md");
  for (const char* section :
       {"## Design", "## Training", "## Test grids", "## Query distances", "## Moving AI maps",
        "## Verdict", "plots/pareto.png",
        "J = geometric mean over queries of (expansions × length / optimal"}) {
    EXPECT_NE(report.find(section), std::string::npos) << section;
  }
  for (const char* plot : {"pareto.png", "pareto.svg", "dist.png", "dist.svg"}) {
    std::error_code ec;
    EXPECT_GT(fs::file_size(dir / "plots" / plot, ec), 0u) << plot;
  }
  fs::remove_all(dir);
}

TEST(ExperimentFit, RunsAloneAndOnlyLocally) {
  std::ostringstream out;
  std::ostringstream err;
  const std::vector<std::string> args = {"experiment", "--series", "fit,k", "--out", "/tmp/unused"};
  EXPECT_EQ(run_cli(args, out, err), kExitUsage);
  EXPECT_NE(err.str().find("--series fit runs alone"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace rstar::cli
