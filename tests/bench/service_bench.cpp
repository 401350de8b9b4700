// rstar_service_bench: what the planning service costs on top of planning, and how it scales.
// Prints figures; never pass/fail. Three parts, repeated --runs times, with medians at the end:
//  1. service overhead = end-to-end latency (rstar::client) − planning time (the server's
//     telemetry), p50 and p99, one request at a time against an rstar-server process with 1
//     worker, for a 501×501 grid inline and by map reference, with a long plan (A* across the
//     grid, ~0.6 ms, during which both processes' cores go idle) and a short one (to a neighbour
//     of the start: requests back to back); each against three servers: the waitset intake
//     (--intake thread, as before the request listener), the listener intake (the default) and
//     the listener with --idle-spin-us (idle workers poll the queue first); the overhead as the
//     client measures it (to the reply's arrival on its receive thread) and as the caller sees
//     it (to plan() returning: the caller's own wake-up too); the CPU both processes spend per
//     request;
//  2. the transport's floor for the same payloads: ddsperf ping / pong between two processes on
//     the same domain and CYCLONEDDS_URI, back to back (ddsperf's default) and paced at the long
//     plans' request rate (both sides idle in between, as with a planning server). ddsperf
//     prints half of each round trip it measures (its latency: source timestamp to the pong's
//     arrival, divided by 2); a request and its reply differ in size, so the floor of one request
//     is that figure for the request's payload plus that for the reply's;
//  3. throughput with 1 and 2 server workers (map references, several requests in flight)
//     against the same planning run in-process on 1 and 2 threads, with the CPU the server and
//     the client spend per request, and from those the share of in-process throughput that
//     these cores could give at best with the client on them.
//
//   rstar_service_bench [--server EXE] [--ddsperf EXE] [--domain D] [--runs R] [--requests N]
//                       [--throughput-requests M] [--algorithm astar|wastar|rstar]
//                       [--costs S,D|octile] [--size N] [--idle-spin-us U] [--default-malloc]
//                       [--routing]
//  --routing: instead, the cost of rstar's reply routing (every client of the partition receives
//  every reply and its reader's client-id filter drops the others') against a reply reaching only
//  the client that asked, with 0, 8 and 32 idle clients.
//
// CYCLONEDDS_URI is used as set; when unset, the loopback configuration of the source tree.

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "child_process.hpp"
#include "rstar/client/client.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/core/testbed.hpp"
#include "rstar/wire/allocator.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;
using rstar::client::Client;
using rstar::client::Request;
using rstar::client::Result;
using rstar::client::Status;

struct Options {
  std::string server = RSTAR_SERVER_EXE;
  std::string ddsperf = "ddsperf";
  std::uint32_t domain = 217;
  int runs = 3;
  int requests = 300;
  int throughput_requests = 400;
  std::string algorithm = "astar";
  std::string costs = "10,14";
  std::int32_t size = 501;  ///< of the throughput workload's grids
  /// --routing: measure reply routing (filter vs. per-client partition) instead.
  bool routing = false;
  /// The overhead is measured with the server's default (no idle spin) and with this spin.
  int idle_spin_us = 300;
  /// --default-malloc: glibc's allocator as it comes, in the bench, the servers and ddsperf
  /// (by default all three keep large blocks on the heap: rstar::client::tune_allocator_...).
  bool default_malloc = false;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}
double median(const std::vector<double>& v) {
  return percentile(v, 0.5);
}

/// For ddsperf, glibc tunables with the thresholds rstar's processes set for themselves
/// (rstar::wire::tune_allocator_for_large_samples); none when the user set GLIBC_TUNABLES.
std::vector<std::string> tuned_malloc_env() {
  if (std::getenv("GLIBC_TUNABLES") != nullptr) return {};
  return {"GLIBC_TUNABLES=glibc.malloc.mmap_threshold=" +
          std::to_string(rstar::wire::kTunedMmapThreshold) +
          ":glibc.malloc.trim_threshold=" + std::to_string(rstar::wire::kTunedTrimThreshold)};
}

/// A child process, its stdout and stderr to `output`, sent SIGTERM and reaped when it goes away.
rstar::test::ChildProcess spawn(const std::vector<std::string>& args, const fs::path& output,
                                const std::vector<std::string>& env = {}) {
  rstar::test::ChildProcess child({.argv = args,
                                   .env = env,
                                   .stdout_to = output,
                                   .stderr_to = output,
                                   .destroy_signal = SIGTERM});
  if (!child.started()) throw std::runtime_error(child.error());
  return child;
}

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() /
         ("rstar-service-bench-" + std::to_string(getpid()) + "-" + name);
}

