// `rstar-client load` and `report` end to end, in-process through run_cli, against an in-process
// rstar::server on real Cyclone DDS over loopback: every request answered, the JSON summary
// consistent with the records file (counts exactly, percentiles within the histogram's error),
// `report` reproducing the summary; closed and open loop, grids inline and by reference. Then a
// server that never answers (LOST, exit 3), no server at all, and the command line's refusals.
// Domains 220..226.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../client_dds/client_dds_util.hpp"
#include "cli/run_cli.hpp"
#include "cli_run.hpp"
#include "load/histogram.hpp"
#include "load/load_engine.hpp"
#include "load/load_report.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/testbed.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;
using client::test::server_options;
using client::test::start_server;
using client::test::unique_partition;
using nlohmann::json;

constexpr std::uint32_t kFirstDomain = 220;  // the load tests use 220..226
constexpr std::uint32_t kMoreDomain = 194;   // and 194..198

using test::CliRun;
using test::run;

class LoadDds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rstar-load-dds-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    records_ = (dir_ / "run.pb").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A load command on `domain` over four small rect testbed grids, writing records_.
  std::vector<std::string> load_args(std::uint32_t domain, const std::string& partition,
                                     const std::vector<std::string>& more) const {
    std::vector<std::string> args = {"load",
                                     "--domain",
                                     std::to_string(domain),
                                     "--partition",
                                     partition,
                                     "--testbed",
                                     "rect",
                                     "--testbed-size",
                                     "101",
                                     "--testbed-count",
                                     "4",
                                     "--records",
                                     records_,
                                     "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }

  fs::path dir_;
  std::string records_;
};

/// The exact nearest-rank percentile of `values`.
std::uint64_t exact(std::vector<std::uint64_t> values, double q) {
  std::sort(values.begin(), values.end());
  return values[Histogram::rank_of(q, values.size()) - 1];
}

void expect_percentiles(const json& h, const std::vector<std::uint64_t>& values,
                        const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(h["count"].get<std::size_t>(), values.size());
  const std::pair<const char*, double> quantiles[] = {
      {"p50", 0.5}, {"p90", 0.9}, {"p99", 0.99}, {"p99_9", 0.999}};
  for (const auto& [name, q] : quantiles) {
    const auto want = static_cast<double>(exact(values, q));
    EXPECT_NEAR(h[name].get<double>(), want, want * Histogram::kRelativeError) << name;
  }
  EXPECT_EQ(h["max"].get<std::uint64_t>(), *std::max_element(values.begin(), values.end()));
}

struct Shape {
  const char* name;
  std::vector<std::string> args;
  bool open;
  bool map_ref;
};

class LoadRun : public LoadDds, public ::testing::WithParamInterface<int> {};

const Shape kShapes[] = {
    {"closed_inline", {"--concurrency", "4"}, false, false},
    {"closed_map_ref", {"--concurrency", "3", "--map-ref"}, false, true},
    {"open_inline", {"--rate", "400"}, true, false},
    {"open_map_ref_warmup", {"--rate", "300", "--map-ref", "--warmup", "0.2"}, true, true},
};

TEST_P(LoadRun, EveryRequestAnsweredAndTheRecordsAgreeWithTheSummary) {
  const Shape& shape = kShapes[GetParam()];
  // dds-domains: 220-223 (kShapes, one domain each)
  const std::uint32_t domain = kFirstDomain + static_cast<std::uint32_t>(GetParam());
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(domain, partition, 2));
  constexpr int kRequests = 60;

  std::vector<std::string> more = shape.args;
  more.insert(more.end(), {"--requests", std::to_string(kRequests), "--format", "json"});
  const CliRun load = run(load_args(domain, partition, more));
  ASSERT_EQ(load.code, kExitOk) << load.err << load.out;
  const json summary = json::parse(load.out);
  EXPECT_EQ(summary["requests"], kRequests);
  EXPECT_EQ(summary["replies"], kRequests);
  EXPECT_EQ(summary["lost"], 0);
  EXPECT_EQ(summary["not_sent"], 0);
  EXPECT_EQ(summary["errors"], 0);
  EXPECT_EQ(summary["invalid_paths"], 0);
  EXPECT_EQ(summary["statuses"], json({{"ok", kRequests}}));
  ASSERT_EQ(summary["servers"].size(), 1u) << summary.dump();
  EXPECT_EQ(summary["servers"].begin().value(), kRequests);
  EXPECT_EQ(summary["settings"]["mode"], shape.open ? "open" : "closed");
  EXPECT_EQ(summary["settings"]["map_ref"], shape.map_ref);
  EXPECT_FALSE(summary.contains("warning"));

  // The records: one per request, each consistent with itself and with the summary.
  const LoadRecords records = read_load_records(records_);
  EXPECT_EQ(records.problem, "");
  ASSERT_EQ(records.samples.size(), static_cast<std::size_t>(kRequests));
  std::set<std::uint64_t> sequences;
  std::map<std::uint32_t, int> per_problem;
  std::vector<std::uint64_t> end_to_end;
  std::vector<std::uint64_t> planning;
  std::vector<std::uint64_t> queue_wait;
  std::int64_t last_finish = 0;
  for (const LoadSample& s : records.samples) {
    sequences.insert(s.sequence);
    ++per_problem[s.problem];
    EXPECT_EQ(s.status, client::Status::ok) << s.message;
    EXPECT_TRUE(s.path_valid);
    EXPECT_EQ(s.map_id, "rect/" + std::to_string(s.problem + 1));
    EXPECT_EQ(s.server_id, summary["servers"].begin().key());
    EXPECT_GE(s.scheduled_us, 0) << "a warm-up request was measured";
    EXPECT_LE(s.scheduled_us, s.sent_us);
    if (!shape.open) {
      EXPECT_EQ(s.scheduled_us, s.sent_us);
    }
    EXPECT_LE(s.queue_wait_us + s.telemetry.time_us, s.finished_us - s.sent_us);
    EXPECT_GT(s.telemetry.expansions, 0u);
    end_to_end.push_back(static_cast<std::uint64_t>(s.end_to_end_us()));
    planning.push_back(static_cast<std::uint64_t>(s.telemetry.time_us));
    queue_wait.push_back(static_cast<std::uint64_t>(s.queue_wait_us));
    last_finish = std::max(last_finish, s.finished_us);
  }
  EXPECT_EQ(sequences.size(), static_cast<std::size_t>(kRequests));
  EXPECT_EQ(*sequences.rbegin(), static_cast<std::uint64_t>(kRequests - 1));
  // Round-robin over the four grids (the warm-up takes its turns too, so only with none exact).
  ASSERT_EQ(per_problem.size(), 4u);
  if (!summary["settings"]["warmup_s"].get<double>()) {
    for (const auto& [problem, count] : per_problem)
      EXPECT_EQ(count, kRequests / 4) << "problem " << problem;
  }
  expect_percentiles(summary["latency_us"]["end_to_end"], end_to_end, "end to end");
  expect_percentiles(summary["latency_us"]["planning"], planning, "planning");
  expect_percentiles(summary["latency_us"]["queue_wait"], queue_wait, "queue wait");
  EXPECT_DOUBLE_EQ(summary["throughput_per_s"].get<double>(),
                   kRequests * 1e6 / static_cast<double>(last_finish));

  if (!shape.open) {
    // Closed loop: never more requests in flight than the concurrency.
    const int concurrency = std::stoi(shape.args[1]);
    std::vector<std::pair<std::int64_t, int>> edges;
    for (const LoadSample& s : records.samples) {
      edges.emplace_back(s.sent_us, +1);
      edges.emplace_back(s.finished_us, -1);
    }
    std::sort(edges.begin(), edges.end());  // at a tie the end (-1) comes first
    int in_flight = 0;
    int most = 0;
    for (const auto& [at, step] : edges) {
      in_flight += step;
      most = std::max(most, in_flight);
    }
    EXPECT_LE(most, concurrency);
  } else {
    // Open loop: the arrivals are the schedule's, in sequence order.
    std::vector<LoadSample> by_sequence = records.samples;
    std::sort(by_sequence.begin(), by_sequence.end(),
              [](const LoadSample& a, const LoadSample& b) { return a.sequence < b.sequence; });
    // Exactly the seeded Poisson schedule (--schedule-seed 1): the measured arrivals are those
    // at or after the warm-up, their times counted from its end.
    const double rate = std::stod(shape.args[1]);
    const auto warmup = std::chrono::microseconds(
        static_cast<std::int64_t>(summary["settings"]["warmup_s"].get<double>() * 1e6));
    PoissonSchedule schedule(rate, 1);
    std::chrono::nanoseconds at = schedule.next();
    while (at < warmup)
      at = schedule.next();
    for (const LoadSample& s : by_sequence) {
      EXPECT_EQ(s.scheduled_us,
                std::chrono::duration_cast<std::chrono::microseconds>(at - warmup).count())
          << "sequence " << s.sequence;
      at = schedule.next();
    }
  }

  // `report` gives the run's summary back, byte for byte, and its exit code.
  const CliRun report = run({"report", records_, "--format", "json"});
  EXPECT_EQ(report.code, kExitOk) << report.err;
  EXPECT_EQ(report.out, load.out);
  const CliRun text = run({"report", records_});
  EXPECT_EQ(text.code, kExitOk) << text.err;
  EXPECT_NE(text.out.find("requests: 60 measured, 60 replies, 0 lost"), std::string::npos)
      << text.out;
}

