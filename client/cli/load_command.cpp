#include "cli/load_command.hpp"

#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "cli/run_cli.hpp"
#include "common/service.hpp"
#include "load/load_engine.hpp"
#include "load/load_report.hpp"

namespace rstar::cli {
namespace {

using Clock = std::chrono::steady_clock;

/// Without --duration or --requests a run measures this long.
constexpr double kDefaultDurationS = 10;
constexpr auto kLiveRefresh = std::chrono::milliseconds(250);
constexpr auto kLinePeriod = std::chrono::seconds(1);
/// The map topic holds at most 64 maps (wire::qos::map()).
/// A server holds 16 maps per client by default (rstar-server --max-maps-per-client).
constexpr std::size_t kMaxPublishedMaps = 16;

enum class Progress : std::uint8_t { none, live, lines };

std::chrono::microseconds seconds(double s) {
  return std::chrono::microseconds(static_cast<std::int64_t>(s * 1e6));
}

std::string planner_text(const PlannerOptions& p) {
  std::string text = p.algorithm;
  if (p.algorithm == "rstar") text += " " + p.variant;
  text += ", costs " + p.costs + ", seed " + std::to_string(p.seed);
  if (p.weight != 0) {
    std::ostringstream w;
    w << p.weight;
    text += ", weight " + w.str();
  }
  if (p.k != 0) text += ", K " + std::to_string(p.k);
  if (p.delta != 0) {
    std::ostringstream d;
    d << p.delta;
    text += ", delta " + d.str();
  }
  if (p.m != 0) text += ", m " + std::to_string(p.m);
  if (p.corner_cutting) text += ", corner cutting";
  if (p.timeout_ms != 0) text += ", timeout " + std::to_string(p.timeout_ms) + " ms";
  return text;
}

/// The live or periodic progress display, on its own thread, reading the summary under the
/// observer's lock.
class ProgressDisplay {
 public:
  ProgressDisplay(Progress mode, std::ostream& err, std::mutex& mutex, const LoadSummary& summary,
                  const LoadCommand& command, double duration_s)
      : mode_(mode),
        err_(err),
        mutex_(mutex),
        summary_(summary),
        total_(command.requests),
        duration_s_(duration_s),
        warmup_s_(command.warmup_s),
        start_(Clock::now()) {
    if (mode_ == Progress::none) return;
    thread_ = std::jthread([this](std::stop_token stop) {
      const auto period = mode_ == Progress::live ? kLiveRefresh : kLinePeriod;
      std::mutex m;
      std::condition_variable_any wake;
      for (;;) {
        {
          std::unique_lock lock(m);
          if (wake.wait_for(lock, stop, period, [&] { return stop.stop_requested(); })) break;
        }
        print(false);
      }
    });
  }

  /// Stops the display; a live line is completed with a newline.
  void finish() {
    if (mode_ == Progress::none || !thread_.joinable()) return;
    thread_.request_stop();
    thread_.join();
    print(true);
  }

 private:
  void print(bool last) {
    std::string text;
    {
      std::lock_guard lock(mutex_);
      text = line();
    }
    if (mode_ == Progress::live) {
      err_ << "\r\x1b[K" << text << (last ? "\n" : "") << std::flush;
    } else {
      err_ << text << '\n' << std::flush;
    }
  }

  std::string line() const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    std::ostringstream s;
    s << std::fixed << std::setprecision(1) << "load: ";
    if (elapsed < warmup_s_) {
      s << "warming up " << elapsed << "/" << warmup_s_ << " s";
      return s.str();
    }
    const double measured = elapsed - warmup_s_;
    s << summary_.requests();
    if (total_ > 0) s << "/" << total_;
    s << " done";
    if (duration_s_ > 0) s << ", " << std::min(measured, duration_s_) << "/" << duration_s_ << " s";
    s << ", " << (measured > 0 ? static_cast<double>(summary_.requests()) / measured : 0.0)
      << " req/s, p50 " << summary_.end_to_end().percentile(0.5) << " µs, p99 "
      << summary_.end_to_end().percentile(0.99) << " µs, " << summary_.errors() << " errors";
    if (summary_.lost() > 0) s << " (" << summary_.lost() << " LOST)";
    return s.str();
  }

