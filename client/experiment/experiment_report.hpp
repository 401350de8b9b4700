#pragma once
// What an experiment produces from its runs: the CSV of every run, the aggregates (per series,
// value, variant and grid type), the Markdown report, and the data behind the plots.
//
// The report is a pure function of the plan, the outcomes and the session facts: the same runs
// give the same report except for the figures that measure time (planning times, the wall time,
// the machine's load), and with ReportOptions::mask_times those are written as "~", so two reports
// of the same runs (say, an uninterrupted one and a resumed one) are byte-identical.

#include <cstddef>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "experiment/experiment_plan.hpp"
#include "experiment/experiment_run.hpp"

namespace rstar::cli {

/// Mean, standard deviation (n − 1) and order statistics of a sample; zeros when empty.
struct Stat {
  std::size_t n = 0;
  double mean = 0;
  double sd = 0;
  double min = 0;
  double q1 = 0;
  double median = 0;
  double q3 = 0;
  double p95 = 0;
  double max = 0;
};
Stat stat_of(std::vector<double> values);

/// The runs of one group. Means are over ok runs; the others are counted.
struct GroupMetrics {
  std::size_t runs = 0;
  std::size_t ok = 0;
  std::size_t timeouts = 0;
  std::size_t other = 0;    ///< neither ok nor timeout
  std::size_t invalid = 0;  ///< ok with a path that fails core::check_path
  std::vector<double> cells;
  std::vector<double> time_ms;
  std::vector<double> length;
  std::vector<double> ratio;   ///< length / A*'s length on the same grid
  std::vector<double> cpu_ms;  ///< the worker thread's CPU time, where measured (not remote)
  Stat cells_stat;
  Stat time_stat;
  Stat cpu_stat;
  Stat length_stat;
  Stat ratio_stat;
};

/// Group of runs: one series value of one R* variant (or a reference algorithm) on one grid type,
/// or on all types (type = nullopt).
struct GroupKey {
  SeriesId series = SeriesId::reference;
  double value = 0;
  /// R* variant; nullopt for the references (value 1 = A*, 3 = WA*(3)).
  std::optional<core::RStarVariant> variant;
  std::optional<core::TestbedType> type;
  friend auto operator<=>(const GroupKey&, const GroupKey&) = default;
};

struct Aggregates {
  std::map<GroupKey, GroupMetrics> groups;
  /// Sum of planning times per variant over the R* runs, and over the references, in seconds.
  std::map<core::RStarVariant, double> rstar_time_s;
  /// The same as worker CPU time, over the runs where it was measured.
  std::map<core::RStarVariant, double> rstar_cpu_s;
  /// Recorded runs whose worker CPU was not measured (planned by a server: --remote).
  std::size_t cpu_unmeasured = 0;
  std::size_t cpu_measured = 0;
  /// Every R* run of a variant, all series together.
  std::map<core::RStarVariant, GroupMetrics> per_variant;
  double reference_time_s = 0;
  std::size_t timeouts = 0;
  std::size_t not_ok = 0;
  std::size_t invalid = 0;
  /// The keys of the runs that timed out, in plan order.
  std::vector<std::string> timeout_keys;
  /// The worker CPU time (s) each timed-out run had used when it was cut off (where measured).
  std::vector<double> timeout_cpu_s;
  /// Grids on which some run timed out.
  std::size_t timeout_grids = 0;

  const GroupMetrics* find(const GroupKey& key) const;
};

/// Aggregates the recorded outcomes (missing runs are skipped).
Aggregates aggregate(const ExperimentPlan& plan,
                     const std::vector<std::optional<RunOutcome>>& outcomes);

/// `plan_index,key,series,value,grid_type,grid_index,grid_seed,algorithm,variant,seed,` then the
/// requested `req_weight,req_k,req_delta,req_m`, then `status,cells,expansions,local_searches,`
/// `avoid_labels,local_expansions,local_peak_cells,time_us,cpu_us,cost,length,length_ratio,` and
/// the parameters used `weight,k,delta,m,radius_cells`, then `valid,message`. One row per recorded
/// run, in plan order; length_ratio is length / A*'s length on the same grid.
void write_experiment_csv(std::ostream& out, const ExperimentPlan& plan,
                          const std::vector<std::optional<RunOutcome>>& outcomes);

/// One invocation of the command that ran runs (a resumed experiment has several), as kept in
/// the --out folder's sessions.jsonl.
struct RunSession {
  std::string started_at;  ///< local time, "2025-01-31 14:05 UTC"
  double wall_seconds = 0;
  std::size_t runs = 0;
  std::size_t workers = 0;  ///< the local pool's workers, or the requests in flight (remote)
  LoadSamples load;
  /// --remote: which servers planned the runs ("1 server (2 workers), 4 requests in flight, ...");
  /// empty for the local pool.
  std::string remote;
};

/// Facts about the sessions that ran the experiment, for the report.
struct SessionInfo {
  std::string command_line;
  std::size_t cores = 0;
  std::string cpu;
  std::vector<RunSession> sessions;
};

struct ReportOptions {
  bool mask_times = false;
  /// Relative to the report: where the plots and the path pictures are; empty = none drawn.
  std::string plots_dir = "plots";
  std::string paths_dir = "paths";
  /// Why the plots are missing (gnuplot absent, --no-plots); empty when they were drawn.
  std::string plots_missing;
};

/// The paper's stated spreads and choices, in the report and tests.
struct PaperSpread {
  SeriesId series;
  std::string metric;  ///< "cells", "time" or "length"
  double low;          ///< factor (max/min), or percent for length
  double high;
  std::string text;
};
const std::vector<PaperSpread>& paper_spreads();

/// The report as Markdown.
std::string experiment_report(const ExperimentPlan& plan,
                              const std::vector<std::optional<RunOutcome>>& outcomes,
                              const Aggregates& aggregates, const SessionInfo& session,
                              const ReportOptions& options);

/// File names (without extension) of the plots the report shows, e.g. "m_paper", "m_variants".
std::vector<std::string> plot_names(const ExperimentPlan& plan);

}  // namespace rstar::cli