INSTANTIATE_TEST_SUITE_P(Shapes, LoadRun, ::testing::Range(0, 4),
                         [](const ::testing::TestParamInfo<int>& param) {
                           return std::string(kShapes[param.param].name);
                         });

TEST_F(LoadDds, AnOpenLoopHeldBackCountsLatencyFromTheSchedule) {
  // Arrivals at 100,000/s with one request in flight at most: the sends fall ever further behind
  // the schedule, and the latency must count that wait (no coordinated omission).
  const std::uint32_t domain = kMoreDomain;
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(domain, partition, 2));
  const CliRun load = run(load_args(
      domain, partition, {"--rate", "100000", "--max-in-flight", "1", "-n", "40", "-f", "json"}));
  ASSERT_EQ(load.code, kExitOk) << load.err << load.out;
  const json summary = json::parse(load.out);
  std::vector<LoadSample> s = read_load_records(records_).samples;
  ASSERT_EQ(s.size(), 40u);
  std::sort(s.begin(), s.end(),
            [](const LoadSample& a, const LoadSample& b) { return a.sequence < b.sequence; });
  std::vector<std::uint64_t> lags;
  for (std::size_t i = 0; i < s.size(); ++i) {
    // One in flight: each request is sent only once the previous one has its reply.
    if (i > 0) {
      EXPECT_GE(s[i].sent_us, s[i - 1].finished_us) << i;
    }
    EXPECT_EQ(s[i].end_to_end_us(), s[i].finished_us - s[i].scheduled_us);
    lags.push_back(static_cast<std::uint64_t>(s[i].sent_us - s[i].scheduled_us));
  }
  // The last arrival was due long before it could be sent: its wait is most of its latency.
  EXPECT_GT(s.back().sent_us - s.back().scheduled_us, s.back().finished_us - s.back().sent_us);
  expect_percentiles(summary["latency_us"]["send_lag"], lags, "send lag");
  EXPECT_GE(summary["latency_us"]["end_to_end"]["max"].get<std::int64_t>(),
            s.back().finished_us - s.back().scheduled_us);
}

