// `rstar-client experiment` end to end: --quick writes every output (gnuplot must be installed: CI
// has it, so a missing gnuplot fails here), and an experiment cut short — by a stop request, by
// a torn last record, or by SIGKILL of the real executable — resumes without re-running finished
// runs and ends with the same report as an uninterrupted run (times masked with --mask-times,
// since they are the only figures that differ from one run to the next).

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "cli/experiment_command.hpp"
#include "cli/run_cli.hpp"
#include "cli_run.hpp"
#include "experiment/experiment_plots.hpp"
#include "experiment/experiment_report.hpp"
#include "experiment_test_util.hpp"
#include "rstar/records/records.hpp"
#include "test_support.hpp"

extern char** environ;

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

/// The CSV without its time columns (time_us, cpu_us): what must not change between two runs of
/// the same design.
std::string csv_without_times(const std::string& csv) {
  const std::vector<std::string> lines = lines_of(csv);
  if (lines.empty()) return {};
  std::vector<std::string> header;
  {
    std::istringstream h(lines[0]);
    for (std::string f; std::getline(h, f, ',');)
      header.push_back(f);
  }
  std::string out;
  for (const std::string& line : lines) {
    // Fields before the quoted message hold no commas.
    std::istringstream in(line);
    std::size_t i = 0;
    for (std::string f; std::getline(in, f, ',') && i < header.size(); ++i) {
      if (header[i] == "time_us" || header[i] == "cpu_us") continue;
      out += f + ",";
    }
    out += "\n";
  }
  return out;
}

using test::CliRun;
using test::run;
using test::scratch;
using test::street_maps;

/// Runs the command in-process with hooks (run_cli has none).
CliRun run_with_hooks(const ExperimentCommand& command, const ExperimentHooks& hooks) {
  std::ostringstream out;
  std::ostringstream err;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(err);
  spdlog::logger log("test", sink);
  Context context{out, err, log};
  CliRun r;
  try {
    r.code = run_experiment(command, context, hooks);
  } catch (const InputError& e) {
    r.code = kExitUsage;
    err << "error: " << e.what() << '\n';
  }
  r.out = out.str();
  r.err = err.str();
  return r;
}

void expect_nonempty_file(const fs::path& file) {
  std::error_code ec;
  ASSERT_TRUE(fs::is_regular_file(file, ec)) << file << " is missing";
  EXPECT_GT(fs::file_size(file, ec), 0u) << file;
}

std::size_t record_count(const fs::path& file) {
  return records::read_records(file).records.size();
}

