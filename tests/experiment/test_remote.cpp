// `rstar-client experiment --remote` against the real rstar-server binary, started by the test
// on DDS domain 227 with a partition unique to this process: the --quick design gives the same
// records as a local run in every field but times, CPU and the server's id; a server killed in the
// middle of a run ends the command with exit code 3, and --resume against a new server finishes
// it with the same report as an uninterrupted remote run; no server is exit code 3.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "cli/run_cli.hpp"
#include "cli_run.hpp"
#include "experiment_test_util.hpp"
#include "rstar/records/records.hpp"
#include "test_support.hpp"

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr std::uint32_t kDomain = 227;  // the experiment's remote tests
constexpr auto kPatience = 120s;

std::string partition_of_test() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "rstar-experiment-remote/" + std::to_string(::getpid()) + "/" + info->name();
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

#define REQUIRE_STREET_MAPS(maps)                                                         \
  do {                                                                                    \
    if ((maps).empty()) {                                                                 \
      if (std::getenv("CI") != nullptr) FAIL() << "RSTAR_MAPS_DIR is not set or missing"; \
      GTEST_SKIP() << "RSTAR_MAPS_DIR is not set or missing: the city grids need it";     \
    }                                                                                     \
  } while (false)

using test::ChildProcess;
using test::CliRun;
using test::run;
using test::scratch;
using test::street_maps;

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

/// A running rstar-server binary; SIGKILLed if still running at the end.
ChildProcess start_server(const std::string& partition, const std::string& id,
                          const std::vector<std::string>& more = {}) {
  ChildProcess server({.argv = with({RSTAR_SERVER_BINARY, "--domain", std::to_string(kDomain),
                                     "--partition", partition, "--server-id", id, "--workers", "2",
                                     "--status-period-ms", "100", "--log-level", "warn"},
                                    more)});
  EXPECT_TRUE(server.started()) << server.error();
  return server;
}

std::vector<std::string> remote_args(const std::string& partition) {
  return {"--remote",         "--domain", std::to_string(kDomain), "--partition", partition,
          "--server-wait-ms", "60000"};
}

/// The records of a file by run key, with what may differ between a local and a remote run
/// cleared: the times, the worker CPU, the server's id and queue wait.
std::map<std::string, records::RunRecord> comparable(const fs::path& file) {
  const records::ReadResult read = records::read_records(file);
  EXPECT_TRUE(read.complete) << read.problem;
  std::map<std::string, records::RunRecord> out;
  for (records::RunRecord r : read.records) {
    r.mutable_telemetry()->clear_time_us();
    r.mutable_experiment()->clear_worker_cpu_us();
    r.clear_server_id();
    r.clear_queue_wait_us();
    r.clear_finished_unix_us();
    const std::string key = r.experiment().key();
    EXPECT_TRUE(out.emplace(key, std::move(r)).second) << "twice: " << key;
  }
  return out;
}