  Progress mode_;
  std::ostream& err_;
  std::mutex& mutex_;
  const LoadSummary& summary_;
  std::uint64_t total_;
  double duration_s_;
  double warmup_s_;
  Clock::time_point start_;
  std::jthread thread_;
};

std::atomic<bool> interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void on_interrupt(int /*signal*/) {
  interrupted.store(true);
}

/// In the rstar-client process: the first SIGINT (Ctrl-C) stops the run after the requests in
/// flight, so the report still comes; a second one kills as usual (SA_RESETHAND).
class InterruptStop {
 public:
  InterruptStop(bool enabled, std::stop_source& source) : enabled_(enabled) {
    if (!enabled_) return;
    interrupted.store(false);
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &previous_);
    // A handler may do next to nothing; this thread turns the flag into a stop request.
    watcher_ = std::jthread([&source](std::stop_token stop) {
      while (!stop.stop_requested()) {
        if (interrupted.load()) {
          source.request_stop();
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~InterruptStop() {
    if (!enabled_) return;
    watcher_.request_stop();
    watcher_.join();
    sigaction(SIGINT, &previous_, nullptr);
  }
  InterruptStop(const InterruptStop&) = delete;
  InterruptStop& operator=(const InterruptStop&) = delete;

  bool happened() const { return enabled_ && interrupted.load(); }

 private:
  bool enabled_;
  struct sigaction previous_ {};
  std::jthread watcher_;
};

void write_summary(std::ostream& out, const std::string& format, const LoadSettings& settings,
                   const LoadSummary& summary) {
  if (format == "json") {
    write_summary_json(out, settings, summary);
  } else {
    write_summary_text(out, settings, summary);
  }
  out.flush();
}

}  // namespace

CLI::App* add_load_command(CLI::App& app, LoadCommand& command) {
  CLI::App* load = app.add_subcommand(
      "load", "Drive the rstar servers with a workload and report throughput and latency");
  add_connection_options(*load, command.connection, /*planning=*/false);
  load->add_option("--server-wait-ms", command.connection.server_wait_ms,
                   "How long to wait for a server (and, with --map-ref, for it to hold the maps) "
                   "before giving up (exit code 3)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{3'600'000}))
      ->capture_default_str()
      ->group("Service");
  load->add_option("--reply-wait-ms", command.connection.reply_wait_ms,
                   "Each request's deadline: no reply by then counts as LOST; 0 = --timeout-ms + "
                   "10 s, or 70 s without --timeout-ms")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{24LL * 3'600'000}))
      ->capture_default_str()
      ->group("Service");

  const std::string shape = "Load shape";
  CLI::Option* concurrency =
      load->add_option("--concurrency,-c", command.concurrency,
                       "Closed loop: keep N requests in flight (the default, with N = 1)")
          ->check(CLI::Range(std::size_t{1}, std::size_t{4096}))
          ->group(shape);
  load->add_option("--rate,-r", command.rate,
                   "Open loop: send at Poisson arrivals, R requests per second on average; "
                   "latency counts from each arrival's scheduled time")
      ->check(CLI::PositiveNumber)
      ->excludes(concurrency)
      ->group(shape);
  load->add_option("--max-in-flight", command.max_in_flight,
                   "Open loop: arrivals beyond this many requests in flight wait (their latency "
                   "still counts from their scheduled time)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1'000'000}))
      ->capture_default_str()
      ->group(shape);
  load->add_option("--schedule-seed", command.schedule_seed,
                   "Open loop: seed of the Poisson arrival times")
      ->capture_default_str()
      ->group(shape);
  load->add_option("--duration,-d", command.duration_s,
                   "Measure for S seconds (default 10 without --requests)")
      ->check(CLI::PositiveNumber)
      ->group(shape);
  load->add_option("--requests,-n", command.requests,
                   "Measure N requests (with --duration: whichever comes first)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1'000'000'000}))
      ->group(shape);
  load->add_option("--warmup", command.warmup_s,
                   "Send for S seconds first without measuring (not in the report or records)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->group(shape);

  const std::string workload = "Workload (--map or --testbed)";
  CLI::Option* map =
      load->add_option("--map", command.map, "A Moving AI map; its problems come from --scen")
          ->check(CLI::ExistingFile)
          ->group(workload);
  load->add_option("--scen", command.scen, "Moving AI scenario file (default: MAP.scen)")
      ->check(CLI::ExistingFile)
      ->needs(map)
      ->group(workload);
  load->add_option("--limit", command.limit, "Only the scenario's first N problems; 0 = all")
      ->capture_default_str()
      ->needs(map)
      ->group(workload);
  CLI::Option* testbed =
      load->add_option("--testbed", command.testbed,
                       "The seed paper's generated grids: rect, tetris or city (core/testbed.hpp); "
                       "one problem per grid, edge to edge")
          ->check(CLI::IsMember({"rect", "tetris", "city"}))
          ->excludes(map)
          ->group(workload);
  load->add_option("--testbed-count", command.testbed_count, "How many testbed grids")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10'000}))
      ->capture_default_str()
      ->needs(testbed)
      ->group(workload);
  load->add_option("--testbed-seed", command.testbed_seed, "Seed of the first testbed grid")
      ->capture_default_str()
      ->needs(testbed)
      ->group(workload);
  load->add_option("--testbed-size", command.testbed_size, "Side of the testbed grids")
      ->check(CLI::Range(8, 4096))
      ->capture_default_str()
      ->needs(testbed)
      ->group(workload);
  load->add_option("--city-maps", command.city_maps, "Moving AI street maps for --testbed city")
      ->capture_default_str()
      ->needs(testbed)
      ->group(workload);
  load->add_flag("--map-ref", command.map_ref,
                 "Publish each grid once (Client::publish_map) and send requests that name it, "
                 "instead of carrying the grid in every request")
      ->group(workload);

  add_planner_options(*load, command.planner);

  const std::string output = "Output";
  load->add_option("--records", command.records,
                   "Write one Protobuf record per measured request to FILE (read it back with "
                   "'rstar-client report FILE')")
      ->group(output);
  load->add_option("--format,-f", command.format, "The final report: text or json (on stdout)")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str()
      ->group(output);
  load->add_flag("--quiet,-q", command.quiet,
                 "No progress on stderr (by default a live line on a terminal, else a line a "
                 "second)")
      ->group(output);

  load->footer(
      "Each request's latency is taken from when it was due to when its reply came: the send in "
      "a\nclosed loop, the scheduled Poisson arrival in an open loop (so a late send cannot hide "
      "time).\nThe report gives replies/s, latency p50/p90/p99/p99.9/max (a log-linear histogram, "
      "within\n0.4 %), split into the server's planning time, its queue wait and the rest "
      "(transport),\ncounts per status and the share of each server. A request with no reply by "
      "its deadline\n(--reply-wait-ms) is LOST: counted, shown loudly, exit code 3.\n"
      "\n"
      "Examples:\n"
      "  # closed loop, 8 in flight, 30 s on 10 generated rect grids, maps by reference\n"
      "  rstar-client load --domain 7 --testbed rect -c 8 -d 30 --map-ref\n"
      "  # open loop at 200 requests/s, 5000 requests after a 2 s warm-up, records kept\n"
      "  rstar-client load --domain 7 --testbed tetris -r 200 -n 5000 --warmup 2 --records run.pb\n"
      "  # a Moving AI scenario file, A* with octile costs, JSON report\n"
      "  rstar-client load --map Berlin_0_512.map -a astar --costs octile -c 4 -n 2000 -f json\n"
      "  rstar-client report run.pb            # the same summary again, from the records\n"
      "  rstar-client report run.pb -f csv     # one row per request\n"
      "\n"
      "Exit codes: 0 every request ok; 1 some planning outcome not ok (no_path, timeout, ...);\n"
      "2 bad command line or input file; 3 no server, or requests LOST / not sent (the last\n"
      "stderr line says how many); 4 internal error or an invalid path; 5 the server refused\n"
      "requests (busy, unknown_map, ...).");
  return load;
}

CLI::App* add_report_command(CLI::App& app, ReportCommand& command) {
  CLI::App* report = app.add_subcommand(
      "report", "Summarise or export the records file of a load run (load --records)");
  report->add_option("file", command.file, "The records file")
      ->required()
      ->check(CLI::ExistingFile);
  report
      ->add_option("--format,-f", command.format,
                   "text or json: the load run's summary, recomputed from the records; csv or "
                   "jsonl: one row / JSON object per request")
      ->check(CLI::IsMember({"text", "json", "csv", "jsonl"}))
      ->capture_default_str();
  report->footer(
      "Examples:\n"
      "  rstar-client report run.pb\n"
      "  rstar-client report run.pb -f json > summary.json\n"
      "  rstar-client report run.pb -f csv > requests.csv\n"
      "\n"
      "A damaged file (a run killed while writing) is read up to the damage, which stderr "
      "names.\n"
      "Exit codes: text/json: those of the load run the records describe (0, 1, 3, 4, 5);\n"
      "csv/jsonl: 0; 2 for a file that is damaged, unreadable or not a load run's.");
  return report;
}

int run_load_command(const LoadCommand& command, Context& context, std::stop_token stop) {
  check_remote_planner_options(command.planner);
  (void)make_query(command.planner, {}, {});  // unusable planner options fail here, not per request
  if (command.map.empty() && command.testbed.empty()) {
    throw InputError("no workload: give --map MAP [--scen SCEN] or --testbed rect|tetris|city");
  }

  LoadOptions options;
  options.mode = command.rate > 0 ? LoadMode::open : LoadMode::closed;
  options.concurrency = command.concurrency == 0 ? 1 : command.concurrency;
  options.rate = command.rate;
  options.max_in_flight = command.max_in_flight;
  options.schedule_seed = command.schedule_seed;
  const double duration_s =
      command.duration_s > 0 ? command.duration_s : (command.requests > 0 ? 0 : kDefaultDurationS);
  options.duration = seconds(duration_s);
  options.requests = command.requests;
  options.warmup = seconds(command.warmup_s);
  options.reply_wait = reply_wait(command.connection, command.planner);
  options.planner = command.planner;

  Workload workload;
  if (!command.map.empty()) {
    workload = scenario_workload(
        command.map, command.scen.empty() ? command.map + ".scen" : command.scen, command.limit);
  } else {
    core::TestbedOptions t;
    t.size = command.testbed_size;
    t.city_maps = command.city_maps;
    workload = testbed_workload(core::parse_testbed_type(command.testbed), command.testbed_seed,
                                command.testbed_count, t);
  }

  if (command.map_ref && workload.grids.size() > kMaxPublishedMaps) {
    throw InputError("--map-ref publishes every grid, and a server holds at most " +
                     std::to_string(kMaxPublishedMaps) +
                     " maps of one client by default: use --testbed-count " +
                     std::to_string(kMaxPublishedMaps) + " or fewer, or inline grids");
  }

  LoadSettings settings;
  settings.mode = options.mode;
  settings.concurrency = options.mode == LoadMode::closed ? options.concurrency : 0;
  settings.rate = options.rate;
  settings.duration_s = duration_s;
  settings.requests = options.requests;
  settings.warmup_s = command.warmup_s;
  settings.reply_wait_ms = static_cast<std::uint64_t>(options.reply_wait.count());
  settings.workload = workload.description;
  settings.map_ref = command.map_ref;
  settings.planner = planner_text(command.planner);
  // The summary states the settings as a records file gives them back, so that `report` prints
  // the same text.
  settings = settings.round_tripped();

  std::unique_ptr<client::Client> service = connect(command.connection, context.err);
  if (!service) return kExitUnavailable;
  try {
    prepare_grids(*service, workload, command.map_ref, command.planner,
                  std::chrono::milliseconds(command.connection.server_wait_ms));
  } catch (const std::runtime_error& e) {
    context.err << "error: " << e.what() << '\n';
    return kExitUnavailable;
  }
  std::optional<LoadRecordWriter> writer;
  if (!command.records.empty()) {
    writer.emplace(command.records, settings, RSTAR_VERSION,
                   "rstar-client load: " + workload.description);
  }

  std::mutex mutex;
  LoadSummary summary;
  Progress mode = Progress::none;
  if (!command.quiet) {
    mode = (&context.err == &std::cerr && isatty(STDERR_FILENO) != 0) ? Progress::live
                                                                      : Progress::lines;
  }
  ProgressDisplay progress(mode, context.err, mutex, summary, command, duration_s);
  const auto observe = [&](const LoadSample& sample) {
    std::lock_guard lock(mutex);
    summary.add(sample);
    if (writer) writer->write(sample);
  };
  std::stop_source stopper;
  const std::stop_callback forward(stop, [&] { stopper.request_stop(); });
  const bool real_process = &context.err == &std::cerr;
  bool was_interrupted = false;
  try {
    const InterruptStop interrupt(real_process, stopper);
    (void)run_load(*service, workload, options, observe, stopper.get_token());
    was_interrupted = interrupt.happened();
  } catch (...) {
    progress.finish();
    throw;
  }
  progress.finish();
  if (was_interrupted) {
    context.err << "load: interrupted (SIGINT): the report covers the requests sent before it\n";
  }

  write_summary(context.out, command.format, settings, summary);
  const LoadVerdict v = verdict(summary, settings);
  if (v.code != kExitOk) context.err << "load: exit code " << v.code << ": " << v.reason << '\n';
  return v.code;
}

int run_report(const ReportCommand& command, Context& context) {
  const LoadRecords records = read_load_records(command.file);
  if (command.format == "csv") {
    write_samples_csv(context.out, records.samples);
  } else if (command.format == "jsonl") {
    write_samples_jsonl(context.out, records.samples);
  }
  LoadSummary summary;
  for (const LoadSample& s : records.samples)
    summary.add(s);
  if (command.format == "text" || command.format == "json") {
    write_summary(context.out, command.format, records.settings, summary);
  }
  context.out.flush();
  if (!records.problem.empty()) {
    context.err << "error: " << records.problem << "; what is above covers the "
                << records.samples.size() << " whole records before the damage\n";
    return kExitUsage;
  }
  if (command.format == "csv" || command.format == "jsonl") return kExitOk;
  const LoadVerdict v = verdict(summary, records.settings);
  if (v.code != kExitOk) context.err << "report: exit code " << v.code << ": " << v.reason << '\n';
  return v.code;
}

}  // namespace rstar::cli