TEST_F(LoadDds, ADurationRunStopsSendingAtItsEndAndPrintsTheTextReport) {
  const std::uint32_t domain = kFirstDomain + 4;
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(domain, partition, 2));
  const CliRun load =
      run(load_args(domain, partition, {"--concurrency", "2", "--duration", "0.5"}));
  ASSERT_EQ(load.code, kExitOk) << load.err << load.out;
  const LoadRecords records = read_load_records(records_);
  ASSERT_FALSE(records.samples.empty());
  for (const LoadSample& s : records.samples)
    EXPECT_LT(s.sent_us, 500'000);
  EXPECT_NE(load.out.find("closed loop, concurrency 2, 0.5 s"), std::string::npos) << load.out;
  EXPECT_NE(load.out.find("requests: " + std::to_string(records.samples.size()) + " measured, " +
                          std::to_string(records.samples.size()) + " replies, 0 lost"),
            std::string::npos)
      << load.out;
  EXPECT_NE(load.out.find("statuses: ok " + std::to_string(records.samples.size()) + " (100.0 %)"),
            std::string::npos)
      << load.out;
  const CliRun report = run({"report", records_});
  EXPECT_EQ(report.out, load.out);
}

TEST_F(LoadDds, AScenarioFileWorkloadWithPlannerOptions) {
  // A Moving AI map and scenario (written from a testbed grid), A* with octile costs: every
  // problem is planned in turn, with the options given, and A*'s lengths are the optimal ones.
  core::TestbedOptions o;
  o.size = 101;
  const core::TestbedTask task = core::generate_testbed(core::TestbedType::tetris, 5, o);
  const std::string map = (dir_ / "bed.map").string();
  core::write_movingai_map(task.grid, map);
  std::vector<core::ScenarioProblem> problems;
  core::Engine engine;
  core::Query query;
  query.algorithm = core::Algorithm::astar;
  query.costs = core::CostModel::octile();
  for (std::int32_t i = 0; i < 5; ++i) {
    core::ScenarioProblem p;
    p.map = "bed.map";
    p.map_width = p.map_height = 101;
    p.start = task.start;
    p.goal = task.goal;
    p.goal.y = (task.goal.y + 11 * i) % 101;
    if (!task.grid.is_free(p.goal)) p.goal = task.goal;
    query.start = p.start;
    query.goal = p.goal;
    const core::PlanResult r = engine.plan(task.grid, query, {});
    ASSERT_EQ(r.status, core::Status::ok);
    p.optimal_length = r.telemetry.length;
    problems.push_back(p);
  }
  core::write_movingai_scen(problems, map + ".scen");

  const std::uint32_t domain = kMoreDomain + 1;
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(domain, partition, 2));
  const CliRun load = run({"load",        "--domain", std::to_string(domain),
                           "--partition", partition,  "--map",
                           map,           "-a",       "astar",
                           "--costs",     "octile",   "-c",
                           "2",           "-n",       "20",
                           "--records",   records_,   "-q",
                           "-f",          "json"});
  ASSERT_EQ(load.code, kExitOk) << load.err << load.out;
  const json summary = json::parse(load.out);
  EXPECT_EQ(summary["statuses"], json({{"ok", 20}}));
  EXPECT_EQ(summary["settings"]["planner"], "astar, costs octile, seed 1");
  const LoadRecords records = read_load_records(records_);
  ASSERT_EQ(records.samples.size(), 20u);
  std::map<std::uint32_t, int> per_problem;
  for (const LoadSample& s : records.samples) {
    ++per_problem[s.problem];
    ASSERT_LT(s.problem, problems.size());
    EXPECT_EQ(s.map_id, "bed");
    EXPECT_EQ(s.query.algorithm, core::Algorithm::astar);
    EXPECT_EQ(s.query.costs, core::CostModel::octile());
    EXPECT_EQ(s.query.goal, problems[s.problem].goal);
    EXPECT_NEAR(s.telemetry.length, problems[s.problem].optimal_length, 1e-9);
  }
  EXPECT_EQ(per_problem, (std::map<std::uint32_t, int>{{0, 4}, {1, 4}, {2, 4}, {3, 4}, {4, 4}}));
}