/// CPU time process `pid`'s threads have used so far, in µs: the sum of
/// /proc/PID/task/*/schedstat, which counts in ns (utime and stime count only clock ticks).
/// Threads that have ended are not in it: for the servers, whose threads live as long as they.
double process_cpu_us(pid_t pid) {
  double ns = 0;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    std::ifstream stat(task.path() / "schedstat");
    double on_cpu_ns = 0;
    if (stat >> on_cpu_ns) ns += on_cpu_ns;
  }
  return ns / 1000.0;
}

/// CPU time this process has used so far, ended threads included, in µs.
double own_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) / 1e3;
}

/// An rstar-server process on its own partition.
class ServerProcess {
 public:
  ServerProcess(const Options& o, int workers, const std::string& partition, int idle_spin_us = 0,
                const std::string& intake = "listener")
      : log_(scratch("server.log")),
        child_(spawn({o.server, "--domain", std::to_string(o.domain), "--partition", partition,
                      "--workers", std::to_string(workers), "--queue", "1024", "--log-level",
                      "warn", "--status-period-ms", "1000", "--idle-spin-us",
                      std::to_string(idle_spin_us), "--intake", intake},
                     log_)) {}
  /// CPU time the server process's threads have used so far, in µs.
  double cpu_us() const { return process_cpu_us(child_.pid()); }

 private:
  fs::path log_;
  rstar::test::ChildProcess child_;
};

struct Overhead {
  double p50_us = 0;
  double p99_us = 0;
  double latency_p50_us = 0;
  double planning_p50_us = 0;
  double caller_p50_us = 0;  ///< the overhead as the caller sees it: until plan() returns
  double server_cpu_us = 0;  ///< per request, all the server's threads, planning included
  double client_cpu_us = 0;  ///< per request, all this process's threads (the client's)
};

Overhead measure_overhead(Client& client, const ServerProcess& server, const Request& request,
                          int count) {
  for (int i = 0; i < 20; ++i) {
    const Result r = client.plan(request, 30s);
    if (!r.ok())
      throw std::runtime_error("warm-up: " + std::string(to_string(r.status)) + ": " + r.message);
  }
  std::vector<double> overhead, latency, planning, caller;
  const double server_cpu0 = server.cpu_us();
  const double client_cpu0 = own_cpu_us();
  for (int i = 0; i < count; ++i) {
    const auto t0 = Clock::now();
    const Result r = client.plan(request, 30s);
    const auto wall = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (!r.ok()) throw std::runtime_error(std::string(to_string(r.status)) + ": " + r.message);
    const auto lat = static_cast<double>(r.latency.count());
    const auto plan = static_cast<double>(r.telemetry.time_us);
    overhead.push_back(lat - plan);
    latency.push_back(lat);
    planning.push_back(plan);
    caller.push_back(wall - plan);
  }
  const double server_cpu = (server.cpu_us() - server_cpu0) / count;
  const double client_cpu = (own_cpu_us() - client_cpu0) / count;
  return {median(overhead), percentile(overhead, 0.99),
          median(latency),  median(planning),
          median(caller),   server_cpu,
          client_cpu};
}

struct PingFigures {
  double p50_us = 0;
  double p99_us = 0;
};

/// ddsperf ping / pong with samples of `size` bytes for `seconds`; the medians of its per-second
/// p50 and p99 latency figures (half the round trip: ddsperf divides by 2). rate_hz 0: the next
/// ping as soon as the pong is back (ddsperf's default); otherwise pings at that rate, so that both
/// sides sit idle in between as they do while a server plans.
PingFigures ddsperf_latency(const Options& o, std::size_t size, int seconds, int rate_hz = 0) {
  const std::string domain = std::to_string(o.domain);
  const fs::path pong_out = scratch("pong.out");
  const fs::path ping_out = scratch("ping.out");
  // ddsperf with the allocator thresholds rstar's processes set for themselves (allocator.hpp).
  const std::vector<std::string> env =
      o.default_malloc ? std::vector<std::string>{} : tuned_malloc_env();
  rstar::test::ChildProcess pong =
      spawn({o.ddsperf, "-i", domain, "-D", std::to_string(seconds + 5), "pong"}, pong_out, env);
  std::vector<std::string> ping_args = {o.ddsperf, "-i", domain, "-D", std::to_string(seconds),
                                        "ping"};
  if (rate_hz > 0) ping_args.push_back(std::to_string(rate_hz) + "Hz");
  ping_args.insert(ping_args.end(), {"size", std::to_string(size)});
  rstar::test::ChildProcess ping = spawn(ping_args, ping_out, env);
  ping.wait();
  pong.stop();
  std::ifstream in(ping_out);
  const std::regex line(
      R"(size (\d+) mean [\d.]+us min [\d.]+us 50% ([\d.]+)us 90% [\d.]+us 99% ([\d.]+)us)");
  std::vector<double> p50, p99;
  for (std::string text; std::getline(in, text);) {
    std::smatch m;
    if (std::regex_search(text, m, line)) {
      p50.push_back(std::stod(m[2]));
      p99.push_back(std::stod(m[3]));
    }
  }
  fs::remove(ping_out);
  fs::remove(pong_out);
  if (p50.empty()) throw std::runtime_error("no ddsperf figures (is cyclonedds-tools installed?)");
  return {median(p50), median(p99)};
}

