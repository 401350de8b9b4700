#include "experiment/experiment_report.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>

#include "common/report.hpp"
#include "rstar/core/rstar_params.hpp"

namespace rstar::cli {
namespace {

constexpr std::array<core::RStarVariant, 2> kVariantOrder = {core::RStarVariant::paper,
                                                             core::RStarVariant::tail_safe};
constexpr const char* kMasked = "~";
/// Worker CPU of runs planned by a server (--remote): the client cannot see the server's threads.
constexpr const char* kCpuNotMeasured = "not measured (remote)";
/// Our spread "agrees" with the paper's when it lies within this factor of the paper's range.
constexpr double kAgreementFactor = 1.5;

std::string fixed(double v, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

std::string cells_text(double v) {
  return fixed(v, v >= 100 ? 0 : 1);
}
std::string time_text(double ms) {
  const double a = std::abs(ms);
  return fixed(ms, a >= 100 ? 0 : a >= 10 ? 1 : a >= 1 ? 2 : 3);
}
std::string length_text(double v) {
  return fixed(v, 1);
}
std::string ratio_text(double v) {
  return fixed(v, 3);
}
std::string factor_text(double v) {
  return fixed(v, v >= 10 ? 0 : 1) + "×";
}
std::string percent_text(double v) {
  return fixed(v, v >= 10 ? 0 : 1) + " %";
}

std::string pm(const Stat& s, const std::function<std::string(double)>& f) {
  if (s.n == 0) return "–";
  return f(s.mean) + " ± " + f(s.sd);
}

const GroupMetrics* find_group(const Aggregates& a, SeriesId series, double value,
                               std::optional<core::RStarVariant> variant,
                               std::optional<core::TestbedType> type) {
  return a.find({series, value, variant, type});
}

std::vector<core::RStarVariant> variants_in(const ExperimentPlan& plan) {
  std::vector<core::RStarVariant> out;
  for (const core::RStarVariant v : kVariantOrder) {
    if (std::find(plan.design.variants.begin(), plan.design.variants.end(), v) !=
        plan.design.variants.end()) {
      out.push_back(v);
    }
  }
  return out;
}

std::string variant_name(core::RStarVariant v) {
  return std::string(core::to_string(v));
}

/// A metric of a group, as the report tables show it.
enum class Metric : std::uint8_t { cells, time, length };

const Stat& stat_for(const GroupMetrics& g, Metric m) {
  switch (m) {
    case Metric::cells:
      return g.cells_stat;
    case Metric::time:
      return g.time_stat;
    case Metric::length:
      return g.length_stat;
  }
  return g.cells_stat;
}

std::string metric_cell(const GroupMetrics* g, Metric m, bool all_column, bool mask) {
  if (g == nullptr || g->ok == 0) return "–";
  if (m == Metric::time && mask) return kMasked;
  const Stat& s = stat_for(*g, m);
  switch (m) {
    case Metric::cells:
      return pm(s, cells_text);
    case Metric::time:
      return pm(s, time_text);
    case Metric::length: {
      std::string text = pm(s, length_text);
      if (all_column && g->ratio_stat.n > 0) text += " (×" + ratio_text(g->ratio_stat.mean) + ")";
      return text;
    }
  }
  return "–";
}

Metric metric_of(const std::string& name) {
  if (name == "cells") return Metric::cells;
  if (name == "time") return Metric::time;
  return Metric::length;
}

/// Which figure of a group's sample a spread is taken over.
enum class Figure : std::uint8_t { mean, median };

/// A figure over the series' values of the "all types" group of a variant, with its argmin and
/// argmax.
struct Spread {
  bool valid = false;
  double min = 0;
  double max = 0;
  double at_min = 0;
  double at_max = 0;
  double factor() const { return min > 0 ? max / min : 0; }
  double percent() const { return min > 0 ? 100.0 * (max - min) / min : 0; }
  /// Length spreads are in %, the others factors.
  double value(Metric m) const { return m == Metric::length ? percent() : factor(); }
};

std::string spread_text(double value, Metric m) {
  return m == Metric::length ? percent_text(value) : factor_text(value);
}

Spread spread_of(const Aggregates& a, SeriesId series, core::RStarVariant variant, Metric m,
                 Figure f) {
  Spread s;
  for (const double value : series_info(series).values) {
    const GroupMetrics* g = find_group(a, series, value, variant, std::nullopt);
    if (g == nullptr || g->ok == 0) continue;
    const Stat& st = stat_for(*g, m);
    const double v = f == Figure::mean ? st.mean : st.median;
    if (!s.valid || v < s.min) {
      s.min = v;
      s.at_min = value;
    }
    if (!s.valid || v > s.max) {
      s.max = v;
      s.at_max = value;
    }
    s.valid = true;
  }
  return s;
}

std::string verdict(double ours, double low, double high) {
  if (ours >= low / kAgreementFactor && ours <= high * kAgreementFactor) return "agrees";
  return ours > high ? "**larger**" : "**smaller**";
}

std::string series_heading(SeriesId s) {
  return std::string(series_info(s).title);
}

std::string param_eq(SeriesId s, double value) {
  return std::string(series_info(s).parameter) + " = " + format_number(value);
}

/// Best value of a series for a variant under an objective over the "all types" group.
std::optional<double> best_value(const Aggregates& a, SeriesId series, core::RStarVariant variant,
                                 const std::function<double(const GroupMetrics&)>& objective) {
  std::optional<double> best;
  double best_score = std::numeric_limits<double>::infinity();
  for (const double value : series_info(series).values) {
    const GroupMetrics* g = find_group(a, series, value, variant, std::nullopt);
    if (g == nullptr || g->ok == 0 || g->ratio_stat.n == 0) continue;
    const double score = objective(*g);
    if (score < best_score) {
      best_score = score;
      best = value;
    }
  }
  return best;
}

double mean_time_length(const GroupMetrics& g) {
  return g.time_stat.mean * g.ratio_stat.mean;
}
double median_time_length(const GroupMetrics& g) {
  return g.time_stat.median * g.ratio_stat.mean;
}
double cells_length(const GroupMetrics& g) {
  return g.cells_stat.mean * g.ratio_stat.mean;
}

/// A*'s length on each grid of the plan (by grid position), when A* found a path.
std::vector<std::optional<double>> astar_lengths(
    const ExperimentPlan& plan, const std::vector<std::optional<RunOutcome>>& outcomes) {
  std::vector<std::optional<double>> lengths(plan.grids.size());
  std::size_t grid = 0;
  for (const PlannedRun& run : plan.runs) {
    while (grid < plan.grids.size() && !(plan.grids[grid] == run.grid))
      ++grid;
    if (run.algorithm != core::Algorithm::astar) continue;
    const auto& o = outcomes[run.index];
    if (o && o->status == core::Status::ok) lengths[grid] = o->telemetry.length;
  }
  return lengths;
}

void finish(GroupMetrics& g) {
  g.cells_stat = stat_of(g.cells);
  g.time_stat = stat_of(g.time_ms);
  g.cpu_stat = stat_of(g.cpu_ms);
  g.length_stat = stat_of(g.length);
  g.ratio_stat = stat_of(g.ratio);
}

/// The dist series: R* with the bindings against each grid's own A*, by query distance.
void write_dist_section(std::ostream& r, const ExperimentPlan& plan, const Aggregates& a,
                        const ReportOptions& options) {
  const bool mask = options.mask_times;
  auto timed = [mask](const std::string& text) { return mask ? std::string(kMasked) : text; };
  const std::vector<core::RStarVariant> variants = variants_in(plan);
  r << "Each query distance gets grids of its own, generated as the testbed but of side "
       "dist/10 + 1, so that start and goal on opposite edges are dist apart (on grids under "
       "321 cells the obstacles are capped at side/8, tetromino squares at side/16); "
    << plan.design.grids << (plan.design.grids == 1 ? " grid" : " grids")
    << " per type and distance. R* takes every parameter from the bindings; A* runs on the "
       "same grids. Figures are over all grid types.\n\n";
  r << "| dist | side | bindings: Δ, K, m |";
  for (const core::RStarVariant v : variants)
    r << " cells, `" << variant_name(v) << "` |";
  r << " cells, A* |";
  for (const core::RStarVariant v : variants)
    r << " time ms, `" << variant_name(v) << "` |";
  r << " time ms, A* |";
  for (const core::RStarVariant v : variants)
    r << " length / A*, `" << variant_name(v) << "` |";
  r << " not ok |\n|---|---|---|";
  for (std::size_t i = 0; i < 3 * variants.size() + 2; ++i)
    r << "---|";
  r << "---|\n";
  for (const double dist : series_info(SeriesId::dist).values) {
    const core::ResolvedRStarParams p =
        core::resolve_rstar_params({}, 0, static_cast<core::Cost>(dist), core::CostModel::paper());
    r << "| " << format_number(dist) << " | " << dist_grid_size(dist) << " | "
      << format_number(core::CostModel::paper().to_units(p.delta)) << ", " << p.k << ", " << p.m
      << " |";
    const GroupMetrics* astar = find_group(a, SeriesId::dist, dist, std::nullopt, std::nullopt);
    std::size_t not_ok = 0;
    for (const core::RStarVariant v : variants) {
      const GroupMetrics* g = find_group(a, SeriesId::dist, dist, v, std::nullopt);
      r << ' ' << metric_cell(g, Metric::cells, false, mask) << " |";
      if (g != nullptr) not_ok += g->runs - g->ok;
    }
    r << ' ' << metric_cell(astar, Metric::cells, false, mask) << " |";
    for (const core::RStarVariant v : variants) {
      r << ' '
        << metric_cell(find_group(a, SeriesId::dist, dist, v, std::nullopt), Metric::time, false,
                       mask)
        << " |";
    }
    r << ' ' << metric_cell(astar, Metric::time, false, mask) << " |";
    for (const core::RStarVariant v : variants) {
      const GroupMetrics* g = find_group(a, SeriesId::dist, dist, v, std::nullopt);
      r << ' '
        << (g == nullptr || g->ratio_stat.n == 0
                ? std::string("–")
                : ratio_text(g->ratio_stat.mean) + " ± " + ratio_text(g->ratio_stat.sd))
        << " |";
    }
    r << ' ' << not_ok << " |\n";
  }
  r << "\nMedian time (ms):";
  for (const core::RStarVariant v : variants) {
    r << " `" << variant_name(v) << "`";
    for (const double dist : series_info(SeriesId::dist).values) {
      const GroupMetrics* g = find_group(a, SeriesId::dist, dist, v, std::nullopt);
      r << (dist == series_info(SeriesId::dist).values.front() ? " " : ", ")
        << (g == nullptr || g->ok == 0 ? std::string("–") : timed(time_text(g->time_stat.median)));
    }
    r << ';';
  }
  r << "\n\n";
  if (!options.plots_missing.empty()) {
    r << "(No plots: " << options.plots_missing << ".)\n\n";
  } else if (!options.plots_dir.empty()) {
    for (const core::RStarVariant v : variants) {
      r << "![The bindings by query distance, R* " << variant_name(v) << "](" << options.plots_dir
        << "/dist_" << variant_name(v) << ".png)\n";
    }
    r << "\n(SVG beside each PNG.)\n\n";
  }
}

}  // namespace

Stat stat_of(std::vector<double> values) {
  Stat s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0;
  for (const double v : values)
    sum += v;
  s.mean = sum / static_cast<double>(s.n);
  double sq = 0;
  for (const double v : values)
    sq += (v - s.mean) * (v - s.mean);
  s.sd = s.n > 1 ? std::sqrt(sq / static_cast<double>(s.n - 1)) : 0;
  // Linear interpolation between order statistics (type 7, R's default).
  auto quantile = [&values](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  s.min = values.front();
  s.q1 = quantile(0.25);
  s.median = quantile(0.5);
  s.q3 = quantile(0.75);
  s.p95 = quantile(0.95);
  s.max = values.back();
  return s;
}

const GroupMetrics* Aggregates::find(const GroupKey& key) const {
  const auto it = groups.find(key);
  return it == groups.end() ? nullptr : &it->second;
}

Aggregates aggregate(const ExperimentPlan& plan,
                     const std::vector<std::optional<RunOutcome>>& outcomes) {
  Aggregates a;
  const auto astar = astar_lengths(plan, outcomes);
  std::size_t grid = 0;
  std::size_t last_timeout_grid = SIZE_MAX;
  for (const PlannedRun& run : plan.runs) {
    while (grid < plan.grids.size() && !(plan.grids[grid] == run.grid))
      ++grid;
    const auto& o = outcomes[run.index];
    if (!o) continue;
    std::optional<core::RStarVariant> variant;
    if (run.algorithm == core::Algorithm::rstar) variant = run.variant;
    const double time_s = static_cast<double>(o->telemetry.time_us) * 1e-6;
    ++(o->cpu_measured ? a.cpu_measured : a.cpu_unmeasured);
    if (variant) {
      a.rstar_time_s[*variant] += time_s;
      if (o->cpu_measured) a.rstar_cpu_s[*variant] += static_cast<double>(o->cpu_us) * 1e-6;
    } else {
      a.reference_time_s += time_s;
    }
    const bool ok = o->status == core::Status::ok;
    if (o->status == core::Status::timeout) {
      ++a.timeouts;
      a.timeout_keys.push_back(run.key());
      if (o->cpu_measured) a.timeout_cpu_s.push_back(static_cast<double>(o->cpu_us) * 1e-6);
      if (grid != last_timeout_grid) {
        ++a.timeout_grids;
        last_timeout_grid = grid;
      }
    }
    if (!ok) ++a.not_ok;
    if (ok && !o->path_valid) ++a.invalid;

    auto add = [&](GroupMetrics& g) {
      ++g.runs;
      if (o->status == core::Status::timeout) {
        ++g.timeouts;
      } else if (!ok) {
        ++g.other;
      }
      if (!ok) return;
      ++g.ok;
      if (!o->path_valid) ++g.invalid;
      g.cells.push_back(static_cast<double>(o->telemetry.cells));
      g.time_ms.push_back(static_cast<double>(o->telemetry.time_us) * 1e-3);
      if (o->cpu_measured) g.cpu_ms.push_back(static_cast<double>(o->cpu_us) * 1e-3);
      g.length.push_back(o->telemetry.length);
      if (astar[grid] && *astar[grid] > 0) g.ratio.push_back(o->telemetry.length / *astar[grid]);
    };
    add(a.groups[{run.series, run.value, variant, run.grid.type}]);
    add(a.groups[{run.series, run.value, variant, std::nullopt}]);
    if (variant && run.series != SeriesId::dist) add(a.per_variant[*variant]);
  }
  for (auto& [key, g] : a.groups)
    finish(g);
  for (auto& [key, g] : a.per_variant)
    finish(g);
  return a;
}

void write_experiment_csv(std::ostream& out, const ExperimentPlan& plan,
                          const std::vector<std::optional<RunOutcome>>& outcomes) {
  out << "plan_index,key,series,value,grid_type,grid_index,grid_seed,grid_size,algorithm,variant,"
         "seed,"
         "req_weight,req_k,req_delta,req_m,status,cells,expansions,local_searches,avoid_labels,"
         "local_expansions,local_peak_cells,time_us,cpu_us,cost,length,length_ratio,weight,k,delta,"
         "m,"
         "radius_cells,valid,message\n";
  const auto astar = astar_lengths(plan, outcomes);
  std::size_t grid = 0;
  for (const PlannedRun& run : plan.runs) {
    while (grid < plan.grids.size() && !(plan.grids[grid] == run.grid))
      ++grid;
    const auto& o = outcomes[run.index];
    if (!o) continue;
    const core::Telemetry& t = o->telemetry;
    const bool ok = o->status == core::Status::ok;
    std::string message = o->message;
    std::replace(message.begin(), message.end(), '"', '\'');
    out << run.index << ',' << run.key() << ',' << series_info(run.series).name << ','
        << format_number(run.value) << ',' << core::to_string(run.grid.type) << ','
        << run.grid.index << ',' << run.grid.seed() << ','
        << (run.grid.size != 0 ? run.grid.size : plan.design.grid_size) << ','
        << core::to_string(run.algorithm) << ','
        << (run.algorithm == core::Algorithm::rstar ? core::to_string(run.variant) : "") << ','
        << (run.algorithm == core::Algorithm::rstar ? std::to_string(run.seed) : "") << ','
        << format_number(run.weight) << ',' << run.params.k << ','
        << format_number(run.params.delta) << ',' << run.params.m << ','
        << core::to_string(o->status) << ',' << t.cells << ',' << t.expansions << ','
        << t.local_searches << ',' << t.avoid_labels << ',' << t.local_expansions << ','
        << t.local_peak_cells << ',' << t.time_us << ','
        << (o->cpu_measured ? std::to_string(o->cpu_us) : std::string()) << ','
        << format_number(t.cost) << ',' << format_number(t.length) << ','
        << (ok && astar[grid] && *astar[grid] > 0 ? format_number(t.length / *astar[grid]) : "")
        << ',' << format_number(t.weight) << ',' << t.rstar.k << ','
        << format_number(core::CostModel::paper().to_units(t.rstar.delta)) << ',' << t.rstar.m
        << ',' << t.rstar.radius_cells << ',' << (ok ? (o->path_valid ? "1" : "0") : "") << ",\""
        << message << "\"\n";
  }
}

const std::vector<PaperSpread>& paper_spreads() {
  static const std::vector<PaperSpread> spreads = {
      {SeriesId::m, "time", 5, 5, "≈ 5×"},        {SeriesId::m, "cells", 1.5, 1.5, "≈ 1.5×"},
      {SeriesId::k, "cells", 4, 4, "≈ 4×"},       {SeriesId::k, "time", 3, 3, "≈ 3×"},
      {SeriesId::k, "length", 30, 35, "30–35 %"}, {SeriesId::delta, "cells", 4, 4, "≈ 4×"},
      {SeriesId::delta, "time", 10, 10, "≈ 10×"}, {SeriesId::delta, "length", 10, 10, "≈ 10 %"},
  };
  return spreads;
}

std::vector<std::string> plot_names(const ExperimentPlan& plan) {
  std::vector<std::string> names;
  for (const SeriesId s : plan.design.r_star_series()) {
    for (const core::RStarVariant v : variants_in(plan))
      names.push_back(std::string(series_info(s).name) + "_" + variant_name(v));
    if (variants_in(plan).size() > 1 && s != SeriesId::dist) {
      names.push_back(std::string(series_info(s).name) + "_variants");
    }
  }
  return names;
}

std::string experiment_report(const ExperimentPlan& plan,
                              const std::vector<std::optional<RunOutcome>>& outcomes,
                              const Aggregates& a, const SessionInfo& session,
                              const ReportOptions& options) {
  const bool mask = options.mask_times;
  auto timed = [mask](const std::string& text) { return mask ? std::string(kMasked) : text; };
  const ExperimentDesign& d = plan.design;
  const std::vector<core::RStarVariant> variants = variants_in(plan);
  const std::vector<SeriesId> series = d.r_star_series();
  auto has_series = [&series](SeriesId s) {
    return std::find(series.begin(), series.end(), s) != series.end();
  };
  std::ostringstream r;

  // ---- Title and design -------------------------------------------------------------------------
  r << "# R* parameter study: the seed paper's experiment, reproduced\n\n";
  r << "Yakovlev, Baskin & Hramoin (2014) tuned R* (Likhachev & Stentz 2008) on generated grids "
       "and bound its parameters to the query: Δ = dist(s,g)/10, K = max(10, Δ/20), m = Δ/5, "
       "with w = 3 and costs 10/14. This report runs their design with rstar's R* — the variant "
       "**as published** (`paper`, AVOID a sticky flag on the state) and rstar's default "
       "(`tail_safe`, AVOID on the edge plus a successor lattice) side by side — and compares "
       "what we find with what they report.\n\n";
  r << "Produced by `" << session.command_line << "`, OUT being the folder of this report.\n\n";

  const PlanCounts all = count_runs(plan);
  const std::size_t grids = plan.grids.size();
  r << "## Design\n\n";
  r << "- Grids: " << d.grid_size << "×" << d.grid_size << ", at least 30 % blocked, start and "
    << "goal on opposite edges (dist(s,g) = 5000 with costs 10/14 on the middle row), " << d.grids
    << " per type (";
  if (d.grids == 1) {
    r << "index " << d.first_grid;
  } else {
    r << "indices " << d.first_grid << "–" << d.first_grid + d.grids - 1;
  }
  r << ") of ";
  for (std::size_t i = 0; i < d.types.size(); ++i)
    r << (i ? ", " : "") << core::to_string(d.types[i]);
  r << ": " << grids << (grids == 1 ? " grid" : " grids")
    << ". `rect`: random rectangles 3–40 cells; `tetris`: tetrominoes of "
    << "4–12-cell squares; `city`: a Moving AI street map cropped or resampled to the grid, "
       "topped up with small rectangles. Grid i is generated from seed i + 1.\n";
  r << "- Costs 10 (straight) / 14 (diagonal), no corner cutting; w = 3 unless varied.\n";
  r << "- R* variants: ";
  for (std::size_t i = 0; i < variants.size(); ++i)
    r << (i ? ", " : "") << '`' << variant_name(variants[i]) << '`';
  r << "; " << d.seeds << (d.seeds == 1 ? " seed" : " seeds") << " per R* run (the paper ran "
    << "each once).";
  if (std::find(variants.begin(), variants.end(), core::RStarVariant::paper) == variants.end()) {
    r << " R* `paper` (as published) was not run: the default leaves it out, as its tail alone "
         "takes about 2,200 CPU-seconds over the full design (288 of its 8,190 runs hit the 10 s "
         "deadline in tests/experiment/results/report.md); `--variants paper,tail_safe` runs it.";
  }
  r << "\n";
  if (d.params != "paper") {
    const core::RStarBindings b = core::parse_bindings(d.params);
    r << "- Parameter set `" << d.params << "`: Δ = dist/" << format_number(b.a) << ", K = max("
      << b.b << ", Δ/" << format_number(b.c) << "), m = Δ/" << format_number(b.d)
      << ", w = " << format_number(b.w)
      << " wherever a run takes the bindings (the w series for Δ, K and m; the dist series and "
         "the paths for all four); the paper's series keep their fixed values.\n";
  }
  r << "- Series:\n";
  for (const SeriesId s : series) {
    const SeriesInfo& info = series_info(s);
    r << "  - " << info.title << ": " << info.parameter << " ∈ {";
    for (std::size_t i = 0; i < info.values.size(); ++i)
      r << (i ? ", " : "") << format_number(info.values[i]);
    r << "}" << (info.in_paper_count ? "" : " — beyond the paper's 25, counted apart") << ".\n";
  }
  r << "  - References on every grid: A* (optimal) and WA*(3), each run once (no seed).\n";
  std::size_t paper_configs = 0;
  for (const SeriesId s : series) {
    if (series_info(s).in_paper_count) paper_configs += series_info(s).values.size();
  }
  r << "- Runs: " << paper_configs << " of the paper's 25 R* configurations per grid × " << grids
    << (grids == 1 ? " grid × " : " grids × ") << d.seeds << (d.seeds == 1 ? " seed" : " seeds")
    << " = " << count_runs(plan, variants.front()).paper_design
    << " R* runs per variant (the paper: 70 × "
    << "3 × 25 = 5,250); " << all.paper_design << " over " << variants.size()
    << (variants.size() == 1 ? " variant" : " variants") << ", plus " << all.extra_rstar
    << " R* runs of the extra series and " << all.references << " reference runs: " << all.total()
    << " in all.\n";
  r << "- Budget: each run gets a deadline of "
    << format_number(static_cast<double>(d.run_timeout_ms) / 1000.0)
    << " s (recorded as `timeout`) so one pathological run cannot stall the experiment. Means "
       "below are over the runs that found a path; timeouts are counted and listed.\n\n";

  r << "## How it was measured\n\n";
  r << "- *cells*: states in OPEN and CLOSED at the end, as the paper counts them — for A* and "
       "WA* the cells generated, for R* the states of its sparse graph Γ (local searches "
       "excluded). *time*: planning time (`telemetry.time_us`, steady clock) of each run, in ms; "
       "*worker CPU*: the worker thread's CPU time around the same call, which leaves out time "
       "the thread spent descheduled on a busy machine. "
       "*length*: straight moves + √2 · diagonal moves, in cells; (×r) is the mean of "
       "length / A*'s length on the same grid.\n";
  std::size_t workers = 0;
  double wall = 0;
  std::vector<std::string> remotes;
  bool local_sessions = session.sessions.empty();
  for (const RunSession& ses : session.sessions) {
    workers = std::max(workers, ses.workers);
    wall += ses.wall_seconds;
    if (ses.remote.empty()) {
      local_sessions = true;
    } else if (std::find(remotes.begin(), remotes.end(), ses.remote) == remotes.end()) {
      remotes.push_back(ses.remote);
    }
  }
  if (local_sessions || a.cpu_measured > 0) {
    r << "- " << (remotes.empty() ? "Runs" : "Local runs") << " ran on a pool of "
      << timed(std::to_string(workers)) << (workers == 1 ? " worker" : " workers") << " on "
      << session.cores << " usable " << (session.cores == 1 ? "core" : "cores")
      << ", each worker with its own `core::Engine`: the times are per-run planning times, not "
         "throughput. Spread is the standard deviation over grids (and seeds).\n";
  }
  if (!remotes.empty() || a.cpu_unmeasured > 0) {
    r << "- " << (local_sessions || a.cpu_measured > 0 ? "Remote runs" : "Runs")
      << " ran through rstar servers over DDS (`--remote`";
    for (const std::string& text : remotes)
      r << "; " << timed(text);
    r << "), grids by map reference: the times are the servers' planning times; worker CPU is "
      << kCpuNotMeasured << " for " << a.cpu_unmeasured << " of "
      << a.cpu_unmeasured + a.cpu_measured << " runs"
      << (a.cpu_measured > 0 ? " (the CPU figures below are over the others)" : "")
      << ". Spread is the standard deviation over grids (and seeds).\n";
  }
  r << "- Machine: " << (session.cpu.empty() ? std::string("unknown CPU") : session.cpu)
    << ", shared: other engineers' builds and tests ran on it. Wall time "
    << timed(fixed(wall, 0) + " s");
  if (mask) {
    r << " (sessions: ~).\n";
  } else {
    r << " in " << session.sessions.size()
      << (session.sessions.size() == 1 ? " session" : " sessions")
      << " (a session killed before its end is not counted):\n";
    for (const RunSession& ses : session.sessions) {
      r << "  - started " << ses.started_at << ": " << ses.runs << " runs in "
        << fixed(ses.wall_seconds, 0) << " s on " << ses.workers
        << (ses.workers == 1 ? " worker" : " workers") << "; 1-minute load average "
        << fixed(ses.load.at_start, 2) << " at the start, " << fixed(ses.load.at_end, 2)
        << " at the end, mean " << fixed(ses.load.mean, 2) << " and max " << fixed(ses.load.max, 2)
        << " over " << ses.load.count << " samples (our workers account for " << ses.workers
        << " of it).\n";
    }
  }
  r << "- Total planning time: ";
  for (const core::RStarVariant v : variants) {
    const auto it = a.rstar_time_s.find(v);
    const auto cpu = a.rstar_cpu_s.find(v);
    r << "R* `" << variant_name(v) << "` "
      << timed(fixed(it == a.rstar_time_s.end() ? 0 : it->second, 1) + " s") << " (worker CPU "
      << (a.cpu_measured == 0
              ? std::string(kCpuNotMeasured)
              : timed(fixed(cpu == a.rstar_cpu_s.end() ? 0 : cpu->second, 1) + " s"))
      << "), ";
  }
  r << "references " << timed(fixed(a.reference_time_s, 1) + " s") << ". Timeouts: " << a.timeouts
    << "; other failures: " << a.not_ok - a.timeouts << "; invalid paths: " << a.invalid << ".\n\n";

  // ---- The two variants side by side ------------------------------------------------------------
  std::optional<std::pair<SeriesId, double>> bindings;
  if (has_series(SeriesId::w)) {
    bindings = {SeriesId::w, 3};
  } else if (has_series(SeriesId::delta_k10)) {
    bindings = {SeriesId::delta_k10, 500};
  }
  if (bindings || !a.per_variant.empty()) {
    r << "## R* as published and R* tail-safe, side by side\n\n";
  }
  auto side_by_side = [&](const std::string& caption,
                          const std::function<const GroupMetrics*(core::RStarVariant)>& rstar,
                          bool with_references) {
    r << caption << "\n\n| | ";
    for (const core::RStarVariant v : variants)
      r << "R* `" << variant_name(v) << "` | ";
    if (with_references) r << "A* | WA*(3) |";
    r << "\n|---|";
    for (std::size_t i = 0; i < variants.size() + (with_references ? 2 : 0); ++i)
      r << "---|";
    r << '\n';
    std::vector<const GroupMetrics*> cols;
    for (const core::RStarVariant v : variants)
      cols.push_back(rstar(v));
    if (with_references) {
      cols.push_back(find_group(a, SeriesId::reference, 1, std::nullopt, std::nullopt));
      cols.push_back(
          find_group(a, SeriesId::reference, kReferenceWeight, std::nullopt, std::nullopt));
    }
    auto row = [&](const std::string& name,
                   const std::function<std::string(const GroupMetrics&)>& f) {
      r << "| " << name << " | ";
      for (const GroupMetrics* g : cols)
        r << (g == nullptr ? std::string("–") : f(*g)) << " | ";
      r << '\n';
    };
    row("runs (found a path / timed out)", [](const GroupMetrics& g) {
      return std::to_string(g.runs) + " (" + std::to_string(g.ok) + " / " +
             std::to_string(g.timeouts) + ")";
    });
    row("cells, mean ± sd", [](const GroupMetrics& g) { return pm(g.cells_stat, cells_text); });
    row("time ms, mean ± sd",
        [&](const GroupMetrics& g) { return timed(pm(g.time_stat, time_text)); });
    row("time ms, median / p95 / max", [&](const GroupMetrics& g) {
      return timed(time_text(g.time_stat.median) + " / " + time_text(g.time_stat.p95) + " / " +
                   time_text(g.time_stat.max));
    });
    row("worker CPU ms, mean / median / max", [&](const GroupMetrics& g) {
      if (g.cpu_ms.empty() && g.ok > 0) return std::string(kCpuNotMeasured);
      return timed(time_text(g.cpu_stat.mean) + " / " + time_text(g.cpu_stat.median) + " / " +
                   time_text(g.cpu_stat.max));
    });
    row("length / A*, mean (max)", [](const GroupMetrics& g) {
      return ratio_text(g.ratio_stat.mean) + " (" + ratio_text(g.ratio_stat.max) + ")";
    });
    r << '\n';
  };
  if (bindings) {
    side_by_side(
        "At the paper's bindings (" + param_eq(bindings->first, bindings->second) + " of " +
            series_heading(bindings->first) + ": Δ = 500, K = 25, m = 100, w = 3), on every grid:",
        [&](core::RStarVariant v) {
          return find_group(a, bindings->first, bindings->second, v, std::nullopt);
        },
        true);
  }
  if (!a.per_variant.empty()) {
    side_by_side(
        "Over every R* run of the design (all series and values):",
        [&](core::RStarVariant v) {
          const auto it = a.per_variant.find(v);
          return it == a.per_variant.end() ? nullptr : &it->second;
        },
        false);
  }
  // The paper's study proper: any series but dist.
  const bool study =
      std::any_of(series.begin(), series.end(), [](SeriesId s) { return s != SeriesId::dist; });

  // ---- Spreads: the paper's and ours ------------------------------------------------------------
  if (study) {
    r << "## The paper's findings and ours\n\n";
    r << "The spread of a series is its largest figure over its values divided by its smallest "
         "(for length, how much larger in %), on the figures over all grid types: the means, as "
         "the paper reports them, and the medians, which a few very slow runs cannot move. "
         "\"agrees\" means ours is within "
      << fixed(kAgreementFactor, 1) << "× of the paper's figure; (x vs y) names the value with the "
      << "largest figure and the one with the smallest.\n\n";
    r << "| series | metric | paper |";
    for (const core::RStarVariant v : variants)
      r << " ours, `" << variant_name(v) << "`, means | ours, `" << variant_name(v)
        << "`, medians |";
    r << "\n|---|---|---|";
    for (std::size_t i = 0; i < 2 * variants.size(); ++i)
      r << "---|";
    r << '\n';
    for (const PaperSpread& p : paper_spreads()) {
      std::vector<SeriesId> rows = {p.series};
      if (p.series == SeriesId::delta) rows.push_back(SeriesId::delta_k10);
      for (const SeriesId s : rows) {
        if (!has_series(s)) continue;
        const Metric metric = metric_of(p.metric);
        r << "| " << (s == SeriesId::delta_k10 ? "Δ, K = max(10, Δ/20)" : series_info(s).parameter)
          << " | " << p.metric << " | " << p.text << " |";
        for (const core::RStarVariant v : variants) {
          for (const Figure f : {Figure::mean, Figure::median}) {
            const Spread sp = spread_of(a, s, v, metric, f);
            std::string cell;
            if (!sp.valid) {
              cell = "–";
            } else {
              const double ours = sp.value(metric);
              cell = spread_text(ours, metric) + " (" + format_number(sp.at_max) + " vs " +
                     format_number(sp.at_min) + "): " + verdict(ours, p.low, p.high);
              if (metric == Metric::time) cell = timed(cell);
            }
            r << ' ' << cell << " |";
          }
        }
        r << '\n';
      }
    }
    r << '\n';

    // ---- Choices
    // ----------------------------------------------------------------------------------
    r << "## The paper's choices and the best values here\n\n";
    r << "The paper chose w = 3, m = Δ/5, K = Δ/20 and Δ = dist/10 (at dist 5000: m = 100, "
         "K = 25, Δ = 500). The scalar objective we choose is **time × length/A***, lower is "
         "better: the time a path costs, discounted by how much longer than optimal it is — on the "
         "mean time (what the paper reports) and on the median time (what a typical query sees). "
         "Cells × length/A* is shown too, as a machine-independent stand-in for time.\n\n";
    r << "| series | paper's choice | variant | best by mean time × length | best by median time × "
         "length | best by mean cells × length |\n|---|---|---|---|---|---|\n";
    for (const SeriesId s : series) {
      std::string choice;
      switch (s) {
        case SeriesId::w:
          choice = "w = 3";
          break;
        case SeriesId::m:
          choice = "m = Δ/5 = 100";
          break;
        case SeriesId::k:
          choice = "K = Δ/20 = 25";
          break;
        case SeriesId::delta:
        case SeriesId::delta_k10:
          choice = "Δ = dist/10 = 500";
          break;
        case SeriesId::dist:
        case SeriesId::reference:
          break;
      }
      if (choice.empty()) continue;
      for (const core::RStarVariant v : variants) {
        auto best_text = [&](const std::function<double(const GroupMetrics&)>& objective) {
          const auto best = best_value(a, s, v, objective);
          return best ? param_eq(s, *best) : std::string("–");
        };
        r << "| " << series_heading(s) << " | " << choice << " | `" << variant_name(v) << "` | "
          << timed(best_text(mean_time_length)) << " | " << timed(best_text(median_time_length))
          << " | " << best_text(cells_length) << " |\n";
      }
    }
    r << '\n';
  }

  // ---- Per series -------------------------------------------------------------------------------
  for (const SeriesId s : series) {
    const SeriesInfo& info = series_info(s);
    r << "## " << info.title << "\n\n";
    if (s == SeriesId::dist) {
      write_dist_section(r, plan, a, options);
      continue;
    }
    for (const Metric metric : {Metric::cells, Metric::time, Metric::length}) {
      const char* name = metric == Metric::cells  ? "Cells"
                         : metric == Metric::time ? "Time (ms)"
                                                  : "Length (cells)";
      r << "**" << name << "**, mean ± sd per grid type and over all types:\n\n| " << info.parameter
        << " |";
      for (const core::RStarVariant v : variants) {
        for (const core::TestbedType t : d.types)
          r << ' ' << variant_name(v) << ": " << core::to_string(t) << " |";
        r << ' ' << variant_name(v) << ": all |";
      }
      r << "\n|---|";
      for (std::size_t i = 0; i < variants.size() * (d.types.size() + 1); ++i)
        r << "---|";
      r << '\n';
      auto row = [&](const std::string& label,
                     const std::function<const GroupMetrics*(
                         core::RStarVariant, std::optional<core::TestbedType>)>& group) {
        r << "| " << label << " |";
        for (const core::RStarVariant v : variants) {
          for (const core::TestbedType t : d.types)
            r << ' ' << metric_cell(group(v, t), metric, false, mask) << " |";
          r << ' ' << metric_cell(group(v, std::nullopt), metric, true, mask) << " |";
        }
        r << '\n';
      };
      for (const double value : info.values) {
        row(format_number(value), [&](core::RStarVariant v, std::optional<core::TestbedType> t) {
          return find_group(a, s, value, v, t);
        });
      }
      row("A*", [&](core::RStarVariant, std::optional<core::TestbedType> t) {
        return find_group(a, SeriesId::reference, 1, std::nullopt, t);
      });
      row("WA*(3)", [&](core::RStarVariant, std::optional<core::TestbedType> t) {
        return find_group(a, SeriesId::reference, kReferenceWeight, std::nullopt, t);
      });
      r << '\n';
    }
    // Runs that did not find a path.
    std::ostringstream failures;
    for (const core::RStarVariant v : variants) {
      for (const double value : info.values) {
        const GroupMetrics* g = find_group(a, s, value, v, std::nullopt);
        if (g != nullptr && g->ok < g->runs) {
          failures << " `" << variant_name(v) << "` at " << param_eq(s, value) << ": "
                   << g->timeouts << " timeouts, " << g->other << " other;";
        }
      }
    }
    if (!failures.str().empty()) r << "Runs without a path:" << failures.str() << "\n\n";
    if (!options.plots_missing.empty()) {
      r << "(No plots: " << options.plots_missing << ".)\n\n";
    } else if (!options.plots_dir.empty()) {
      for (const core::RStarVariant v : variants) {
        const std::string file = std::string(info.name) + "_" + variant_name(v);
        r << "![" << info.title << ", R* " << variant_name(v) << ": cells, time and length against "
          << info.parameter << "](" << options.plots_dir << '/' << file << ".png)\n";
      }
      if (variants.size() > 1) {
        r << "![" << info.title << ": the variants' averages side by side](" << options.plots_dir
          << '/' << info.name << "_variants.png)\n";
      }
      r << "\n(SVG beside each PNG.)\n\n";
    }
  }

  // ---- Paths ------------------------------------------------------------------------------------
  if (!options.paths_dir.empty()) {
    r << "## Paths\n\n";
    r << "The first grid of each type with A*'s path (magenta), R* `paper`'s (blue) and R* "
         "`tail_safe`'s (orange) at the bindings (seed 1); start green, goal red.\n\n";
    for (const core::TestbedType t : d.types) {
      const GridId grid{t, d.first_grid};
      r << "**" << grid.name() << "**:";
      for (const PlannedRun& run : plan.runs) {
        if (!(run.grid == grid)) continue;
        const bool is_astar = run.algorithm == core::Algorithm::astar;
        const bool is_bindings = run.algorithm == core::Algorithm::rstar && run.seed == 1 &&
                                 bindings && run.series == bindings->first &&
                                 run.value == bindings->second;
        if (!is_astar && !is_bindings) continue;
        const auto& o = outcomes[run.index];
        if (!o) continue;
        r << ' ' << (is_astar ? std::string("A*") : "R* `" + variant_name(run.variant) + "`") << ' '
          << (o->status == core::Status::ok ? length_text(o->telemetry.length)
                                            : std::string(core::to_string(o->status)))
          << ';';
      }
      r << "\n\n![" << grid.name() << "](" << options.paths_dir << '/' << core::to_string(t)
        << ".png)\n\n";
    }
  }

  // ---- Where we agree, where we do not, and why -------------------------------------------------
  if (study) {
    r << "## Reading the comparison\n\n";
    std::map<std::pair<core::RStarVariant, Figure>, std::pair<std::size_t, std::size_t>> tally;
    std::ostringstream lines;
    for (const PaperSpread& p : paper_spreads()) {
      if (!has_series(p.series)) continue;
      const Metric metric = metric_of(p.metric);
      if (metric == Metric::time && mask) continue;
      std::ostringstream line;
      bool any = false;
      for (const core::RStarVariant v : variants) {
        std::string words;
        for (const Figure f : {Figure::mean, Figure::median}) {
          const Spread sp = spread_of(a, p.series, v, metric, f);
          if (!sp.valid) continue;
          std::string word = verdict(sp.value(metric), p.low, p.high);
          auto& [agreed, compared] = tally[{v, f}];
          ++compared;
          if (word == "agrees") ++agreed;
          word.erase(std::remove(word.begin(), word.end(), '*'), word.end());
          words += std::string(words.empty() ? "" : ", ") +
                   (f == Figure::mean ? "means " : "medians ") + word;
        }
        if (words.empty()) continue;
        line << (any ? "; `" : " `") << variant_name(v) << "` " << words;
        any = true;
      }
      if (any) {
        lines << "- " << series_info(p.series).parameter << ", " << p.metric << " (paper " << p.text
              << "):" << line.str() << ".\n";
      }
    }
    r << "Agreement with the spreads the paper states"
      << (mask ? " (time figures left out here)" : "") << ":";
    bool first_tally = true;
    for (const core::RStarVariant v : variants) {
      for (const Figure f : {Figure::mean, Figure::median}) {
        const auto it = tally.find({v, f});
        if (it == tally.end()) continue;
        r << (first_tally ? " " : ", ") << '`' << variant_name(v) << "` "
          << (f == Figure::mean ? "means " : "medians ") << it->second.first << " of "
          << it->second.second;
        first_tally = false;
      }
    }
    r << (first_tally ? " none compared" : "") << ".\n\n" << lines.str() << '\n';
    r << "Why figures may differ:\n\n"
         "- **Hardware and A\\***: absolute times are not comparable with 2014's; ratios are. Our "
         "A* uses an exact bucket queue (the 10/14 costs make f-buckets exact), several times "
         "faster "
         "than the usual binary heap, so R* has a harder reference to beat; and R*'s high-level "
         "OPEN is a heap over few states, while its local searches use the same fast kernel as "
         "A*.\n"
         "- **Time spreads follow the tail**: with `paper`'s sticky AVOID a few grids take orders "
         "of magnitude longer than the median (see the side-by-side table); a mean over the grids "
         "is "
         "dominated by them, so time spreads of `paper` depend on which grids hit the tail. "
         "`tail_safe` removes that tail, and its spreads show the parameters' effect more "
         "directly.\n"
         "- **Choices the papers leave open**: how a failed local search updates its edge (here: "
         "the smallest f left in its OPEN, as in SBPL), how successors are drawn (K distinct free "
         "cells of the midpoint circle of radius Δ/10), ties, and when the goal joins Γ. Each "
         "moves cells and time; none changes what R* guarantees.\n"
         "- **The lattice**: `tail_safe` snaps successors to a lattice of spacing radius/4, so a "
         "circle holds only about 25 distinct successors; K beyond that changes nothing, which "
         "flattens its K series by design.\n"
         "- **Grids**: our generators follow the paper's description, not its files; `city` "
         "grids come from five Moving AI street maps, so the city type has less variety than the "
         "paper's.\n"
         "- **Timeouts**: runs cut off at the deadline are excluded from the means, which "
         "flatters the variant that times out.\n\n";
  }

  if (!a.timeout_keys.empty()) {
    const Stat cpu = stat_of(a.timeout_cpu_s);
    r << "## Timeouts\n\n"
      << a.timeout_keys.size() << " runs, on " << a.timeout_grids
      << (a.timeout_grids == 1 ? " grid" : " grids") << ", hit the "
      << format_number(static_cast<double>(d.run_timeout_ms) / 1000.0)
      << " s deadline (steady clock). ";
    if (a.timeout_cpu_s.empty()) {
      r << "Their worker CPU time is " << kCpuNotMeasured
        << "; a server counts the deadline from a request's arrival, its queue wait included";
    } else {
      r << "When cut off they had had " << timed(fixed(cpu.mean, 1) + " s")
        << " of worker CPU time on average (median " << timed(fixed(cpu.median, 1) + " s")
        << ", max " << timed(fixed(cpu.max, 1) + " s") << ")";
    }
    r << ": on a loaded machine the deadline cuts runs that an idle one would finish, so the "
         "number of timeouts depends on the load as well as on the variant.\n\n";
    r << "| series |";
    for (const core::RStarVariant v : variants)
      r << " timeouts, `" << variant_name(v) << "` |";
    r << "\n|---|";
    for (std::size_t i = 0; i < variants.size(); ++i)
      r << "---|";
    r << '\n';
    for (const SeriesId s : series) {
      r << "| " << series_heading(s) << " |";
      for (const core::RStarVariant v : variants) {
        std::size_t n = 0;
        std::size_t runs = 0;
        for (const double value : series_info(s).values) {
          if (const GroupMetrics* g = find_group(a, s, value, v, std::nullopt)) {
            n += g->timeouts;
            runs += g->runs;
          }
        }
        r << ' ' << n << " of " << runs << " |";
      }
      r << '\n';
    }
    r << "\nThe first of them:";
    constexpr std::size_t kListed = 40;
    for (std::size_t i = 0; i < a.timeout_keys.size() && i < kListed; ++i)
      r << (i ? ", " : " ") << '`' << a.timeout_keys[i] << '`';
    if (a.timeout_keys.size() > kListed) r << ", …";
    r << ".\n\n";
  }
  return r.str();
}

}  // namespace rstar::cli