TEST_F(LoadDds, TheEngineAsALibraryWithAQueryPerProblem) {
  // How another driver (the experiment's remote mode) would use the engine: its own workload,
  // each problem with its own query, one run_load, the samples to its own observer.
  const std::uint32_t domain = kFirstDomain + 6;
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(domain, partition, 2));
  client::Client service(client::test::client_options(domain, partition));
  ASSERT_TRUE(service.wait_for_server(client::test::kPatience));

  core::TestbedOptions o;
  o.size = 101;
  Workload workload = testbed_workload(core::TestbedType::rect, 3, 2, o);
  const std::vector<LoadProblem> base = workload.problems;
  workload.problems.clear();
  const core::Algorithm algorithms[] = {core::Algorithm::astar, core::Algorithm::wastar,
                                        core::Algorithm::rstar};
  for (std::uint32_t i = 0; i < 6; ++i) {
    LoadProblem p = base[i % 2];
    core::Query q;
    q.start = p.start;
    q.goal = p.goal;
    q.algorithm = algorithms[i % 3];
    q.weight = q.algorithm == core::Algorithm::astar ? 0 : 2;
    q.seed = 100 + i;
    p.query = q;
    workload.problems.push_back(p);
  }
  prepare_grids(service, workload, /*map_ref=*/true, PlannerOptions{}, std::chrono::seconds(30));
  LoadOptions options;
  options.concurrency = 2;
  options.requests = 6;
  std::vector<LoadSample> seen;
  const LoadRunInfo info =
      run_load(service, workload, options, [&](const LoadSample& s) { seen.push_back(s); });
  EXPECT_EQ(info.measured_requests, 6u);
  EXPECT_EQ(info.warmup_requests, 0u);
  ASSERT_EQ(seen.size(), 6u);
  core::Engine engine;
  for (const LoadSample& s : seen) {
    SCOPED_TRACE(s.problem);
    const LoadProblem& p = workload.problems[s.problem];
    EXPECT_EQ(s.status, client::Status::ok) << s.message;
    EXPECT_TRUE(s.path_valid);
    EXPECT_EQ(s.query.algorithm, p.query->algorithm);
    EXPECT_EQ(s.telemetry.seed, p.query->seed);
    // The server planned exactly this query: the same telemetry as planning it here.
    const core::PlanResult local = engine.plan(workload.grids[p.grid].grid, *p.query, {});
    client::test::expect_same_telemetry(s.telemetry, local.telemetry);
  }
}

