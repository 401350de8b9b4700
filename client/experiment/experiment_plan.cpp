#include "experiment/experiment_plan.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/report.hpp"

namespace rstar::cli {
namespace {

// The paper's fixed values (cost units with costs 10/14).
constexpr double kFixedDelta = 500;
constexpr std::int32_t kSeries1K = 50;
constexpr std::int64_t kSeries2M = 100;

const std::vector<SeriesInfo>& series_table() {
  // {id, name, parameter, title, in the paper's 25, run by default, values}
  static const std::vector<SeriesInfo> table = {
      {SeriesId::w,
       "w",
       "w",
       "Preliminary: the weight w, with the bindings",
       false,
       true,
       {1.5, 2, 3, 4, 5}},
      {SeriesId::m,
       "m",
       "m",
       "Series 1: the local-search limit m (Δ = 500, K = 50)",
       true,
       true,
       {50, 75, 100, 200, 300, 500, 750, 1000}},
      {SeriesId::k,
       "k",
       "K",
       "Series 2: the number of successors K (Δ = 500, m = 100)",
       true,
       true,
       {3, 5, 7, 10, 25, 50, 70, 100}},
      {SeriesId::delta,
       "delta",
       "Δ",
       "Series 3: the successor distance Δ (m = Δ/5, K = Δ/20)",
       true,
       true,
       {50, 100, 200, 300, 500, 750, 1000, 1500, 2500}},
      {SeriesId::delta_k10,
       "delta_k10",
       "Δ",
       "Series 3 with the binding K = max(10, Δ/20) (m = Δ/5)",
       false,
       true,
       {50, 100, 200, 300, 500, 750, 1000, 1500, 2500}},
      {SeriesId::dist,
       "dist",
       "dist",
       "Beyond the paper: the bindings at query distances 500 to 10,000",
       false,
       false,
       {500, 1000, 2000, 3000, 5000, 7500, 10000}},
      {SeriesId::reference,
       "reference",
       "algorithm",
       "References: A* (optimal) and WA*(3)",
       false,
       true,
       {1, kReferenceWeight}},
  };
  return table;
}

std::string value_text(double v) {
  return format_number(v);
}

}  // namespace

std::span<const SeriesInfo> all_series() {
  return series_table();
}

const SeriesInfo& series_info(SeriesId id) {
  for (const SeriesInfo& s : series_table()) {
    if (s.id == id) return s;
  }
  throw std::logic_error("unknown series id");
}

SeriesId parse_series(std::string_view text) {
  if (text == "w" || text == "prelim" || text == "0") return SeriesId::w;
  if (text == "m" || text == "1") return SeriesId::m;
  if (text == "k" || text == "K" || text == "2") return SeriesId::k;
  if (text == "delta" || text == "3") return SeriesId::delta;
  if (text == "delta_k10" || text == "3b") return SeriesId::delta_k10;
  if (text == "dist") return SeriesId::dist;
  throw std::invalid_argument(
      "unknown series '" + std::string(text) +
      "': expected w (or prelim), m (1), k (2), delta (3), delta_k10 (3b) or dist");
}

std::vector<SeriesId> ExperimentDesign::r_star_series() const {
  std::vector<SeriesId> out;
  for (const SeriesInfo& s : series_table()) {
    if (s.id == SeriesId::reference) continue;
    const bool chosen = series.empty()
                            ? s.by_default
                            : std::find(series.begin(), series.end(), s.id) != series.end();
    if (chosen) out.push_back(s.id);
  }
  return out;
}

std::string ExperimentDesign::fingerprint() const {
  std::ostringstream f;
  f << "series=";
  for (const SeriesId s : r_star_series())
    f << series_info(s).name << ';';
  f << " types=";
  for (const core::TestbedType t : types)
    f << core::to_string(t) << ';';
  f << " grids=" << first_grid << '+' << grids << " seeds=" << seeds << " variants=";
  for (const core::RStarVariant v : variants)
    f << core::to_string(v) << ';';
  f << " size=" << grid_size << " timeout_ms=" << run_timeout_ms << " costs=10,14";
  if (params != "paper") f << " params=" << params;  // older records carry no params: paper
  return f.str();
}

std::string GridId::name() const {
  std::string n = std::string(core::to_string(type)) + "/" + std::to_string(index);
  if (size != 0) n += "@" + std::to_string(size);
  return n;
}

std::int32_t dist_grid_size(double dist) {
  return static_cast<std::int32_t>(dist / 10) + 1;
}

std::string PlannedRun::key() const {
  if (series == SeriesId::reference) {
    return "ref:" + std::string(core::to_string(algorithm)) + "/" + grid.name();
  }
  if (algorithm != core::Algorithm::rstar) {
    return std::string(series_info(series).name) + "=" + value_text(value) + ":" +
           std::string(core::to_string(algorithm)) + "/" + grid.name();
  }
  return std::string(series_info(series).name) + "=" + value_text(value) + "/" + grid.name() + "/" +
         std::string(core::to_string(variant)) + "/s" + std::to_string(seed);
}

SeriesPoint series_point(SeriesId series, double value) {
  SeriesPoint p;
  switch (series) {
    case SeriesId::w:
      p.weight = value;  // Δ, K and m from the bindings
      break;
    case SeriesId::dist:
      break;  // all from the bindings
    case SeriesId::m:
      p.params = {kSeries1K, kFixedDelta, static_cast<std::int64_t>(value)};
      break;
    case SeriesId::k:
      p.params = {static_cast<std::int32_t>(value), kFixedDelta, kSeries2M};
      break;
    case SeriesId::delta:
    case SeriesId::delta_k10: {
      // K = Δ/20 rounded down, at least 1 (Δ = 50 gives 2); the binding's floor of 10 only in
      // delta_k10.
      auto k = std::max(1, static_cast<std::int32_t>(std::floor(value / 20)));
      if (series == SeriesId::delta_k10) k = std::max(10, k);
      p.params = {k, value, static_cast<std::int64_t>(std::floor(value / 5))};
      break;
    }
    case SeriesId::reference:
      p.weight = value;
      break;
  }
  return p;
}

ExperimentPlan expand_plan(const ExperimentDesign& design) {
  if (design.types.empty()) throw std::invalid_argument("the experiment needs a grid type");
  if (design.grids < 1) throw std::invalid_argument("the experiment needs at least one grid");
  if (design.first_grid < 0) throw std::invalid_argument("grid indices start at 0");
  if (design.seeds < 1) throw std::invalid_argument("--seeds must be at least 1");
  if (design.variants.empty()) throw std::invalid_argument("the experiment needs an R* variant");
  if (design.grid_size < 16) throw std::invalid_argument("grids must be at least 16x16");
  if (design.run_timeout_ms < 1) throw std::invalid_argument("the run timeout must be positive");
  (void)core::parse_bindings(design.params);

  ExperimentPlan plan;
  plan.design = design;
  const std::vector<SeriesId> series = design.r_star_series();
  for (const core::TestbedType type : design.types) {
    for (std::int32_t i = 0; i < design.grids; ++i)
      plan.grids.push_back({type, design.first_grid + i});
  }
  auto add = [&plan](PlannedRun run) {
    run.index = static_cast<std::uint32_t>(plan.runs.size());
    plan.runs.push_back(run);
  };
  for (const GridId& grid : plan.grids) {
    PlannedRun astar;
    astar.series = SeriesId::reference;
    astar.value = 1;
    astar.grid = grid;
    astar.algorithm = core::Algorithm::astar;
    astar.seed = 0;
    add(astar);
    PlannedRun wastar = astar;
    wastar.value = kReferenceWeight;
    wastar.algorithm = core::Algorithm::wastar;
    wastar.weight = kReferenceWeight;
    add(wastar);
    for (const core::RStarVariant variant : design.variants) {
      for (const SeriesId s : series) {
        if (s == SeriesId::dist) continue;  // on grids of its own, below
        for (const double value : series_info(s).values) {
          const SeriesPoint point = series_point(s, value);
          for (std::int32_t seed = 1; seed <= design.seeds; ++seed) {
            PlannedRun run;
            run.series = s;
            run.value = value;
            run.grid = grid;
            run.algorithm = core::Algorithm::rstar;
            run.variant = variant;
            run.seed = static_cast<std::uint64_t>(seed);
            run.weight = point.weight;
            run.params = point.params;
            add(run);
          }
        }
      }
    }
  }
  if (std::find(series.begin(), series.end(), SeriesId::dist) != series.end()) {
    for (const core::TestbedType type : design.types) {
      for (const double dist : series_info(SeriesId::dist).values) {
        for (std::int32_t i = 0; i < design.grids; ++i) {
          const GridId grid{type, design.first_grid + i, dist_grid_size(dist)};
          plan.grids.push_back(grid);
          PlannedRun astar;
          astar.series = SeriesId::dist;
          astar.value = dist;
          astar.grid = grid;
          astar.algorithm = core::Algorithm::astar;
          astar.seed = 0;
          add(astar);
          for (const core::RStarVariant variant : design.variants) {
            for (std::int32_t seed = 1; seed <= design.seeds; ++seed) {
              PlannedRun run = astar;
              run.algorithm = core::Algorithm::rstar;
              run.variant = variant;
              run.seed = static_cast<std::uint64_t>(seed);
              add(run);
            }
          }
        }
      }
    }
  }
  return plan;
}

PlanCounts count_runs(const ExperimentPlan& plan, std::optional<core::RStarVariant> variant) {
  PlanCounts c;
  for (const PlannedRun& run : plan.runs) {
    if (run.series == SeriesId::reference || run.algorithm != core::Algorithm::rstar) {
      ++c.references;
      continue;
    }
    if (variant && run.variant != *variant) continue;
    if (run.counts_in_paper_design()) {
      ++c.paper_design;
    } else {
      ++c.extra_rstar;
    }
  }
  return c;
}

}  // namespace rstar::cli
