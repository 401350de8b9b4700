#include "cli/experiment_command.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/run_cli.hpp"
#include "common/service.hpp"
#include "experiment/experiment_fit.hpp"
#include "experiment/experiment_plots.hpp"
#include "experiment/experiment_remote.hpp"
#include "experiment/experiment_report.hpp"
#include "experiment/experiment_run.hpp"

#ifndef RSTAR_VERSION
#define RSTAR_VERSION "unknown"
#endif

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRecordsFile = "records.pb";
constexpr const char* kCsvFile = "runs.csv";
constexpr const char* kReportFile = "report.md";
constexpr const char* kPlotsDir = "plots";
constexpr const char* kPathsDir = "paths";

std::int32_t parse_index(std::string_view text, const std::string& whole) {
  std::int32_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || ptr != text.data() + text.size() || v < 0) {
    throw InputError("--grids '" + whole + "': expected N (the first N grids per type) or A-B");
  }
  return v;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items)
    out += (out.empty() ? "" : ",") + s;
  return out;
}

/// The command line that reproduces this experiment (the options that differ from the defaults),
/// with `out` standing for the --out folder.
std::string command_text(const ExperimentCommand& c, const std::string& out) {
  std::ostringstream s;
  s << "rstar-client experiment --out " << out;
  if (c.remote) s << " --remote";
  if (c.quick) s << " --quick";
  if (!c.series.empty()) s << " --series " << join(c.series);
  if (!c.types.empty()) s << " --types " << join(c.types);
  if (!c.grids.empty()) s << " --grids " << c.grids;
  if (c.seeds != 1) s << " --seeds " << c.seeds;
  if (!c.variants.empty()) s << " --variants " << join(c.variants);
  if (c.params != "paper") s << " --params " << c.params;
  if (c.run_timeout_ms != kDefaultRunTimeoutMs) s << " --run-timeout-ms " << c.run_timeout_ms;
  if (c.jobs != 0) s << " --jobs " << c.jobs;
  return s.str();
}

std::string local_time_text() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%Y-%m-%d %H:%M %Z");
  return s.str();
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return {};
}

void check_city_maps(const ExperimentDesign& design, const fs::path& maps) {
  if (std::find(design.types.begin(), design.types.end(), core::TestbedType::city) ==
      design.types.end()) {
    return;
  }
  std::error_code ec;
  bool found = false;
  for (fs::directory_iterator it(maps, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".map") {
      found = true;
      break;
    }
  }
  if (!found) {
    throw InputError("--maps '" + maps.string() +
                     "' holds no Moving AI street maps (*.map); the city grids need them "
                     "(leave city out with --types rect,tetris)");
  }
}

constexpr const char* kSessionsFile = "sessions.jsonl";

/// Appends the session to the folder's sessions file (one JSON object per line).
void append_session(const fs::path& file, const RunSession& s) {
  nlohmann::json j;
  j["started_at"] = s.started_at;
  j["wall_seconds"] = s.wall_seconds;
  j["runs"] = s.runs;
  j["workers"] = s.workers;
  if (!s.remote.empty()) j["remote"] = s.remote;
  j["load"] = {{"at_start", s.load.at_start},
               {"at_end", s.load.at_end},
               {"mean", s.load.mean},
               {"max", s.load.max},
               {"count", s.load.count}};
  std::ofstream out(file, std::ios::app);
  out << j.dump() << '\n';
  if (!out.flush()) throw InputError("cannot write '" + file.string() + "'");
}

/// The sessions recorded so far; unreadable lines are skipped (they only feed the report).
std::vector<RunSession> read_sessions(const fs::path& file) {
  std::vector<RunSession> sessions;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) continue;
    RunSession s;
    s.started_at = j.value("started_at", "");
    s.wall_seconds = j.value("wall_seconds", 0.0);
    s.runs = j.value("runs", std::size_t{0});
    s.workers = j.value("workers", std::size_t{0});
    s.remote = j.value("remote", "");
    if (j.contains("load") && j["load"].is_object()) {
      const nlohmann::json& l = j["load"];
      s.load.at_start = l.value("at_start", 0.0);
      s.load.at_end = l.value("at_end", 0.0);
      s.load.mean = l.value("mean", 0.0);
      s.load.max = l.value("max", 0.0);
      s.load.count = l.value("count", std::size_t{0});
    }
    sessions.push_back(s);
  }
  return sessions;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw InputError("cannot write '" + file.string() + "'");
}

}  // namespace

