// Load records files: every field of a sample survives the write and the read; the CSV and JSON
// Lines exports carry them; the summary of the records equals the summary of the samples; a
// truncated file is read up to the damage and `report` says so; other files are refused clearly.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"
#include "cli_run.hpp"
#include "load/load_report.hpp"
#include "rstar/core/rng.hpp"
#include "rstar/records/records.hpp"

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::CliRun;
using test::run;

LoadSettings settings() {
  LoadSettings s;
  s.mode = LoadMode::open;
  s.rate = 123.25;
  s.duration_s = 2.5;
  s.requests = 40;
  s.warmup_s = 0.5;
  s.reply_wait_ms = 7000;
  s.workload = "testbed rect seeds 1..4 (101x101)";
  s.map_ref = true;
  s.planner = "rstar tail_safe, costs 10,14, seed 1";
  return s;
}

/// Varied samples: every status kind, several servers, a message with a comma and a quote.
std::vector<LoadSample> samples(std::size_t n) {
  core::Rng rng(5);
  std::vector<LoadSample> out;
  const client::Status statuses[] = {client::Status::ok,   client::Status::ok,
                                     client::Status::ok,   client::Status::no_path,
                                     client::Status::busy, client::Status::lost};
  for (std::size_t i = 0; i < n; ++i) {
    LoadSample s;
    s.sequence = i;
    s.problem = static_cast<std::uint32_t>(i % 4);
    s.map_id = "rect/" + std::to_string(i % 4 + 1);
    s.query.start = {0, static_cast<std::int32_t>(i)};
    s.query.goal = {100, 50};
    s.query.algorithm = core::Algorithm::rstar;
    s.query.variant = core::RStarVariant::paper;
    s.query.seed = 9;
    s.query.rstar.k = 12;
    s.query.rstar.delta = 40;
    s.planning_timeout_ms = 250;
    s.status = statuses[i % 6];
    s.message = s.status == client::Status::ok ? "" : "why, \"exactly\"";
    s.server_id = s.status == client::Status::lost ? "" : (i % 2 ? "host-a" : "host-b");
    s.telemetry.cells = rng.below(10'000);
    s.telemetry.expansions = rng.below(10'000);
    s.telemetry.local_searches = rng.below(100);
    s.telemetry.time_us = rng.below(5'000);
    s.telemetry.cost = 1234.5;
    s.telemetry.length = 123.45;
    s.telemetry.weight = 3;
    s.telemetry.rstar.k = 12;
    s.telemetry.rstar.delta = 40;
    s.telemetry.rstar.radius_cells = 4;
    s.telemetry.rstar.m = 8;
    s.telemetry.seed = 9;
    s.scheduled_us = static_cast<std::int64_t>(i) * 8000;
    s.sent_us = s.scheduled_us + rng.below(300);
    s.queue_wait_us = rng.below(2000);
    s.finished_us = s.sent_us + s.telemetry.time_us + s.queue_wait_us + rng.below(900);
    s.path_valid = s.status == client::Status::ok;
    out.push_back(s);
  }
  return out;
}

class LoadRecords : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rstar-load-records-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    file_ = (dir_ / "run.pb").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const std::vector<LoadSample>& s) {
    LoadRecordWriter writer(file_, settings(), "9.9.9", "a test");
    for (const LoadSample& x : s)
      writer.write(x);
  }

  fs::path dir_;
  std::string file_;
};

TEST_F(LoadRecords, EveryFieldRoundTrips) {
  const std::vector<LoadSample> written = samples(30);
  write(written);
  const cli::LoadRecords read = read_load_records(file_);
  EXPECT_EQ(read.problem, "");
  EXPECT_EQ(read.description, "a test");
  EXPECT_EQ(read.tool_version, "9.9.9");
  const LoadSettings s = settings();
  EXPECT_EQ(read.settings.mode, s.mode);
  EXPECT_EQ(read.settings.rate, s.rate);
  EXPECT_EQ(read.settings.duration_s, s.duration_s);
  EXPECT_EQ(read.settings.requests, s.requests);
  EXPECT_EQ(read.settings.warmup_s, s.warmup_s);
  EXPECT_EQ(read.settings.reply_wait_ms, s.reply_wait_ms);
  EXPECT_EQ(read.settings.workload, s.workload);
  EXPECT_EQ(read.settings.map_ref, s.map_ref);
  EXPECT_EQ(read.settings.planner, s.planner);
  ASSERT_EQ(read.samples.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    SCOPED_TRACE(i);
    const LoadSample& a = written[i];
    const LoadSample& b = read.samples[i];
    EXPECT_EQ(b.sequence, a.sequence);
    EXPECT_EQ(b.problem, a.problem);
    EXPECT_EQ(b.map_id, a.map_id);
    EXPECT_EQ(b.query.start, a.query.start);
    EXPECT_EQ(b.query.goal, a.query.goal);
    EXPECT_EQ(b.query.algorithm, a.query.algorithm);
    EXPECT_EQ(b.query.variant, a.query.variant);
    EXPECT_EQ(b.query.seed, a.query.seed);
    EXPECT_EQ(b.query.rstar.k, a.query.rstar.k);
    EXPECT_EQ(b.query.rstar.delta, a.query.rstar.delta);
    EXPECT_EQ(b.query.costs, a.query.costs);
    EXPECT_EQ(b.planning_timeout_ms, a.planning_timeout_ms);
    EXPECT_EQ(b.status, a.status);
    EXPECT_EQ(b.message, a.message);
    EXPECT_EQ(b.server_id, a.server_id);
    EXPECT_EQ(b.telemetry.cells, a.telemetry.cells);
    EXPECT_EQ(b.telemetry.expansions, a.telemetry.expansions);
    EXPECT_EQ(b.telemetry.local_searches, a.telemetry.local_searches);
    EXPECT_EQ(b.telemetry.time_us, a.telemetry.time_us);
    EXPECT_EQ(b.telemetry.cost, a.telemetry.cost);
    EXPECT_EQ(b.telemetry.length, a.telemetry.length);
    EXPECT_EQ(b.telemetry.rstar.delta, a.telemetry.rstar.delta);
    EXPECT_EQ(b.telemetry.rstar.radius_cells, a.telemetry.rstar.radius_cells);
    EXPECT_EQ(b.scheduled_us, a.scheduled_us);
    EXPECT_EQ(b.sent_us, a.sent_us);
    EXPECT_EQ(b.finished_us, a.finished_us);
    EXPECT_EQ(b.queue_wait_us, a.queue_wait_us);
    EXPECT_EQ(b.path_valid, a.path_valid);
  }
}

TEST_F(LoadRecords, ReportPrintsTheSummaryOfTheSamples) {
  const std::vector<LoadSample> written = samples(60);
  write(written);
  LoadSummary summary;
  for (const LoadSample& s : written)
    summary.add(s);
  std::ostringstream text;
  write_summary_text(text, settings(), summary);
  std::ostringstream js;
  write_summary_json(js, settings(), summary);

  const CliRun t = run({"report", file_});
  EXPECT_EQ(t.out, text.str());
  // 10 of the 60 are lost: the exit code and the banner say so.
  EXPECT_EQ(t.code, kExitUnavailable);
  EXPECT_NE(t.out.find("10 of 60 requests LOST"), std::string::npos) << t.out;
  EXPECT_NE(t.err.find("10 requests lost"), std::string::npos) << t.err;
  const CliRun j = run({"report", file_, "--format", "json"});
  EXPECT_EQ(j.out, js.str());
  const json parsed = json::parse(j.out);
  EXPECT_EQ(parsed["requests"], 60);
  EXPECT_EQ(parsed["lost"], 10);
  EXPECT_EQ(parsed["replies"], 50);
  EXPECT_EQ(parsed["statuses"]["ok"], 30);
  EXPECT_EQ(parsed["statuses"]["busy"], 10);
  EXPECT_EQ(parsed["servers"]["host-a"].get<int>() + parsed["servers"]["host-b"].get<int>(), 50);
}

TEST_F(LoadRecords, CsvAndJsonLinesExportEveryRecord) {
  const std::vector<LoadSample> written = samples(12);
  write(written);
  const CliRun csv = run({"report", file_, "-f", "csv"});
  ASSERT_EQ(csv.code, kExitOk) << csv.err;
  std::istringstream lines(csv.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(
      header.rfind("sequence,problem,map_id,start_x,start_y,goal_x,goal_y,algorithm,status,", 0),
      0u)
      << header;
  std::vector<std::string> rows;
  for (std::string row; std::getline(lines, row);)
    rows.push_back(row);
  ASSERT_EQ(rows.size(), written.size());
  EXPECT_EQ(rows[0].rfind("0,0,rect/1,0,0,100,50,rstar,ok,host-b,0,", 0), 0u) << rows[0];
  // The message with a comma and quotes is one quoted CSV field.
  EXPECT_NE(rows[3].find(",\"why, \"\"exactly\"\"\""), std::string::npos) << rows[3];

  const CliRun jl = run({"report", file_, "-f", "jsonl"});
  ASSERT_EQ(jl.code, kExitOk) << jl.err;
  std::istringstream jlines(jl.out);
  std::size_t i = 0;
  for (std::string line; std::getline(jlines, line); ++i) {
    const json j = json::parse(line);
    ASSERT_LT(i, written.size());
    EXPECT_EQ(j["sequence"], written[i].sequence);
    EXPECT_EQ(j["status"], std::string(client::to_string(written[i].status)));
    EXPECT_EQ(j["end_to_end_us"], written[i].end_to_end_us());
    EXPECT_EQ(j["planning_us"], written[i].telemetry.time_us);
    EXPECT_EQ(j["queue_wait_us"], written[i].queue_wait_us);
    EXPECT_EQ(j["message"], written[i].message);
  }
  EXPECT_EQ(i, written.size());
}

TEST_F(LoadRecords, ATruncatedFileIsReadUpToTheDamage) {
  const std::vector<LoadSample> written = samples(20);
  write(written);
  const auto size = fs::file_size(file_);
  fs::resize_file(file_, size - 7);  // into the last record

  const cli::LoadRecords read = read_load_records(file_);
  EXPECT_EQ(read.samples.size(), 19u);
  EXPECT_NE(read.problem.find("truncated after 19 records"), std::string::npos) << read.problem;

  const CliRun r = run({"report", file_, "-f", "json"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_EQ(json::parse(r.out)["requests"], 19);
  EXPECT_NE(r.err.find("truncated after 19 records"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("covers the 19 whole records"), std::string::npos) << r.err;
}

TEST_F(LoadRecords, OtherFilesAreRefusedClearly) {
  {
    std::ofstream f(file_, std::ios::binary);
    f << "not a records file at all";
  }
  const CliRun garbage = run({"report", file_});
  EXPECT_EQ(garbage.code, kExitUsage);
  EXPECT_NE(garbage.err.find("records file"), std::string::npos) << garbage.err;

  // An experiment's records file is a records file, but not a load run's.
  (void)records::RecordWriter::create(file_, records::make_header("experiment", "9.9.9", ""));
  const CliRun experiment = run({"report", file_});
  EXPECT_EQ(experiment.code, kExitUsage);
  EXPECT_NE(experiment.err.find("holds 'experiment' records, not a load run's"), std::string::npos)
      << experiment.err;
}

}  // namespace
}  // namespace rstar::cli