TEST(ExperimentRemote, QuickGivesTheLocalRecordsInEveryFieldButTimesCpuAndServer) {
  const std::string maps = street_maps();
  REQUIRE_STREET_MAPS(maps);
  const std::string partition = partition_of_test();
  const std::string server_id = "exp-remote-" + std::to_string(getpid());
  // Room for three requests (two planning, one queued) against eight in flight: busy answers
  // are certain, and must be retried, not recorded.
  auto server = start_server(partition, server_id, {"--queue", "1"});
  ASSERT_TRUE(server.started());

  const fs::path local = scratch("remote_quick_local");
  const fs::path remote = scratch("remote_quick_remote");
  const std::vector<std::string> quick = {"--quick", "--maps", maps, "-q", "--no-plots"};
  const CliRun l = run(with({"experiment", "--out", local.string()}, quick));
  ASSERT_EQ(l.code, kExitOk) << l.err << l.out;
  const CliRun r = run(with(with({"experiment", "--out", remote.string()}, quick),
                            with(remote_args(partition), {"--in-flight", "8"})));
  ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  EXPECT_NE(r.out.find("240 runs (0 from records, 240 run now through 1 server (2 workers), 8 "
                       "requests in flight"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("busy answers retried"), std::string::npos) << r.out;

  // Every run carries the id of the server that planned it; local runs carry none.
  const records::ReadResult raw = records::read_records(remote / "records.pb");
  ASSERT_EQ(raw.records.size(), 240u);
  for (const records::RunRecord& rec : raw.records) {
    EXPECT_EQ(rec.server_id(), server_id) << rec.experiment().key();
    EXPECT_TRUE(rec.has_queue_wait_us()) << rec.experiment().key();
  }
  for (const records::RunRecord& rec : records::read_records(local / "records.pb").records)
    EXPECT_TRUE(rec.server_id().empty()) << rec.experiment().key();

  // Status, path validity, length, cost, expansions, cells, local searches, AVOID labels, the
  // parameters used and asked for: all equal.
  const auto a = comparable(local / "records.pb");
  const auto b = comparable(remote / "records.pb");
  ASSERT_EQ(a.size(), 240u);
  ASSERT_EQ(b.size(), a.size());
  for (const auto& [key, want] : a) {
    const auto it = b.find(key);
    ASSERT_NE(it, b.end()) << "missing remotely: " << key;
    EXPECT_EQ(it->second.DebugString(), want.DebugString()) << key;
  }

  // The report knows the CPU figures are missing rather than zero.
  const std::string report = slurp(remote / "report.md");
  EXPECT_NE(report.find("worker CPU not measured (remote)"), std::string::npos);
  EXPECT_NE(report.find("| worker CPU ms, mean / median / max | not measured (remote) |"),
            std::string::npos);
  EXPECT_EQ(report.find("worker CPU 0.0 s"), std::string::npos);
  EXPECT_NE(report.find("ran through rstar servers over DDS"), std::string::npos);
  fs::remove_all(local);
  fs::remove_all(remote);
}

TEST(ExperimentRemote, MoreGridsThanAServerHoldsGoThroughInBatches) {
  // 70 grids (a server holds at most 16 maps of one client by default): published 8 at a time and
  // withdrawn when done, with the same records as locally.
  const std::string partition = partition_of_test();
  auto server = start_server(partition, "exp-remote-many-" + std::to_string(getpid()));
  ASSERT_TRUE(server.started());
  const fs::path local = scratch("remote_many_local");
  const fs::path remote = scratch("remote_many_remote");
  const std::vector<std::string> design = {"--series", "w",         "--types",    "rect",
                                           "--grids",  "70",        "--variants", "tail_safe",
                                           "-q",       "--no-plots"};
  const CliRun l = run(with({"experiment", "--out", local.string()}, design));
  ASSERT_EQ(l.code, kExitOk) << l.err << l.out;
  const CliRun r =
      run(with(with({"experiment", "--out", remote.string()}, design), remote_args(partition)));
  ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  const auto a = comparable(local / "records.pb");
  const auto b = comparable(remote / "records.pb");
  ASSERT_EQ(a.size(), 70u * 7);
  ASSERT_EQ(b.size(), a.size());
  for (const auto& [key, want] : a) {
    const auto it = b.find(key);
    ASSERT_NE(it, b.end()) << "missing remotely: " << key;
    EXPECT_EQ(it->second.DebugString(), want.DebugString()) << key;
  }
  fs::remove_all(local);
  fs::remove_all(remote);
}

/// A design of 1,562 fast runs on one rect grid, so that the server can be killed in the middle.
std::vector<std::string> resume_design(const fs::path& out) {
  return {"experiment", "--out",      out.string(),   "--quick",          "--types",
          "rect",       "--variants", "tail_safe",    "--seeds",          "40",
          "--no-plots", "-q",         "--mask-times", "--run-timeout-ms", "2000"};
}
constexpr std::size_t kResumeRuns = 2 + 39 * 40;

TEST(ExperimentRemote, AServerLostMidRunIsExitThreeAndResumeOnAnotherFinishesTheSameReport) {
  const std::string partition = partition_of_test();
  const fs::path reference = scratch("remote_resume_reference");
  const fs::path dir = scratch("remote_resume_killed");
  {
    auto first = start_server(partition, "exp-remote-ref-" + std::to_string(getpid()));
    ASSERT_TRUE(first.started());
    const CliRun r = run(with(resume_design(reference), remote_args(partition)));
    ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  }

  auto doomed = start_server(partition, "exp-remote-doomed-" + std::to_string(getpid()));
  ASSERT_TRUE(doomed.started());
  // Kill the server once some runs are recorded (bounded wait); one request at a time, so that
  // the experiment is still running then.
  const fs::path records_file = dir / "records.pb";
  std::jthread killer([&](std::stop_token stop) {
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    std::error_code ec;
    while (!stop.stop_requested() && std::chrono::steady_clock::now() < deadline) {
      if (fs::exists(records_file, ec) && fs::file_size(records_file, ec) > 5000) break;
      std::this_thread::sleep_for(1ms);
    }
    doomed.kill();
  });
  const CliRun lost =
      run(with(with(resume_design(dir), remote_args(partition)), {"--in-flight", "1"}));
  killer.join();
  ASSERT_EQ(lost.code, kExitUnavailable) << lost.err << lost.out;
  EXPECT_NE(lost.err.find("the server went away or stopped answering"), std::string::npos)
      << lost.err;
  EXPECT_NE(lost.err.find("continue with --resume"), std::string::npos) << lost.err;
  const records::ReadResult kept_read = records::read_records(records_file);
  EXPECT_TRUE(kept_read.complete) << kept_read.problem;
  const std::size_t kept = kept_read.records.size();
  ASSERT_GT(kept, 0u);
  ASSERT_LT(kept, kResumeRuns);

  auto second = start_server(partition, "exp-remote-second-" + std::to_string(getpid()));
  ASSERT_TRUE(second.started());
  const CliRun resumed = run(with(with(resume_design(dir), remote_args(partition)), {"--resume"}));
  ASSERT_EQ(resumed.code, kExitOk) << resumed.err << resumed.out;
  EXPECT_NE(resumed.out.find("(" + std::to_string(kept) + " from records, " +
                             std::to_string(kResumeRuns - kept) + " run now"),
            std::string::npos)
      << resumed.out;

  const records::ReadResult all = records::read_records(records_file);
  EXPECT_TRUE(all.complete) << all.problem;
  EXPECT_EQ(all.records.size(), kResumeRuns);
  EXPECT_EQ(comparable(records_file).size(), kResumeRuns);  // each run once
  EXPECT_EQ(slurp(dir / "report.md"), slurp(reference / "report.md"));
  fs::remove_all(reference);
  fs::remove_all(dir);
}

TEST(ExperimentRemote, WithoutAServerItIsTheNoServerExitCode) {
  const fs::path dir = scratch("remote_no_server");
  const CliRun r = run({"experiment", "--out", dir.string(), "--quick", "--types", "rect",
                        "--remote", "--domain", std::to_string(kDomain), "--partition",
                        partition_of_test(), "--server-wait-ms", "300", "-q"});
  EXPECT_EQ(r.code, kExitUnavailable) << r.err << r.out;
  EXPECT_NE(r.err.find("no rstar server found within 300 ms on domain 227"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "records.pb"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rstar::cli