CLI::App* add_experiment_command(CLI::App& app, ExperimentCommand& command) {
  CLI::App* e = app.add_subcommand(
      "experiment",
      "Reproduce the seed paper's parameter study of R* (Yakovlev, Baskin & Hramoin 2014) and "
      "write records, CSV, a Markdown report and plots");
  CLI::Option* local =
      e->add_flag("--local", command.local, "Run on this machine's worker pool (the default)");
  e->add_flag("--remote", command.remote,
              "Run through the rstar servers on --domain / --partition instead: grids published "
              "by reference a batch at a time, --in-flight requests outstanding; the records "
              "name the server of each run")
      ->excludes(local);
  add_connection_options(*e, command.connection, /*planning=*/false);
  e->add_option("--server-wait-ms", command.connection.server_wait_ms,
                "--remote: how long to wait for a server, and for it to hold each published "
                "grid, before giving up (exit code 3)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{3'600'000}))
      ->capture_default_str()
      ->group("Service");
  e->add_option("--in-flight", command.in_flight,
                "--remote: requests outstanding at once; 0 = twice the servers' workers (from "
                "their status)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{4096}))
      ->capture_default_str()
      ->group("Service");
  e->add_option("--out,-o", command.out,
                "Folder for records.pb, runs.csv, report.md, plots/ and paths/")
      ->required();
  e->add_flag("--quick", command.quick,
              "A first look (and CI's run): the first grid of each type unless --grids, every "
              "series and variant");
  e->add_option("--series", command.series,
                "R* series to run, comma-separated: w (preliminary), m (1), k (2), delta (3), "
                "delta_k10 (3 with K = max(10, delta/20)) and, beyond the paper, dist (the "
                "bindings at query distances 500..10000); default all but dist. A* and WA*(3) "
                "always run. `--series fit` alone fits the bindings' coefficients instead (see "
                "below)")
      ->delimiter(',')
      ->check([](const std::string& s) -> std::string {
        if (s == kFitSeries) return {};
        try {
          (void)parse_series(s);
          return {};
        } catch (const std::invalid_argument& ex) {
          return ex.what();
        }
      });
  e->add_option("--types", command.types, "Grid types, comma-separated (default all)")
      ->delimiter(',')
      ->check(CLI::IsMember({"rect", "tetris", "city"}));
  e->add_option("--grids", command.grids,
                "Grids per type: N (the first N) or A-B (indices A..B); default " +
                    std::to_string(kPaperGridsPerType))
      ->type_name("N|A-B");
  e->add_option("--seeds", command.seeds, "Repeat each R* run with seeds 1..N (R* is randomized)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  e->add_option("--variants", command.variants,
                "R* variants, comma-separated; default tail_safe (paper,tail_safe with --quick)")
      ->delimiter(',')
      ->check(CLI::IsMember({"paper", "tail_safe"}));
  e->add_option("--params", command.params,
                "Bindings of the runs that take them (the w and dist series, the paths): paper "
                "or tuned (fitted by --series fit)")
      ->check(CLI::IsMember({"paper", "tuned"}))
      ->capture_default_str();
  e->add_option("--run-timeout-ms", command.run_timeout_ms,
                "Deadline of each run; a run that hits it is recorded as timeout (--remote: the "
                "request's planning timeout, counted by the server from arrival, its queue wait "
                "included, and cut to its --max-timeout-ms)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{3'600'000}))
      ->capture_default_str();
  e->add_option("--jobs,-j", command.jobs,
                "Workers of the local pool; 0 = one per usable core (--remote: see --in-flight)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{256}))
      ->capture_default_str();
  e->add_option("--maps", command.maps,
                "Folder of Moving AI street maps for the city grids; --series fit also runs "
                "the Moving AI scenarios of every map in the folder above it")
      ->capture_default_str();
  e->add_option("--seed", command.seed,
                "--series fit: seed of the train/test split and of R*'s successor sampling")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  e->add_flag("--resume", command.resume,
              "Continue the experiment in --out: runs already in records.pb are not run again");
  e->add_flag("--quiet,-q", command.quiet, "No progress display");
  e->add_flag("--no-plots", command.no_plots, "Do not run gnuplot (data and script are written)");
  e->add_flag("--mask-times", command.mask_times,
              "Write every time-dependent figure of report.md as '~', so that two reports of "
              "the same runs can be compared byte for byte");
  e->footer(
      "The full design: 70 grids each of rect, tetris and city (501x501, >= 30 % blocked,\n"
      "dist(s,g) = 5000, costs 10/14, w = 3); series 1 (m), 2 (K) and 3 (delta, K = delta/20) are\n"
      "the paper's 25 R* configurations per grid, 5,250 runs per variant; the weight series and\n"
      "series 3 with K = max(10, delta/20) are run and counted apart, as are A* and WA*(3).\n"
      "R* tail_safe runs by default; --variants paper,tail_safe adds R* as published, whose\n"
      "tail takes about 2,200 CPU-seconds over the full design (--quick runs both). --series dist\n"
      "adds grids of side dist/10 + 1 for dist = 500..10000, with R* at the bindings and A*.\n"
      "\n"
      "Examples:\n"
      "  rstar-client experiment --out exp --quick\n"
      "  rstar-client experiment --out exp --maps ../shared/maps/movingai/street\n"
      "  rstar-client experiment --out exp --resume        # after an interruption\n"
      "  rstar-client experiment --out exp-k --series k --types rect --grids 10-19 --seeds 5\n"
      "  rstar-client experiment --out fit --series fit    # fit a, b, c, d, w of the bindings\n"
      "  rstar-client experiment --out exp --quick --remote --domain 7   # through rstar-server\n"
      "\n"
      "--remote plans every run through the rstar servers of --domain / --partition (the load\n"
      "command's machinery): each grid is published once by reference, 16 at a time (the next\n"
      "16 while these plan), and withdrawn when its runs are done; busy answers are retried.\n"
      "Same seed, same records as a local run, but for times, the server id and worker CPU (not\n"
      "measured remotely). A server lost mid-run ends the command with exit code 3; --resume\n"
      "continues.\n"
      "\n"
      "--series fit: R* tail_safe with every combination of Delta = dist/a, K = max(b, Delta/c),\n"
      "m = Delta/d and w on training grids (dist 1000..8000), scored by the deterministic\n"
      "J = geometric mean of expansions x length/optimal; then A*, the paper's bindings, the best\n"
      "and the Pareto front on disjoint test grids (dist 500..10000) and the Moving AI maps.\n"
      "--quick, --jobs, --maps, --seed, --quiet and --no-plots apply; the other options do not.\n"
      "\n"
      "Exit codes: 0 done, 1 interrupted (rerun with --resume), 2 bad command line or records\n"
      "of another design, 3 --remote without a server (or one lost mid-run), or gnuplot not\n"
      "available (all else written), 4 an invalid path or an internal error, 5 --remote and a\n"
      "server answered without planning.");
  return e;
}

ExperimentDesign design_of(const ExperimentCommand& command) {
  ExperimentDesign d;
  try {
    for (const std::string& s : command.series) {
      const SeriesId id = parse_series(s);
      if (std::find(d.series.begin(), d.series.end(), id) == d.series.end()) d.series.push_back(id);
    }
    if (!command.types.empty()) {
      d.types.clear();
      for (const std::string& t : command.types) {
        const core::TestbedType type = core::parse_testbed_type(t);
        if (std::find(d.types.begin(), d.types.end(), type) == d.types.end())
          d.types.push_back(type);
      }
    }
    d.variants.clear();
    const std::vector<std::string> variants = !command.variants.empty() ? command.variants
                                              : command.quick
                                                  ? std::vector<std::string>{"paper", "tail_safe"}
                                                  : std::vector<std::string>{"tail_safe"};
    for (const std::string& v : variants) {
      const core::RStarVariant variant = core::parse_rstar_variant(v);
      if (std::find(d.variants.begin(), d.variants.end(), variant) == d.variants.end()) {
        d.variants.push_back(variant);
      }
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (d.variants.empty()) throw InputError("--variants: name at least one R* variant");
  d.grids = command.quick ? kQuickGridsPerType : kPaperGridsPerType;
  if (!command.grids.empty()) {
    const auto dash = command.grids.find('-');
    if (dash == std::string::npos) {
      d.first_grid = 0;
      d.grids = parse_index(command.grids, command.grids);
      if (d.grids < 1) throw InputError("--grids must be at least 1");
    } else {
      const std::string_view all(command.grids);
      d.first_grid = parse_index(all.substr(0, dash), command.grids);
      const std::int32_t last = parse_index(all.substr(dash + 1), command.grids);
      if (last < d.first_grid) throw InputError("--grids " + command.grids + ": B is below A");
      d.grids = last - d.first_grid + 1;
    }
  }
  d.seeds = command.seeds;
  d.params = command.params;
  d.run_timeout_ms = command.run_timeout_ms;
  return d;
}

int run_experiment(const ExperimentCommand& command, Context& context,
                   const ExperimentHooks& hooks) {
  if (std::find(command.series.begin(), command.series.end(), kFitSeries) != command.series.end()) {
    if (command.series.size() != 1) throw InputError("--series fit runs alone");
    if (command.remote) throw InputError("--series fit runs on the local worker pool only");
    FitCommand fit;
    fit.out = command.out;
    fit.quick = command.quick;
    fit.seed = command.seed;
    fit.jobs = command.jobs;
    fit.city_maps = command.maps;
    fs::path street = fs::path(command.maps).lexically_normal();
    if (!street.has_filename()) street = street.parent_path();  // a trailing '/'
    fit.movingai = street.parent_path().string();
    fit.quiet = command.quiet;
    fit.no_plots = command.no_plots;
    return run_fit(fit, context);
  }
  const ExperimentDesign design = design_of(command);
  ExperimentPlan plan;
  try {
    plan = expand_plan(design);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  check_city_maps(design, command.maps);

  const fs::path out = command.out;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("cannot create '" + out.string() + "': " + ec.message());

  ExecutionOptions exec;
  exec.records_file = out / kRecordsFile;
  exec.city_maps = command.maps;
  exec.workers = command.jobs == 0 ? usable_cores() : command.jobs;
  exec.planners = local_planners();
  exec.resume = command.resume;
  exec.tool_version = RSTAR_VERSION;
  exec.description = command_text(command, command.out) + "\n" + design.fingerprint();
  if (!command.quiet) {
    exec.progress = (&context.err == &std::cerr && isatty(STDERR_FILENO) != 0)
                        ? ProgressMode::live
                        : ProgressMode::lines;
  }
  exec.before_run = hooks.before_run;
  exec.stop = hooks.stop;

  std::unique_ptr<RemoteBackend> remote;
  if (command.remote) {
    std::unique_ptr<client::Client> service = connect(command.connection, context.err);
    if (!service) return kExitUnavailable;
    RemoteOptions options;
    options.connection = command.connection;
    options.in_flight = command.in_flight;
    options.city_maps = command.maps;
    remote = std::make_unique<RemoteBackend>(std::move(service), options);
    exec.backend = remote.get();
    context.log.info("experiment: remote, {}", remote->description());
  }

  // A new experiment (no records to resume) starts a new list of sessions.
  if (!fs::exists(exec.records_file)) fs::remove(out / kSessionsFile, ec);
  const std::string started_at = local_time_text();
  const PlanCounts counts = count_runs(plan);
  context.log.info("experiment: {} runs ({} of the paper's design, {} extra R*, {} references)",
                   counts.total(), counts.paper_design, counts.extra_rstar, counts.references);
  ExecutionResult done;
  try {
    done = execute_plan(plan, exec, context.err);
  } catch (const RemoteFailure& e) {
    std::size_t have = 0;
    if (const auto outcomes = read_outcomes(exec.records_file, plan); !outcomes.empty()) {
      for (const auto& o : outcomes)
        have += o.has_value() ? 1 : 0;
    }
    context.err << "error: --remote: " << e.what() << "\nexperiment stopped: " << have << " of "
                << plan.runs.size() << " runs recorded in " << exec.records_file.string()
                << "; continue with --resume once a server is back\n";
    return e.exit_code();
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e) != nullptr) throw;
    throw InputError(e.what());
  }
  if (remote) {
    const RemoteBackend::Phases& p = remote->phases();
    context.log.info(
        "experiment: remote, {} batches: grids generated in {:.2f} s, published and held in "
        "{:.2f} s, planned in {:.2f} s; {} busy answers retried",
        p.batches, p.generate_s, p.publish_s, p.plan_s, remote->retried());
  }
  if (!done.records_problem.empty()) {
    context.err << "warning: " << done.records_problem << "; the partial record was cut off and "
                << "its run done again\n";
  }
  if (done.run_now > 0) {
    RunSession ses;
    ses.started_at = started_at;
    ses.wall_seconds = done.wall_seconds;
    ses.runs = done.run_now;
    ses.workers = done.workers;
    ses.load = done.load;
    if (remote) ses.remote = remote->description();
    append_session(out / kSessionsFile, ses);
  }
  if (done.interrupted) {
    std::size_t have = 0;
    for (const auto& o : done.outcomes)
      have += o.has_value() ? 1 : 0;
    context.out << "experiment interrupted: " << have << " of " << plan.runs.size()
                << " runs recorded in " << exec.records_file.string() << " (" << done.run_now
                << " this time); continue with --resume\n";
    return kExitNotOk;
  }

  const Aggregates aggregates = aggregate(plan, done.outcomes);
  {
    std::ofstream csv(out / kCsvFile, std::ios::binary | std::ios::trunc);
    write_experiment_csv(csv, plan, done.outcomes);
    if (!csv.flush()) throw InputError("cannot write '" + (out / kCsvFile).string() + "'");
  }

  std::string plot_problem;
  const fs::path plots = out / kPlotsDir;
  try {
    const fs::path script = write_plot_script(plots, plan, aggregates);
    if (!command.no_plots) plot_problem = run_gnuplot(script, plots / "gnuplot.log");
    draw_path_pictures(out / kPathsDir, plan, command.maps);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }

  SessionInfo session;
  // The report names the folder it is in as OUT, so that it does not depend on where it was run.
  session.command_line = command_text(command, "OUT");
  session.cores = usable_cores();
  session.cpu = cpu_model();
  session.sessions = read_sessions(out / kSessionsFile);
  ReportOptions report_options;
  report_options.mask_times = command.mask_times;
  if (command.no_plots) {
    report_options.plots_missing = "--no-plots; run gnuplot plots.gp in plots/ to draw them";
  } else if (!plot_problem.empty()) {
    report_options.plots_missing = "gnuplot failed or is missing, see plots/gnuplot.log";
  }
  write_text(out / kReportFile,
             experiment_report(plan, done.outcomes, aggregates, session, report_options));

  const std::size_t workers = done.workers == 0 ? exec.workers : done.workers;
  context.out << "experiment: " << plan.runs.size() << " runs (" << done.from_records
              << " from records, " << done.run_now << " run now "
              << (remote
                      ? "through " + remote->description()
                      : "on " + std::to_string(workers) + (workers == 1 ? " worker" : " workers"))
              << ") in " << std::fixed << std::setprecision(1) << done.wall_seconds << " s; "
              << aggregates.timeouts << " timeouts, " << aggregates.not_ok - aggregates.timeouts
              << " other failures, " << aggregates.invalid << " invalid paths"
              << (remote && remote->retried() > 0
                      ? "; " + std::to_string(remote->retried()) + " busy answers retried"
                      : std::string())
              << "\n"
              << "wrote " << (out / kRecordsFile).string() << ", " << (out / kCsvFile).string()
              << ", " << (out / kReportFile).string() << ", " << plots.string() << "/, "
              << (out / kPathsDir).string() << "/\n";
  if (aggregates.invalid > 0) {
    context.err << "internal error: " << aggregates.invalid
                << " runs returned an invalid path (see valid = 0 in " << kCsvFile << ")\n";
    return kExitInternal;
  }
  if (!plot_problem.empty()) {
    context.err << "error: " << plot_problem << '\n';
    return kExitUnavailable;
  }
  return kExitOk;
}

}  // namespace rstar::cli