/// The throughput workload: A*/WA*/R* from the left to the right edge of 8 testbed grids, 4 goal
/// rows each.
struct Workload {
  std::vector<rstar::core::TestbedTask> tasks;
  std::vector<std::pair<std::size_t, rstar::core::Query>> queries;  // (task, query)
};

Workload make_workload(const Options& o) {
  Workload w;
  rstar::core::TestbedOptions to;
  to.size = o.size;
  for (std::uint64_t seed = 1; seed <= 8; ++seed)
    w.tasks.push_back(rstar::core::generate_testbed(rstar::core::TestbedType::rect, seed, to));
  rstar::core::Engine engine;
  for (std::size_t t = 0; t < w.tasks.size(); ++t) {
    const auto& task = w.tasks[t];
    for (const std::int32_t dy : {0, -60, 60, 120}) {
      rstar::core::Query q;
      q.start = task.start;
      q.goal = {task.goal.x, std::clamp(task.goal.y + dy, 0, task.grid.height() - 1)};
      if (!task.grid.is_free(q.goal)) q.goal = task.goal;
      q.algorithm = rstar::core::parse_algorithm(o.algorithm);
      q.costs = rstar::core::CostModel::parse(o.costs);
      // Goals the start cannot reach are replaced by the task's own (connected by construction).
      if (engine.plan(task.grid, q).status != rstar::core::Status::ok) q.goal = task.goal;
      w.queries.emplace_back(t, q);
    }
  }
  return w;
}

struct Throughput {
  double per_second = 0;
  double mean_planning_us = 0;
  double server_cpu_us = 0;  ///< per request (service only): all the server's threads
  double client_cpu_us = 0;  ///< per request (service only): all this process's threads
};

/// Planning only: `threads` workers with an Engine each, warmed on every query first (as the
/// server's workers are by the warm-up requests).
Throughput in_process_throughput(const Workload& w, int threads, int total) {
  std::atomic<int> next{0};
  std::atomic<int> failures{0};
  std::atomic<std::int64_t> planning_us{0};
  std::vector<rstar::core::Engine> engines(static_cast<std::size_t>(threads));
  for (auto& engine : engines) {
    for (const auto& [t, q] : w.queries)
      (void)engine.plan(w.tasks[t].grid, q);
  }
  const auto t0 = Clock::now();
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) {
    pool.emplace_back([&, i] {
      rstar::core::Engine& engine = engines[static_cast<std::size_t>(i)];
      for (int k = next++; k < total; k = next++) {
        const auto& [t, q] = w.queries[static_cast<std::size_t>(k) % w.queries.size()];
        const rstar::core::PlanResult r = engine.plan(w.tasks[t].grid, q);
        if (r.status != rstar::core::Status::ok) ++failures;
        planning_us += r.telemetry.time_us;
      }
    });
  }
  for (auto& t : pool)
    t.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (failures > 0) throw std::runtime_error("in-process planning failed");
  return {total / seconds, static_cast<double>(planning_us.load()) / total};
}