TEST_F(LoadDds, WithRetryRefusedAMapThatHasNotArrivedYetIsWaitedFor) {
  // A request by reference to a map the server does not hold yet (with several servers: the one
  // chosen is not the one that confirmed the map) is answered unknown_map; with retry_refused the
  // engine sends it again until the map has arrived. The map is published once the server has
  // refused a request for it (its counters say so), so that there is a refusal to retry.
  const std::uint32_t domain = kMoreDomain + 3;
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(domain, partition, 1));
  client::Client service(client::test::client_options(domain, partition));
  ASSERT_TRUE(service.wait_for_server(client::test::kPatience));

  core::TestbedOptions o;
  o.size = 101;
  Workload workload = testbed_workload(core::TestbedType::rect, 1, 1, o);
  const std::string map_id = "late/" + std::to_string(::getpid());
  workload.grids.at(0).source = client::MapRef{map_id, 1};
  LoadOptions options;
  options.concurrency = 2;
  options.requests = 20;
  options.retry_refused = true;
  std::size_t not_ok = 0;
  std::thread publisher([&] {
    EXPECT_TRUE(server->wait_until([](const server::ServerCounters& c) { return c.rejected >= 1; },
                                   std::chrono::seconds(60)));
    service.publish_map(map_id, 1, workload.grids.at(0).grid);
  });
  const LoadRunInfo info = run_load(service, workload, options, [&](const LoadSample& s) {
    if (s.status != client::Status::ok) ++not_ok;
  });
  publisher.join();
  EXPECT_EQ(info.measured_requests, 20u);
  EXPECT_EQ(not_ok, 0u);
  EXPECT_GT(info.retried_requests, 0u) << "the map was there before the first request?";
}

TEST_F(LoadDds, WithRetryRefusedABusyServerStillPlansEveryRequestOnce) {
  // One worker and a queue of one against eight requests in flight: most sends are answered
  // busy at once. With retry_refused the engine sends them again until they are planned, so the
  // observer sees a planning outcome for every problem, exactly once. Domain 227 (the
  // experiment's remote tests'), a partition of its own.
  const std::uint32_t domain = kMoreDomain + 4;
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(domain, partition, 1);
  so.queue_capacity = 1;
  const auto server = start_server(so);
  client::Client service(client::test::client_options(domain, partition));
  ASSERT_TRUE(service.wait_for_server(client::test::kPatience));

  core::TestbedOptions o;
  o.size = 201;
  Workload workload = testbed_workload(core::TestbedType::rect, 1, 4, o);
  const std::vector<LoadProblem> base = workload.problems;
  workload.problems.clear();
  for (std::uint32_t i = 0; i < 200; ++i) {
    LoadProblem p = base[i % base.size()];
    core::Query q;
    q.start = p.start;
    q.goal = p.goal;
    q.algorithm = core::Algorithm::astar;
    p.query = q;
    workload.problems.push_back(p);
  }
  prepare_grids(service, workload, /*map_ref=*/true, PlannerOptions{}, std::chrono::seconds(30));
  LoadOptions options;
  options.concurrency = 8;
  options.requests = workload.problems.size();
  options.retry_refused = true;
  std::vector<int> per_problem(workload.problems.size(), 0);
  std::size_t not_planned = 0;
  const LoadRunInfo info = run_load(service, workload, options, [&](const LoadSample& s) {
    ++per_problem.at(s.problem);
    if (!client::to_core(s.status) || !s.path_valid) ++not_planned;
  });
  EXPECT_EQ(info.measured_requests, workload.problems.size());
  EXPECT_EQ(not_planned, 0u);
  EXPECT_EQ(per_problem, std::vector<int>(workload.problems.size(), 1));
  // Eight requests in flight against room for two cannot all have been taken at once.
  EXPECT_GT(info.retried_requests, 0u);
  EXPECT_GT(server->counters().busy, 0u);
}