TEST(ExperimentCommand, QuickRunsEndToEndAndWritesEveryOutput) {
  const std::string maps = street_maps();
  if (maps.empty()) GTEST_SKIP() << "RSTAR_MAPS_DIR is not set or missing: the city grids need it";
  const fs::path dir = scratch("quick");
  const CliRun r = run({"experiment", "--out", dir.string(), "--quick", "--maps", maps, "-q"});
  // Exit 3 with "gnuplot is not on PATH" means the machine lacks gnuplot-nox, which CI installs.
  ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  EXPECT_NE(r.out.find("240 runs (0 from records, 240 run now"), std::string::npos) << r.out;

  // Records: a header and one record per run, readable.
  const records::ReadResult rec = records::read_records(dir / "records.pb");
  EXPECT_TRUE(rec.complete) << rec.problem;
  EXPECT_EQ(rec.header.kind(), "experiment");
  EXPECT_EQ(rec.records.size(), 240u);
  std::size_t ok = 0;
  for (const records::RunRecord& record : rec.records) {
    if (record.status() == "ok") {
      ++ok;
      EXPECT_TRUE(record.experiment().path_valid()) << record.experiment().key();
      EXPECT_GT(record.telemetry().length(), 0) << record.experiment().key();
    }
    EXPECT_EQ(record.request().costs(), "10,14");
  }
  EXPECT_GT(ok, 200u);

  // CSV: a header and 240 rows.
  const std::vector<std::string> csv = lines_of(slurp(dir / "runs.csv"));
  ASSERT_EQ(csv.size(), 241u);
  EXPECT_EQ(csv[0].rfind("plan_index,key,series,value,grid_type", 0), 0u);

  // Report: every section, both variants, the paper's figures beside ours.
  const std::string report = slurp(dir / "report.md");
  for (const char* section :
       {"## Design", "## How it was measured", "## R* as published and R* tail-safe, side by side",
        "## The paper's findings and ours", "## The paper's choices and the best values here",
        "## Preliminary: the weight w", "## Series 1", "## Series 2", "## Series 3", "## Paths",
        "## Reading the comparison", "≈ 5×", "30–35 %", "`tail_safe`", "`paper`", "| A* |",
        "worker CPU"}) {
    EXPECT_NE(report.find(section), std::string::npos) << section;
  }

  // Plots: PNG and SVG for each figure, non-empty, of the right kind.
  const ExperimentPlan plan = expand_plan(design_of([] {
    ExperimentCommand c;
    c.quick = true;
    return c;
  }()));
  const std::vector<std::string> names = plot_names(plan);
  EXPECT_EQ(names.size(), 15u);  // 5 series x (2 variants + side by side)
  for (const std::string& name : names) {
    const fs::path png = dir / "plots" / (name + ".png");
    const fs::path svg = dir / "plots" / (name + ".svg");
    expect_nonempty_file(png);
    expect_nonempty_file(svg);
    EXPECT_EQ(slurp(png).substr(0, 8), "\x89PNG\r\n\x1a\n") << png;
    EXPECT_NE(slurp(svg).find("<svg"), std::string::npos) << svg;
    EXPECT_NE(report.find("plots/" + name + ".png"), std::string::npos) << name;
  }
  for (const char* type : {"rect", "tetris", "city"}) {
    const fs::path png = dir / "paths" / (std::string(type) + ".png");
    expect_nonempty_file(png);
    EXPECT_EQ(slurp(png).substr(0, 8), "\x89PNG\r\n\x1a\n") << png;
  }
  fs::remove_all(dir);
}

TEST(ExperimentCommand, TheDistSeriesReportsTheBindingsByQueryDistance) {
  const fs::path dir = scratch("dist");
  const CliRun r = run({"experiment", "--out", dir.string(), "--series", "dist", "--types", "rect",
                        "--grids", "1", "--variants", "tail_safe", "-q"});
  ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  const std::string report = slurp(dir / "report.md");
  EXPECT_NE(report.find("## Beyond the paper: the bindings at query distances"), std::string::npos);
  EXPECT_NE(report.find("| 10000 | 1001 | 1000, 50, 200 |"), std::string::npos) << report;
  EXPECT_NE(report.find("| 500 | 51 | 50, 10, 10 |"), std::string::npos) << report;
  EXPECT_EQ(report.find("## Series 1"), std::string::npos);
  expect_nonempty_file(dir / "plots" / "dist_tail_safe.png");
  expect_nonempty_file(dir / "plots" / "dist_tail_safe.svg");
  // 2 references on the main grid, then A* and R* on each of the 7 distance grids.
  EXPECT_EQ(record_count(dir / "records.pb"), 2u + 7 * 2);
  fs::remove_all(dir);
}

TEST(ExperimentCommand, RefusesToOverwriteAndToResumeAnotherDesign) {
  const fs::path dir = scratch("refuse");
  const std::vector<std::string> base = {
      "experiment", "--out", dir.string(), "--quick", "--types", "rect", "--series", "m", "-q"};
  ASSERT_EQ(run(base).code, kExitOk);
  CliRun again = run(base);
  EXPECT_EQ(again.code, kExitUsage);
  EXPECT_NE(again.err.find("add --resume"), std::string::npos) << again.err;

  std::vector<std::string> other = base;
  other.insert(other.end(), {"--seeds", "2", "--resume"});
  again = run(other);
  EXPECT_EQ(again.code, kExitUsage);
  EXPECT_NE(again.err.find("written for another design"), std::string::npos) << again.err;

  // Resuming a finished experiment runs nothing and rewrites the same outputs.
  std::vector<std::string> resume = base;
  resume.push_back("--resume");
  again = run(resume);
  EXPECT_EQ(again.code, kExitOk) << again.err;
  EXPECT_NE(again.out.find("(18 from records, 0 run now"), std::string::npos) << again.out;

  fs::remove_all(dir);
}

