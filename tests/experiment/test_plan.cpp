// The experiment plan expands to exactly the paper's design: 25 R* configurations per grid and
// variant, 5,250 runs per variant for 70 grids of 3 types, plus the extra series and the
// references counted apart.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cli/commands.hpp"
#include "cli/experiment_command.hpp"
#include "experiment/experiment_plan.hpp"
#include "experiment/experiment_report.hpp"
#include "rstar/core/rstar_params.hpp"

namespace rstar::cli {
namespace {

using core::RStarVariant;

TEST(ExperimentPlan, TheFullDesignIsThePapers5250RunsPerVariant) {
  const ExperimentPlan plan = expand_plan(ExperimentDesign{});
  EXPECT_EQ(plan.grids.size(), 210u);
  for (const RStarVariant v : {RStarVariant::paper, RStarVariant::tail_safe}) {
    const PlanCounts c = count_runs(plan, v);
    EXPECT_EQ(c.paper_design, 5250u) << core::to_string(v);
    // Extra series: w (5 values) and delta_k10 (9 values) on every grid.
    EXPECT_EQ(c.extra_rstar, 210u * (5 + 9)) << core::to_string(v);
    EXPECT_EQ(c.references, 420u);
  }
  const PlanCounts all = count_runs(plan);
  EXPECT_EQ(all.paper_design, 2u * 5250);
  EXPECT_EQ(all.extra_rstar, 2u * 2940);
  EXPECT_EQ(all.references, 420u);
  EXPECT_EQ(all.total(), plan.runs.size());
  EXPECT_EQ(plan.runs.size(), 16'800u);
}

TEST(ExperimentPlan, EveryGridHasThe25ConfigurationsOfTheThreeSeries) {
  const ExperimentPlan plan = expand_plan(ExperimentDesign{});
  // (grid, variant) -> the paper-design configurations planned on it.
  std::map<std::pair<std::string, RStarVariant>, std::multiset<std::pair<std::string, double>>>
      per_grid;
  std::map<std::string, int> references;
  for (const PlannedRun& run : plan.runs) {
    if (run.series == SeriesId::reference) {
      ++references[run.grid.name()];
      continue;
    }
    if (!run.counts_in_paper_design()) continue;
    per_grid[{run.grid.name(), run.variant}].insert(
        {std::string(series_info(run.series).name), run.value});
  }
  const std::multiset<std::pair<std::string, double>> expected = {
      {"m", 50},      {"m", 75},      {"m", 100},      {"m", 200},      {"m", 300},
      {"m", 500},     {"m", 750},     {"m", 1000},     {"k", 3},        {"k", 5},
      {"k", 7},       {"k", 10},      {"k", 25},       {"k", 50},       {"k", 70},
      {"k", 100},     {"delta", 50},  {"delta", 100},  {"delta", 200},  {"delta", 300},
      {"delta", 500}, {"delta", 750}, {"delta", 1000}, {"delta", 1500}, {"delta", 2500}};
  ASSERT_EQ(expected.size(), 25u);
  EXPECT_EQ(per_grid.size(), 210u * 2);
  for (const auto& [key, configs] : per_grid)
    EXPECT_EQ(configs, expected) << key.first << " " << core::to_string(key.second);
  EXPECT_EQ(references.size(), 210u);
  for (const auto& [grid, n] : references)
    EXPECT_EQ(n, 2) << grid;
}

TEST(ExperimentPlan, SeriesSetTheParametersTheIssueNames) {
  const ExperimentPlan plan = expand_plan(ExperimentDesign{});
  for (const PlannedRun& run : plan.runs) {
    const core::RStarParams& p = run.params;
    switch (run.series) {
      case SeriesId::w:
        EXPECT_EQ(p.k, 0);  // the bindings
        EXPECT_EQ(p.delta, 0);
        EXPECT_EQ(p.m, 0);
        EXPECT_EQ(run.weight, run.value);
        break;
      case SeriesId::m:
        EXPECT_EQ(p.k, 50);
        EXPECT_EQ(p.delta, 500);
        EXPECT_EQ(p.m, static_cast<std::int64_t>(run.value));
        break;
      case SeriesId::k:
        EXPECT_EQ(p.k, static_cast<std::int32_t>(run.value));
        EXPECT_EQ(p.delta, 500);
        EXPECT_EQ(p.m, 100);
        break;
      case SeriesId::delta:
        EXPECT_EQ(p.delta, run.value);
        EXPECT_EQ(p.m, static_cast<std::int64_t>(run.value / 5));
        EXPECT_EQ(p.k, std::max(1, static_cast<std::int32_t>(run.value / 20)));
        break;
      case SeriesId::delta_k10:
        EXPECT_EQ(p.delta, run.value);
        EXPECT_EQ(p.m, static_cast<std::int64_t>(run.value / 5));
        EXPECT_EQ(p.k, std::max(10, static_cast<std::int32_t>(run.value / 20)));
        break;
      case SeriesId::dist:
        ADD_FAILURE() << "dist is not in the default design";
        break;
      case SeriesId::reference:
        EXPECT_NE(run.algorithm, core::Algorithm::rstar);
        break;
    }
    if (run.series != SeriesId::reference) {
      EXPECT_EQ(run.algorithm, core::Algorithm::rstar);
      EXPECT_EQ(run.weight == 0 ? 3.0 : run.weight, run.series == SeriesId::w ? run.value : 3.0);
    }
  }
  // Spot values of K = Δ/20 and m = Δ/5.
  EXPECT_EQ(series_point(SeriesId::delta, 50).params.k, 2);
  EXPECT_EQ(series_point(SeriesId::delta, 750).params.k, 37);
  EXPECT_EQ(series_point(SeriesId::delta, 2500).params.k, 125);
  EXPECT_EQ(series_point(SeriesId::delta, 2500).params.m, 500);
  EXPECT_EQ(series_point(SeriesId::delta_k10, 100).params.k, 10);
  EXPECT_EQ(series_point(SeriesId::delta_k10, 500).params.k, 25);
}

TEST(ExperimentPlan, TheCoreRunsEveryConfigurationAsPlanned) {
  // No floor of resolve_rstar_params changes a planned value at dist(s,g) = 5000.
  const ExperimentPlan plan = expand_plan(ExperimentDesign{});
  for (const PlannedRun& run : plan.runs) {
    if (run.algorithm != core::Algorithm::rstar) continue;
    const core::ResolvedRStarParams r =
        core::resolve_rstar_params(run.params, run.weight, 5000, core::CostModel::paper());
    if (run.params.k > 0) {
      EXPECT_EQ(r.k, run.params.k) << run.key();
    }
    if (run.params.m > 0) {
      EXPECT_EQ(r.m, run.params.m) << run.key();
    }
    if (run.params.delta > 0) {
      EXPECT_EQ(r.delta, static_cast<core::Cost>(run.params.delta)) << run.key();
    }
    if (run.series == SeriesId::w) {
      EXPECT_EQ(r.k, 25);
      EXPECT_EQ(r.delta, 500);
      EXPECT_EQ(r.m, 100);
    }
  }
}

TEST(ExperimentPlan, KeysAreUniqueAndGridRunsAreContiguous) {
  ExperimentDesign d;
  d.seeds = 2;
  const ExperimentPlan plan = expand_plan(d);
  std::set<std::string> keys;
  for (const PlannedRun& run : plan.runs) {
    EXPECT_TRUE(keys.insert(run.key()).second) << run.key();
    EXPECT_EQ(run.index, static_cast<std::uint32_t>(&run - plan.runs.data()));
  }
  std::size_t grid = 0;
  for (const PlannedRun& run : plan.runs) {
    if (!(run.grid == plan.grids[grid])) ++grid;
    ASSERT_LT(grid, plan.grids.size());
    EXPECT_EQ(run.grid, plan.grids[grid]);
  }
  EXPECT_EQ(grid + 1, plan.grids.size());
}

TEST(ExperimentPlan, SeedsRepeatRStarRunsOnly) {
  ExperimentDesign d;
  d.seeds = 3;
  const ExperimentPlan plan = expand_plan(d);
  const PlanCounts c = count_runs(plan, RStarVariant::paper);
  EXPECT_EQ(c.paper_design, 3u * 5250);
  EXPECT_EQ(c.extra_rstar, 3u * 2940);
  EXPECT_EQ(c.references, 420u);
}

TEST(ExperimentPlan, PartsOfTheDesign) {
  ExperimentCommand cmd;
  cmd.series = {"m", "3"};
  cmd.types = {"rect"};
  cmd.grids = "10-19";
  cmd.variants = {"tail_safe"};
  const ExperimentDesign d = design_of(cmd);
  EXPECT_EQ(d.first_grid, 10);
  EXPECT_EQ(d.grids, 10);
  const ExperimentPlan plan = expand_plan(d);
  ASSERT_EQ(plan.grids.size(), 10u);
  EXPECT_EQ(plan.grids.front().name(), "rect/10");
  EXPECT_EQ(plan.grids.back().name(), "rect/19");
  EXPECT_EQ(plan.grids.front().seed(), 11u);
  const PlanCounts c = count_runs(plan);
  EXPECT_EQ(c.paper_design, 10u * (8 + 9));
  EXPECT_EQ(c.extra_rstar, 0u);
  EXPECT_EQ(c.references, 20u);

  ExperimentCommand quick;
  quick.quick = true;
  const ExperimentPlan q = expand_plan(design_of(quick));
  EXPECT_EQ(q.grids.size(), 3u);
  EXPECT_EQ(count_runs(q, RStarVariant::paper).paper_design, 75u);
  EXPECT_EQ(q.runs.size(), 3u * (2 + 2 * 39));

  ExperimentCommand first_n;
  first_n.grids = "5";
  EXPECT_EQ(design_of(first_n).grids, 5);
  EXPECT_EQ(design_of(first_n).first_grid, 0);
  for (const char* bad : {"x", "3-1", "-2", "1-", "0"}) {
    ExperimentCommand broken;
    broken.grids = bad;
    EXPECT_THROW((void)design_of(broken), InputError) << bad;
  }
  EXPECT_THROW((void)parse_series("q"), std::invalid_argument);
}

TEST(ExperimentPlan, TheFingerprintNamesEverythingThatChangesTheRuns) {
  const ExperimentDesign base;
  std::set<std::string> prints = {base.fingerprint()};
  ExperimentDesign d = base;
  d.seeds = 2;
  prints.insert(d.fingerprint());
  d = base;
  d.grids = 5;
  prints.insert(d.fingerprint());
  d = base;
  d.series = {SeriesId::k};
  prints.insert(d.fingerprint());
  d = base;
  d.variants = {RStarVariant::paper};
  prints.insert(d.fingerprint());
  d = base;
  d.run_timeout_ms = 5;
  prints.insert(d.fingerprint());
  d = base;
  d.types = {core::TestbedType::city};
  prints.insert(d.fingerprint());
  EXPECT_EQ(prints.size(), 7u);
}

TEST(ExperimentPlan, TheDistSeriesIsOptInAndRunsOnGridsOfItsOwn) {
  EXPECT_EQ(ExperimentDesign{}.r_star_series().size(), 5u);  // dist is not in the default
  ExperimentDesign d;
  d.series = {SeriesId::dist};
  d.grids = 4;
  const ExperimentPlan plan = expand_plan(d);
  const std::size_t dists = series_info(SeriesId::dist).values.size();
  ASSERT_EQ(dists, 7u);
  EXPECT_EQ(plan.grids.size(), 3u * 4 + 3u * 4 * dists);
  const PlanCounts c = count_runs(plan);
  EXPECT_EQ(c.paper_design, 0u);
  EXPECT_EQ(c.extra_rstar, 3u * 4 * dists * 2);          // bindings, both variants
  EXPECT_EQ(c.references, 3u * 4 * 2 + 3u * 4 * dists);  // main grids' A*+WA*, each dist grid's A*
  EXPECT_EQ(dist_grid_size(500), 51);
  EXPECT_EQ(dist_grid_size(5000), 501);
  EXPECT_EQ(dist_grid_size(10000), 1001);
  for (const PlannedRun& run : plan.runs) {
    if (run.series != SeriesId::dist) continue;
    EXPECT_EQ(run.grid.size, dist_grid_size(run.value)) << run.key();
    // Start and goal of a testbed sit on opposite edges of the middle row: dist apart.
    EXPECT_EQ(core::CostModel::paper().dist({0, run.grid.size / 2},
                                            {run.grid.size - 1, run.grid.size / 2}),
              static_cast<core::Cost>(run.value));
    EXPECT_EQ(run.params.k, 0);
    EXPECT_EQ(run.weight, 0);
  }
  std::set<std::string> keys;
  for (const PlannedRun& run : plan.runs)
    EXPECT_TRUE(keys.insert(run.key()).second) << run.key();
}

TEST(ExperimentReport, StatsAreMeanSdAndInterpolatedQuantiles) {
  const Stat s = stat_of({4, 1, 3, 2, 5});
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.q1, 2);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.p95, 4.8);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_EQ(stat_of({}).n, 0u);
}

}  // namespace
}  // namespace rstar::cli