Throughput service_throughput(Client& client, const ServerProcess& server, const Workload& w,
                              int total, int window) {
  auto request_for = [&](int k) {
    const auto& [t, q] = w.queries[static_cast<std::size_t>(k) % w.queries.size()];
    Request r;
    r.query = q;
    r.grid = rstar::client::MapRef{"bench-" + std::to_string(t), 1};
    return r;
  };
  // Warm every worker's workspace and make sure every map has arrived.
  for (std::size_t k = 0; k < w.queries.size(); ++k) {
    for (;;) {
      const Result r = client.plan(request_for(static_cast<int>(k)), 30s);
      if (r.ok()) break;
      if (r.status != Status::unknown_map) {
        throw std::runtime_error("warm-up: " + std::string(to_string(r.status)) + ": " + r.message);
      }
      std::this_thread::sleep_for(1ms);
    }
  }
  std::vector<std::future<Result>> in_flight;
  int sent = 0;
  int done = 0;
  std::int64_t planning_us = 0;
  const double server_cpu0 = server.cpu_us();
  const double client_cpu0 = own_cpu_us();
  const auto t0 = Clock::now();
  while (done < total) {
    while (sent < total && sent - done < window)
      in_flight.push_back(client.plan_async(request_for(sent++), 60s));
    const Result r = in_flight[static_cast<std::size_t>(done)].get();
    if (!r.ok()) throw std::runtime_error(std::string(to_string(r.status)) + ": " + r.message);
    planning_us += r.telemetry.time_us;
    ++done;
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return {total / seconds, static_cast<double>(planning_us) / total,
          (server.cpu_us() - server_cpu0) / total, (own_cpu_us() - client_cpu0) / total};
}

/// The server set-ups the overhead is measured with, one fresh 1-worker server each.
struct Setup {
  const char* name;
  const char* intake;
  bool spin;  ///< the workers spin Options::idle_spin_us when idle
};
constexpr std::array<Setup, 3> kSetups = {{{"waitset intake (before)", "thread", false},
                                           {"listener intake (default)", "listener", false},
                                           {"listener intake + idle spin", "listener", true}}};

/// What is measured: the grid inline or by reference; A* across the grid (the long plan, ~0.6 ms:
/// both machines' cores go idle meanwhile) or to a neighbour of the start (the short plan, a few
/// µs: requests back to back, as ddsperf's default pings are).
enum Kind { kInlineLong, kByRefLong, kInlineShort, kByRefShort, kKinds };
constexpr std::array<const char*, kKinds> kKindNames = {
    "inline 501x501, long plan ", "by reference,   long plan ", "inline 501x501, short plan",
    "by reference,   short plan"};

/// ddsperf payloads: the 501x501 grid, the long plan's reply, and a small sample (a request by
/// reference, the short plan's reply).
enum Payload { kGridBytes, kReplyBytes, kSmallBytes, kPayloads };
constexpr std::array<const char*, kPayloads> kPayloadNames = {"grid", "reply", "small"};

struct Run {
  std::array<std::array<Overhead, kKinds>, kSetups.size()> overhead{};
  std::array<std::size_t, kPayloads> bytes{};
  std::array<PingFigures, kPayloads> ping{};        ///< back to back
  std::array<PingFigures, kPayloads> ping_paced{};  ///< at the long plans' request rate
  int paced_hz = 0;
  std::map<int, Throughput> service;
  std::map<int, Throughput> in_process;
};

/// The transport's floor for a request of payload `a` answered with payload `b`: ddsperf's
/// latency (half a symmetric round trip) for each way.
double floor_us(const std::array<PingFigures, kPayloads>& ping, Payload a, Payload b) {
  return ping[a].p50_us + ping[b].p50_us;
}
/// Each kind's floor: back to back for the short plans, paced for the long ones.
double floor_for(const Run& r, Kind k) {
  switch (k) {
    case kInlineLong:
      return floor_us(r.ping_paced, kGridBytes, kReplyBytes);
    case kByRefLong:
      return floor_us(r.ping_paced, kSmallBytes, kReplyBytes);
    case kInlineShort:
      return floor_us(r.ping, kGridBytes, kSmallBytes);
    case kByRefShort:
    case kKinds:
      break;
  }
  return floor_us(r.ping, kSmallBytes, kSmallBytes);
}

/// An estimate of the most of in-process throughput the service can give with `workers`
/// workers when the client runs on the same cores: in-process, `workers` cores each plan one
/// request per planning time; through the service, the machine's cores spend the server's and
/// the client's CPU per request (planning included). Not a bound: CPU time does not show what
/// waits on what.
double best_share(const Run& r, int workers) {
  const Throughput& s = r.service.at(workers);
  const double cores = std::max(1u, std::thread::hardware_concurrency());
  const double service_per_s = cores / std::max(s.server_cpu_us + s.client_cpu_us, 1.0);
  const double in_process_per_s =
      workers / std::max(r.in_process.at(workers).mean_planning_us, 1.0);
  return std::min(1.0, service_per_s / in_process_per_s);
}

Run run_once(const Options& o, int run_index) {
  Run run;
  const std::string partition =
      "rstar-service-bench/" + std::to_string(getpid()) + "/" + std::to_string(run_index);
  const auto task = rstar::core::generate_testbed(rstar::core::TestbedType::rect, 1);
  rstar::client::ClientOptions co;
  co.domain = o.domain;
  co.partitions = {partition};
  std::size_t path_cells = 0;
  rstar::core::Cell near = task.start;  // a free neighbour of the start: the short plan's goal
  for (const auto& [dx, dy] : {std::pair{1, 0}, {0, 1}, {-1, 0}, {0, -1}}) {
    const rstar::core::Cell c{task.start.x + dx, task.start.y + dy};
    if (task.grid.in_bounds(c) && task.grid.is_free(c)) {
      near = c;
      break;
    }
  }
  for (std::size_t s = 0; s < kSetups.size(); ++s) {
    const Setup& setup = kSetups[s];
    const int spin_us = setup.spin ? o.idle_spin_us : 0;
    const std::string part = partition + "/" + setup.intake + std::to_string(spin_us);
    ServerProcess server(o, 1, part, spin_us, setup.intake);
    rstar::client::ClientOptions oco = co;
    oco.partitions = {part};
    Client client(oco);
    if (!client.wait_for_server(30s)) throw std::runtime_error("rstar-server did not appear");
    Request inline_long;
    inline_long.query.start = task.start;
    inline_long.query.goal = task.goal;
    inline_long.query.algorithm = rstar::core::Algorithm::astar;
    inline_long.grid = rstar::client::to_occupancy(task.grid);  // a robot's values, converted once
    Request inline_short = inline_long;
    inline_short.query.goal = near;
    client.publish_map("bench-map", 1, task.grid);
    Request by_ref_long = inline_long;
    by_ref_long.grid = rstar::client::MapRef{"bench-map", 1};
    Request by_ref_short = inline_short;
    by_ref_short.grid = by_ref_long.grid;
    while (client.plan(by_ref_long, 30s).status == Status::unknown_map) {
      std::this_thread::sleep_for(1ms);  // the map is on its way
    }
    path_cells = client.plan(inline_long, 30s).path.size();
    auto& row = run.overhead[s];
    row[kInlineLong] = measure_overhead(client, server, inline_long, o.requests);
    row[kByRefLong] = measure_overhead(client, server, by_ref_long, o.requests);
    row[kInlineShort] = measure_overhead(client, server, inline_short, o.requests);
    row[kByRefShort] = measure_overhead(client, server, by_ref_short, o.requests);
  }
  // The payloads: the grid's values (the request is a little more), the long plan's path, and a
  // small sample (a request by reference is ~200 B, the short plan's reply less).
  run.bytes = {task.grid.cell_count(), 8 * path_cells + 100, 200};
  // Paced at the rate the long plans went out by reference (one at a time).
  const double long_latency_us = run.overhead[1][kByRefLong].latency_p50_us;
  run.paced_hz = static_cast<int>(1e6 / std::max(long_latency_us, 100.0));
  for (std::size_t p = 0; p < kPayloads; ++p) {
    run.ping[p] = ddsperf_latency(o, run.bytes[p], 5);
    run.ping_paced[p] = ddsperf_latency(o, run.bytes[p], 5, run.paced_hz);
  }

  // Each service figure right after its in-process twin, so that both see the same machine.
  const Workload w = make_workload(o);
  for (const int workers : {1, 2}) {
    run.in_process[workers] = in_process_throughput(w, workers, o.throughput_requests);
    ServerProcess server(o, workers, partition + "/tp" + std::to_string(workers));
    rstar::client::ClientOptions tco = co;
    tco.partitions = {partition + "/tp" + std::to_string(workers)};
    Client client(tco);
    if (!client.wait_for_server(30s)) throw std::runtime_error("rstar-server did not appear");
    for (std::size_t t = 0; t < w.tasks.size(); ++t)
      client.publish_map("bench-" + std::to_string(t), 1, w.tasks[t].grid);
    run.service[workers] =
        service_throughput(client, server, w, o.throughput_requests, 4 * workers);
  }
  return run;
}

std::string fixed(double v, int precision = 0) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

/// Reply routing: the cost of a reply reaching every client of the partition and being dropped by
/// all but one (rstar's design: one reply writer, a client-id filter on each client's reader)
/// against a reply reaching only the client that asked (what a per-client reply partition would
/// give). `bystanders` idle clients sit either on the server's partition (they receive and drop
/// every reply) or on partitions of their own (they receive nothing).
struct Routing {
  int bystanders = 0;
  bool shared = false;
  Overhead overhead;  ///< its server_cpu_us: the server's CPU per request
};

Routing measure_routing(const Options& o, int bystanders, bool shared,
                        const std::string& partition) {
  const auto task = rstar::core::generate_testbed(rstar::core::TestbedType::rect, 1);
  ServerProcess server(o, 1, partition);
  rstar::client::ClientOptions co;
  co.domain = o.domain;
  co.partitions = {partition};
  Client client(co);
  if (!client.wait_for_server(30s)) throw std::runtime_error("rstar-server did not appear");
  std::vector<std::unique_ptr<Client>> idle;
  for (int i = 0; i < bystanders; ++i) {
    rstar::client::ClientOptions bo = co;
    if (!shared) bo.partitions = {partition + "/alone/" + std::to_string(i)};
    idle.push_back(std::make_unique<Client>(bo));
    if (shared && !idle.back()->wait_for_server(30s)) throw std::runtime_error("no match");
  }
  client.publish_map("routing-map", 1, task.grid);
  Request by_ref;
  by_ref.query.start = task.start;
  by_ref.query.goal = task.goal;
  by_ref.query.algorithm = rstar::core::Algorithm::astar;
  by_ref.grid = rstar::client::MapRef{"routing-map", 1};
  while (client.plan(by_ref, 30s).status == Status::unknown_map)
    std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(200ms);  // discovery traffic settles
  Routing r;
  r.bystanders = bystanders;
  r.shared = shared;
  r.overhead = measure_overhead(client, server, by_ref, o.requests);
  return r;
}

void run_routing(const Options& o) {
  std::cout << "reply routing: A* by map reference, one request at a time, server with 1 worker; "
               "bystanders = idle clients on the server's partition (each receives and drops every "
               "reply: rstar's filter) or on partitions of their own (a reply reaches only the "
               "client that asked: the per-client-partition design)\n";
  std::map<std::pair<int, bool>, std::vector<Routing>> all;
  for (int run = 0; run < o.runs; ++run) {
    for (const int n : {0, 8, 32}) {
      for (const bool shared : {true, false}) {
        if (n == 0 && !shared) continue;
        const std::string partition = "rstar-service-bench/" + std::to_string(getpid()) +
                                      "/routing/" + std::to_string(run) + "/" + std::to_string(n) +
                                      (shared ? "s" : "a");
        const Routing r = measure_routing(o, n, shared, partition);
        all[{n, shared}].push_back(r);
        std::cout << "run " << run << ": " << n << " bystanders "
                  << (shared ? "sharing the partition" : "elsewhere            ")
                  << "  overhead p50/p99 us " << fixed(r.overhead.p50_us) << "/"
                  << fixed(r.overhead.p99_us) << "  server CPU us/request "
                  << fixed(r.overhead.server_cpu_us) << std::endl;
      }
    }
  }
  std::cout << "\nmedians of " << o.runs << " runs\n";
  for (const auto& [key, rs] : all) {
    std::vector<double> p50, cpu;
    for (const Routing& r : rs) {
      p50.push_back(r.overhead.p50_us);
      cpu.push_back(r.overhead.server_cpu_us);
    }
    std::cout << "  " << key.first << " bystanders "
              << (key.second ? "sharing the partition" : "elsewhere            ")
              << ": overhead p50 " << fixed(median(p50)) << " us, server CPU " << fixed(median(cpu))
              << " us/request\n";
  }
}

void print_run(const Run& r, int index) {
  std::cout << "run " << index << ": overhead p50/p99 us (";
  for (std::size_t k = 0; k < kKinds; ++k)
    std::cout << (k ? " | " : "") << kKindNames[k];
  std::cout << ")\n";
  for (std::size_t s = 0; s < kSetups.size(); ++s) {
    std::cout << "       " << std::left << std::setw(29) << kSetups[s].name << std::right;
    for (const Overhead& ov : r.overhead[s])
      std::cout << "  " << std::setw(5) << fixed(ov.p50_us) << "/" << std::setw(5) << std::left
                << fixed(ov.p99_us) << std::right;
    std::cout << "\n";
  }
  std::cout << "       ddsperf latency (half its round trip) p50 us, back to back / at "
            << r.paced_hz << " Hz:";
  for (std::size_t p = 0; p < kPayloads; ++p) {
    std::cout << "  " << kPayloadNames[p] << " (" << r.bytes[p] << " B) " << fixed(r.ping[p].p50_us)
              << " / " << fixed(r.ping_paced[p].p50_us);
  }
  std::cout << "  (long plan p50 " << fixed(r.overhead[1][kByRefLong].planning_p50_us) << " us)\n"
            << "       throughput req/s  service 1w " << fixed(r.service.at(1).per_second, 1)
            << " 2w " << fixed(r.service.at(2).per_second, 1) << "  in-process 1t "
            << fixed(r.in_process.at(1).per_second, 1) << " 2t "
            << fixed(r.in_process.at(2).per_second, 1) << "  (mean planning us: service "
            << fixed(r.service.at(1).mean_planning_us) << "/"
            << fixed(r.service.at(2).mean_planning_us) << ", in-process "
            << fixed(r.in_process.at(1).mean_planning_us) << "/"
            << fixed(r.in_process.at(2).mean_planning_us) << ")" << std::endl;
}

int usage(const char* problem) {
  std::cerr
      << "rstar_service_bench: " << problem
      << "\nusage: rstar_service_bench [--server EXE] [--ddsperf EXE] [--domain D] [--runs R] "
         "[--requests N] [--throughput-requests M] [--algorithm astar|wastar|rstar] [--costs "
         "S,D|octile] [--size N] [--idle-spin-us U] [--default-malloc] [--routing]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--routing") {
      o.routing = true;
      continue;
    }
    if (arg == "--default-malloc") {
      o.default_malloc = true;
      continue;
    }
    if (i + 1 >= argc) return usage(("missing value after " + arg).c_str());
    const std::string value = argv[++i];
    if (arg == "--server") {
      o.server = value;
    } else if (arg == "--ddsperf") {
      o.ddsperf = value;
    } else if (arg == "--domain") {
      o.domain = static_cast<std::uint32_t>(std::stoul(value));
    } else if (arg == "--runs") {
      o.runs = std::stoi(value);
    } else if (arg == "--requests") {
      o.requests = std::stoi(value);
    } else if (arg == "--throughput-requests") {
      o.throughput_requests = std::stoi(value);
    } else if (arg == "--algorithm") {
      o.algorithm = value;
    } else if (arg == "--costs") {
      o.costs = value;
    } else if (arg == "--size") {
      o.size = std::stoi(value);
    } else if (arg == "--idle-spin-us") {
      o.idle_spin_us = std::stoi(value);
    } else {
      return usage(("unknown option " + arg).c_str());
    }
  }
  if (std::getenv("CYCLONEDDS_URI") == nullptr) {
    setenv("CYCLONEDDS_URI", "file://" RSTAR_LOOPBACK_CONFIG, 1);
  }
  // As rstar-client and rstar-server do (client.hpp), and ddsperf is run with the same
  // thresholds; --default-malloc leaves glibc's defaults everywhere.
  if (o.default_malloc) {
    setenv("RSTAR_MALLOC_TUNING", "off", 1);
  } else {
    (void)rstar::client::tune_allocator_for_large_grids();
  }
  std::cout << "rstar_service_bench: domain " << o.domain << ", CYCLONEDDS_URI "
            << std::getenv("CYCLONEDDS_URI") << ", " << o.runs << " runs, " << o.requests
            << " sequential requests per overhead figure, " << o.throughput_requests
            << " requests per throughput figure (" << o.algorithm << ", costs " << o.costs
            << ", on 8 testbed grids " << o.size << "x" << o.size << ", 4 goals each)\n"
            << "overhead = client end-to-end latency - server planning time, A* across a 501x501 "
               "testbed grid, one request at a time, server with 1 worker\n";
  try {
    if (o.routing) {
      run_routing(o);
      return 0;
    }
    std::vector<Run> runs;
    for (int i = 0; i < o.runs; ++i) {
      runs.push_back(run_once(o, i));
      print_run(runs.back(), i);
    }
    auto med = [&](auto get) {
      std::vector<double> v;
      for (const Run& r : runs)
        v.push_back(get(r));
      return median(v);
    };
    std::cout << "\nmedians of " << runs.size()
              << " runs (ratio = overhead p50 / the transport's floor, per run, then median; the "
                 "floor is ddsperf's latency, half its round trip, for the request's payload plus "
                 "that for the reply's: back to back for the short plans, paced at the long plans' "
                 "request rate for the long ones)\n";
    for (std::size_t k = 0; k < kKinds; ++k) {
      const double floor = med([&](const Run& r) { return floor_for(r, static_cast<Kind>(k)); });
      std::cout << "  " << kKindNames[k] << "  floor p50 " << std::setw(4) << fixed(floor)
                << " us\n";
      for (std::size_t s = 0; s < kSetups.size(); ++s) {
        std::cout << "      " << std::left << std::setw(29) << kSetups[s].name << std::right
                  << " overhead p50 " << std::setw(4)
                  << fixed(med([&](const Run& r) { return r.overhead[s][k].p50_us; }))
                  << " us, p99 " << std::setw(5)
                  << fixed(med([&](const Run& r) { return r.overhead[s][k].p99_us; }))
                  << " us, ratio "
                  << fixed(med([&](const Run& r) {
                             return r.overhead[s][k].p50_us /
                                    std::max(floor_for(r, static_cast<Kind>(k)), 1.0);
                           }),
                           1)
                  << "x; caller p50 " << std::setw(4)
                  << fixed(med([&](const Run& r) { return r.overhead[s][k].caller_p50_us; }))
                  << " us; CPU/request server " << std::setw(4)
                  << fixed(med([&](const Run& r) { return r.overhead[s][k].server_cpu_us; }))
                  << " us (planning " << std::setw(3)
                  << fixed(med([&](const Run& r) { return r.overhead[s][k].planning_p50_us; }))
                  << "), client " << std::setw(3)
                  << fixed(med([&](const Run& r) { return r.overhead[s][k].client_cpu_us; }))
                  << " us\n";
      }
    }
    std::cout << "  ddsperf latency (half its round trip) p50 / p99 us, back to back and paced:";
    for (std::size_t p = 0; p < kPayloads; ++p) {
      std::cout << "  " << kPayloadNames[p] << " "
                << fixed(med([&](const Run& r) { return r.ping[p].p50_us; })) << "/"
                << fixed(med([&](const Run& r) { return r.ping[p].p99_us; })) << " and "
                << fixed(med([&](const Run& r) { return r.ping_paced[p].p50_us; })) << "/"
                << fixed(med([&](const Run& r) { return r.ping_paced[p].p99_us; }));
    }
    std::cout << "\n"
              << "  throughput: service 1 worker "
              << fixed(med([](const Run& r) { return r.service.at(1).per_second; }), 1)
              << " req/s, 2 workers "
              << fixed(med([](const Run& r) { return r.service.at(2).per_second; }), 1)
              << " req/s; in-process 1 thread "
              << fixed(med([](const Run& r) { return r.in_process.at(1).per_second; }), 1)
              << ", 2 threads "
              << fixed(med([](const Run& r) { return r.in_process.at(2).per_second; }), 1) << "\n"
              << "  ratios (per run, then median): service 2w/1w "
              << fixed(med([](const Run& r) {
                         return r.service.at(2).per_second / r.service.at(1).per_second;
                       }),
                       2)
              << "x; service/in-process 1w "
              << fixed(med([](const Run& r) {
                         return r.service.at(1).per_second / r.in_process.at(1).per_second;
                       }) * 100,
                       1)
              << " %, 2w "
              << fixed(med([](const Run& r) {
                         return r.service.at(2).per_second / r.in_process.at(2).per_second;
                       }) * 100,
                       1)
              << " %; in-process 2t/1t "
              << fixed(med([](const Run& r) {
                         return r.in_process.at(2).per_second / r.in_process.at(1).per_second;
                       }),
                       2)
              << "x\n";
    for (const int w : {1, 2}) {
      std::cout << "  CPU per request, " << w << " worker" << (w > 1 ? "s" : " ") << ": server "
                << fixed(med([&](const Run& r) { return r.service.at(w).server_cpu_us; }))
                << " us (planning "
                << fixed(med([&](const Run& r) { return r.service.at(w).mean_planning_us; }))
                << ", in-process "
                << fixed(med([&](const Run& r) { return r.in_process.at(w).mean_planning_us; }))
                << "), client "
                << fixed(med([&](const Run& r) { return r.service.at(w).client_cpu_us; }))
                << " us; estimated best service/in-process with the client on these cores: "
                << fixed(med([&](const Run& r) { return best_share(r, w); }) * 100, 1) << " %\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "rstar_service_bench: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