TEST(ExperimentCommand, AMissingGnuplotIsReportedWithHowToInstallIt) {
  const fs::path dir = scratch("gnuplot");
  std::ofstream(dir / "plots.gp") << "print 1\n";
  const char* path = std::getenv("PATH");
  const std::string saved = path == nullptr ? "" : path;
  ASSERT_EQ(setenv("PATH", "/nonexistent", 1), 0);
  const std::string problem = run_gnuplot(dir / "plots.gp", dir / "gnuplot.log");
  setenv("PATH", saved.c_str(), 1);
  EXPECT_NE(problem.find("gnuplot is not on PATH"), std::string::npos) << problem;
  EXPECT_NE(problem.find("gnuplot-nox"), std::string::npos) << problem;
  fs::remove_all(dir);
}

// ---- Resume -------------------------------------------------------------------------------------

/// A design with enough runs to interrupt and no slow ones: one rect grid, every series, R*
/// tail_safe only (the paper variant's tail would make these tests slow, and resuming does not
/// depend on the variant), 40 seeds: 2 references + 39 R* configurations x 40 seeds.
ExperimentCommand resume_design(const fs::path& out) {
  ExperimentCommand c;
  c.out = out.string();
  c.quick = true;
  c.types = {"rect"};
  c.variants = {"tail_safe"};
  c.seeds = 40;
  c.quiet = true;
  c.mask_times = true;
  return c;
}
constexpr std::size_t kResumeRuns = 2 + 39 * 40;

std::vector<std::string> resume_args(const fs::path& out) {
  return {"experiment", "--out",     out.string(), "--quick", "--types",      "rect",
          "--variants", "tail_safe", "--seeds",    "40",      "--mask-times", "-q"};
}

class ExperimentResume : public ::testing::Test {
 protected:
  /// One uninterrupted run of the design, shared by the tests of this suite.
  static void SetUpTestSuite() {
    reference_ = new fs::path(scratch("resume_reference"));
    const CliRun r = run(resume_args(*reference_));
    ASSERT_EQ(r.code, kExitOk) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*reference_);
    delete reference_;
  }

  /// The resumed experiment in `dir` ended with the reference's outputs.
  static void expect_same_as_reference(const fs::path& dir) {
    const records::ReadResult rec = records::read_records(dir / "records.pb");
    EXPECT_TRUE(rec.complete) << rec.problem;
    EXPECT_EQ(rec.records.size(), kResumeRuns);
    std::set<std::string> keys;
    for (const records::RunRecord& r : rec.records)
      EXPECT_TRUE(keys.insert(r.experiment().key()).second) << "twice: " << r.experiment().key();
    EXPECT_EQ(slurp(dir / "report.md"), slurp(*reference_ / "report.md"));
    EXPECT_EQ(csv_without_times(slurp(dir / "runs.csv")),
              csv_without_times(slurp(*reference_ / "runs.csv")));
  }

  static fs::path* reference_;
};
fs::path* ExperimentResume::reference_ = nullptr;

TEST_F(ExperimentResume, TheMaskedReportIsDeterministic) {
  // The premise of the comparisons below: two uninterrupted runs give byte-identical reports.
  const fs::path dir = scratch("resume_twice");
  ASSERT_EQ(run(resume_args(dir)).code, kExitOk);
  expect_same_as_reference(dir);
  // And the report without --mask-times differs only in time figures: same sections.
  fs::remove_all(dir);
}