TEST_F(LoadDds, RequestsWithoutAReplyAreLostLoudly) {
  // A "server" that takes requests and never answers: a request reader and a reply writer on the
  // service's topics, so the client matches it and sends.
  const std::uint32_t domain = kFirstDomain + 5;
  const std::string partition = unique_partition();
  wire::dds::Participant participant(domain);
  wire::EndpointOptions endpoints;
  endpoints.partitions = {partition};
  wire::RequestReader requests(participant, endpoints);
  wire::ReplyWriter replies(participant, endpoints);

  const CliRun load = run(load_args(
      domain, partition, {"--concurrency", "3", "--requests", "3", "--reply-wait-ms", "300"}));
  EXPECT_EQ(load.code, kExitUnavailable) << load.err;
  EXPECT_NE(load.out.find("!!! 3 of 3 requests LOST"), std::string::npos) << load.out;
  EXPECT_NE(load.out.find("requests: 3 measured, 0 replies, 3 lost"), std::string::npos)
      << load.out;
  EXPECT_NE(load.err.find("exit code 3: 3 requests lost (no reply within 300 ms)"),
            std::string::npos)
      << load.err;
  const CliRun report = run({"report", records_});
  EXPECT_EQ(report.code, kExitUnavailable);
  EXPECT_EQ(report.out, load.out);
}

TEST_F(LoadDds, NoServerIsExitCodeThree) {
  const CliRun load =
      run(load_args(kMoreDomain + 2, unique_partition(), {"-n", "5", "--server-wait-ms", "200"}));
  EXPECT_EQ(load.code, kExitUnavailable);
  EXPECT_NE(load.err.find("no rstar server found within 200 ms"), std::string::npos) << load.err;
}

TEST_F(LoadDds, TheCommandLineIsCheckedBeforeAnythingIsSent) {
  const CliRun help = run({"load", "--help"});
  EXPECT_EQ(help.code, kExitOk);
  for (const char* text : {"--concurrency", "--rate", "--duration", "--requests", "--warmup",
                           "--testbed", "--map-ref", "--records", "Examples:", "Exit codes:"})
    EXPECT_NE(help.out.find(text), std::string::npos) << text;

  const CliRun both = run({"load", "--testbed", "rect", "-c", "2", "-r", "10"});
  EXPECT_EQ(both.code, kExitUsage);
  const CliRun nothing = run({"load", "-n", "3"});
  EXPECT_EQ(nothing.code, kExitUsage);
  EXPECT_NE(nothing.err.find("no workload"), std::string::npos) << nothing.err;
  const CliRun too_many = run({"load", "--testbed", "rect", "--testbed-count", "17",
                               "--testbed-size", "16", "--map-ref", "--server-wait-ms", "0"});
  EXPECT_EQ(too_many.code, kExitUsage);
  EXPECT_NE(too_many.err.find("at most 16 maps of one client"), std::string::npos) << too_many.err;
  const CliRun expansions = run({"load", "--testbed", "rect", "--max-expansions", "5"});
  EXPECT_EQ(expansions.code, kExitUsage);
  EXPECT_NE(expansions.err.find("--max-expansions is not carried"), std::string::npos);
}

}  // namespace
}  // namespace rstar::cli