TEST_F(ExperimentResume, AfterATornLastRecordOnlyTheMissingRunsRunAgain) {
  const fs::path dir = scratch("resume_torn");
  fs::copy_file(*reference_ / "records.pb", dir / "records.pb");
  // Cut inside a record about 40 % into the file.
  const records::ReadResult whole = records::read_records(dir / "records.pb");
  const std::uintmax_t size = fs::file_size(dir / "records.pb");
  fs::resize_file(dir / "records.pb", size * 2 / 5);
  const records::ReadResult torn = records::read_records(dir / "records.pb");
  ASSERT_FALSE(torn.complete) << "the cut fell on a record boundary; move it";
  const std::size_t kept = torn.records.size();
  ASSERT_GT(kept, 0u);
  ASSERT_LT(kept, kResumeRuns);

  ExperimentCommand c = resume_design(dir);
  c.resume = true;
  std::atomic<std::size_t> planned{0};
  std::mutex mu;
  std::set<std::string> rerun;
  ExperimentHooks hooks;
  hooks.before_run = [&](const PlannedRun& run) {
    ++planned;
    const std::lock_guard lock(mu);
    rerun.insert(run.key());
  };
  const CliRun r = run_with_hooks(c, hooks);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(planned.load(), kResumeRuns - kept);
  for (const records::RunRecord& done : torn.records)
    EXPECT_EQ(rerun.count(done.experiment().key()), 0u) << "re-ran " << done.experiment().key();
  EXPECT_NE(r.err.find("truncated after " + std::to_string(kept) + " records"), std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("(" + std::to_string(kept) + " from records, " +
                       std::to_string(kResumeRuns - kept) + " run now"),
            std::string::npos)
      << r.out;
  (void)whole;
  expect_same_as_reference(dir);
  fs::remove_all(dir);
}

TEST_F(ExperimentResume, AfterAStopTheRestRunsAndTheReportIsTheSame) {
  const fs::path dir = scratch("resume_stop");
  std::stop_source stop;
  std::atomic<std::size_t> planned{0};
  ExperimentHooks first;
  first.stop = stop.get_token();
  first.before_run = [&](const PlannedRun&) {
    if (++planned == 100) stop.request_stop();
  };
  CliRun r = run_with_hooks(resume_design(dir), first);
  ASSERT_EQ(r.code, kExitNotOk) << r.err << r.out;
  EXPECT_NE(r.out.find("continue with --resume"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "report.md"));
  const std::size_t kept = record_count(dir / "records.pb");
  EXPECT_GE(kept, 100u);
  EXPECT_LT(kept, kResumeRuns);

  ExperimentCommand c = resume_design(dir);
  c.resume = true;
  std::atomic<std::size_t> second{0};
  ExperimentHooks hooks;
  hooks.before_run = [&](const PlannedRun&) { ++second; };
  r = run_with_hooks(c, hooks);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(second.load(), kResumeRuns - kept);
  expect_same_as_reference(dir);
  fs::remove_all(dir);
}

TEST_F(ExperimentResume, AfterSigkillOfTheExecutableTheRestRunsAndTheReportIsTheSame) {
  const fs::path dir = scratch("resume_kill");
  std::vector<std::string> args = resume_args(dir);
  args.insert(args.begin(), RSTAR_CLIENT_EXE);
  args.insert(args.end(), {"--jobs", "1"});
  std::vector<char*> argv;
  for (std::string& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, RSTAR_CLIENT_EXE, nullptr, nullptr, argv.data(), environ), 0);

  // Kill it once some records are on disk (bounded wait).
  const fs::path records_file = dir / "records.pb";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::error_code ec;
  bool exited = false;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(records_file, ec) && fs::file_size(records_file, ec) > 3000) break;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_FALSE(exited) << "rstar-client finished before it could be killed (status " << status
                       << ")";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    GTEST_FAIL() << "rstar-client finished before SIGKILL arrived; the design is too small";
  }
  EXPECT_TRUE(WIFSIGNALED(status));
  const records::ReadResult killed = records::read_records(records_file);
  const std::size_t kept = killed.records.size();
  ASSERT_LT(kept, kResumeRuns);

  ExperimentCommand c = resume_design(dir);
  c.resume = true;
  std::atomic<std::size_t> planned{0};
  ExperimentHooks hooks;
  hooks.before_run = [&](const PlannedRun&) { ++planned; };
  const CliRun r = run_with_hooks(c, hooks);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(planned.load(), kResumeRuns - kept);
  expect_same_as_reference(dir);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rstar::cli
