// rstar-client's commands run in-process through run_cli, on small hand-made maps with exact
// expected answers, plus the real Moving AI maps when they are present.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"
#include "cli_run.hpp"
#include "common/context.hpp"
#include "common/input.hpp"
#include "common/picture.hpp"
#include "common/planner_options.hpp"
#include "common/report.hpp"
#include "common/robot_options.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/testbed.hpp"
#include "test_support.hpp"

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::CliRun;
using test::run;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

// A 7×3 corridor: the middle row is free.
constexpr const char* kCorridorMap =
    "type octile\nheight 3\nwidth 7\nmap\n"
    "@@@@@@@\n"
    ".......\n"
    "@@@@@@@\n";

// 8×6 with a wall that forces a detour.
constexpr const char* kRoomMap =
    "type octile\nheight 6\nwidth 8\nmap\n"
    "........\n"
    "...@....\n"
    "...@..@.\n"
    "...@..@.\n"
    "...@@@@.\n"
    "........\n";

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("rstar_cli_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path file = dir_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file.string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// ---- Options → Query ------------------------------------------------------------------------

TEST(PlannerOptions, ParseCellAcceptsWholeNumbersAndRejectsTheRest) {
  EXPECT_EQ(parse_cell("3,4"), (core::Cell{3, 4}));
  EXPECT_EQ(parse_cell(" 10 , 0 "), (core::Cell{10, 0}));
  EXPECT_EQ(parse_cell("-1,2"), (core::Cell{-1, 2}));
  for (const char* bad : {"", "3", "3,", ",4", "a,4", "3,4,5", "3.5,4", "3;4"}) {
    EXPECT_THROW(parse_cell(bad), std::invalid_argument) << bad;
  }
}

TEST(PlannerOptions, MakeQueryMapsEveryOption) {
  PlannerOptions o;
  o.algorithm = "wastar";
  o.variant = "paper";
  o.k = 7;
  o.delta = 12.5;
  o.m = 99;
  o.weight = 2;
  o.seed = 42;
  o.costs = "octile";
  o.corner_cutting = true;
  const core::Query q = make_query(o, {1, 2}, {3, 4});
  EXPECT_EQ(q.start, (core::Cell{1, 2}));
  EXPECT_EQ(q.goal, (core::Cell{3, 4}));
  EXPECT_EQ(q.algorithm, core::Algorithm::wastar);
  EXPECT_EQ(q.variant, core::RStarVariant::paper);
  EXPECT_EQ(q.rstar.k, 7);
  EXPECT_EQ(q.rstar.delta, 12.5);
  EXPECT_EQ(q.rstar.m, 99);
  EXPECT_EQ(q.weight, 2);
  EXPECT_EQ(q.seed, 42u);
  EXPECT_EQ(q.costs, core::CostModel::octile());
  EXPECT_EQ(q.diagonal, core::DiagonalRule::corner_cutting);
  EXPECT_FALSE(q.record_states);

  const core::Query defaults = make_query(PlannerOptions{}, {}, {});
  EXPECT_EQ(defaults.algorithm, core::Algorithm::rstar);
  EXPECT_EQ(defaults.variant, core::RStarVariant::tail_safe);
  EXPECT_EQ(defaults.costs, core::CostModel::paper());
  EXPECT_EQ(defaults.diagonal, core::DiagonalRule::no_corner_cutting);
}

TEST(PlannerOptions, MakeBudgetSetsOnlyWhatIsAsked) {
  PlannerOptions o;
  const core::Budget unlimited = make_budget(o);
  EXPECT_EQ(unlimited.deadline, std::chrono::steady_clock::time_point::max());
  EXPECT_EQ(unlimited.max_expansions, UINT64_MAX);
  o.timeout_ms = 250;
  o.max_expansions = 1000;
  const auto before = std::chrono::steady_clock::now();
  const core::Budget limited = make_budget(o);
  EXPECT_GE(limited.deadline, before + std::chrono::milliseconds(250));
  EXPECT_EQ(limited.max_expansions, 1000u);
}

TEST(Report, FormatNumberRoundTrips) {
  EXPECT_EQ(format_number(6), "6");
  EXPECT_EQ(format_number(0.5), "0.5");
  EXPECT_EQ(std::stod(format_number(std::sqrt(2.0))), std::sqrt(2.0));
}

// ---- plan -------------------------------------------------------------------------------------

TEST_F(CliTest, PlanTextSummarisesAnOkPlan) {
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun r = run(
      {"plan", "--local", "--map", map, "--start", "0,1", "--goal", "6,1", "--algorithm", "astar"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_NE(r.out.find("status            ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("length            6.0000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cost              60"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("7 cells, valid"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expansions"), std::string::npos);
  EXPECT_NE(r.out.find("time"), std::string::npos);
  EXPECT_NE(r.out.find("algorithm         astar, weight 1"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(CliTest, PlanJsonHasEveryFieldAndTheExactPath) {
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun r = run({"plan", "--local", "--map", map, "--start", "0,1", "--goal", "6,1", "-a",
                        "astar", "--format", "json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_TRUE(j.at("message").is_string());
  for (const char* field : {"length", "cost", "cells", "expansions", "time_us", "local_searches",
                            "avoid_labels", "local_expansions", "local_peak_cells"}) {
    EXPECT_TRUE(j.at(field).is_number()) << field;
  }
  EXPECT_DOUBLE_EQ(j.at("length").get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(j.at("cost").get<double>(), 60.0);
  EXPECT_EQ(j.at("valid"), true);
  const json& p = j.at("parameters");
  for (const char* field : {"algorithm", "variant", "weight", "K", "delta", "m", "radius_cells",
                            "seed", "costs", "diagonal"}) {
    EXPECT_TRUE(p.contains(field)) << field;
  }
  EXPECT_EQ(p.at("algorithm"), "astar");
  EXPECT_EQ(p.at("costs"), "10,14");
  EXPECT_EQ(p.at("diagonal"), "no_corner_cutting");
  EXPECT_DOUBLE_EQ(p.at("weight").get<double>(), 1.0);
  EXPECT_EQ(j.at("start"), json::array({0, 1}));
  EXPECT_EQ(j.at("goal"), json::array({6, 1}));
  json expected = json::array();
  for (int x = 0; x <= 6; ++x)
    expected.push_back({x, 1});
  EXPECT_EQ(j.at("path"), expected);
}

TEST_F(CliTest, PlanRStarReportsTheResolvedParameters) {
  const std::string map = write("room.map", kRoomMap);
  const CliRun r = run({"plan", "--local", "--map", map, "--start", "0,0", "--goal", "5,3",
                        "--costs", "octile", "--seed", "5", "-f", "json"});
  ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("valid"), true);
  const json& p = j.at("parameters");
  EXPECT_EQ(p.at("algorithm"), "rstar");
  EXPECT_EQ(p.at("variant"), "tail_safe");
  EXPECT_EQ(p.at("costs"), "octile");
  EXPECT_EQ(p.at("seed"), 5);
  EXPECT_GE(p.at("K").get<int>(), 1);
  EXPECT_GE(p.at("radius_cells").get<int>(), 1);
  // With octile costs delta is in cells: at least one cell.
  EXPECT_GE(p.at("delta").get<double>(), 1.0);
  EXPECT_GE(p.at("weight").get<double>(), 1.0);
  EXPECT_EQ(j.at("path").front(), json::array({0, 0}));
  EXPECT_EQ(j.at("path").back(), json::array({5, 3}));
}

TEST_F(CliTest, PlanWithABlockedStartExitsOneWithStartInvalid) {
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun text = run({"plan", "--local", "--map", map, "--start", "0,0", "--goal", "6,1"});
  EXPECT_EQ(text.code, kExitNotOk);
  EXPECT_NE(text.out.find("start_invalid"), std::string::npos) << text.out;
  const CliRun j =
      run({"plan", "--local", "--map", map, "--start", "0,0", "--goal", "6,1", "-f", "json"});
  EXPECT_EQ(j.code, kExitNotOk);
  const json parsed = json::parse(j.out);
  EXPECT_EQ(parsed.at("status"), "start_invalid");
  EXPECT_FALSE(parsed.at("message").get<std::string>().empty());
  EXPECT_TRUE(parsed.at("path").empty());
  EXPECT_TRUE(parsed.at("valid").is_null());
}

TEST_F(CliTest, PlanWithNoPathExitsOne) {
  const std::string map =
      write("split.map", "type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n..@..\n");
  const CliRun r = run({"plan", "--local", "--map", map, "--start", "0,0", "--goal", "4,2", "-a",
                        "astar", "-f", "json"});
  EXPECT_EQ(r.code, kExitNotOk);
  EXPECT_EQ(json::parse(r.out).at("status"), "no_path");
}

TEST_F(CliTest, BadCoordinateTextIsAUsageError) {
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun letters = run({"plan", "--local", "--map", map, "--start", "a,1", "--goal", "6,1"});
  EXPECT_EQ(letters.code, kExitUsage);
  EXPECT_NE(letters.err.find("--start"), std::string::npos) << letters.err;
  EXPECT_NE(letters.err.find("not a whole number"), std::string::npos) << letters.err;
  const CliRun no_comma = run({"plan", "--local", "--map", map, "--start", "0,1", "--goal", "6"});
  EXPECT_EQ(no_comma.code, kExitUsage);
  EXPECT_NE(no_comma.err.find("expected X,Y"), std::string::npos) << no_comma.err;
  EXPECT_TRUE(no_comma.out.empty());
}

TEST_F(CliTest, CoordinatesOutsideTheGridAreAUsageError) {
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun r = run({"plan", "--local", "--map", map, "--start", "0,1", "--goal", "7,1"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("--goal 7,1 is outside the 7x3 grid"), std::string::npos) << r.err;
  const CliRun negative =
      run({"plan", "--local", "--map", map, "--start", "-1,1", "--goal", "6,1"});
  EXPECT_EQ(negative.code, kExitUsage);
  EXPECT_NE(negative.err.find("outside"), std::string::npos) << negative.err;
}

TEST_F(CliTest, AMissingMapIsAUsageError) {
  const CliRun r =
      run({"plan", "--local", "--map", path("nope.map"), "--start", "0,1", "--goal", "6,1"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nope.map"), std::string::npos) << r.err;
}

TEST_F(CliTest, AMalformedMapIsAUsageErrorWithTheReaderMessage) {
  const std::string map = write("bad.map", "type octile\nheight 3\nwidth 7\nmap\n@@@\n");
  const CliRun r = run({"plan", "--local", "--map", map, "--start", "0,1", "--goal", "6,1"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("cannot read map"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.map"), std::string::npos) << r.err;
  // The reader's own explanation follows the prefix.
  std::string reader_message;
  try {
    (void)core::read_grid(map);
  } catch (const core::MapFormatError& e) {
    reader_message = e.what();
  }
  ASSERT_FALSE(reader_message.empty());
  EXPECT_NE(r.err.find(reader_message), std::string::npos) << r.err;
}

TEST_F(CliTest, WithoutLocalAndWithoutAServerTheCommandsExitUnavailable) {
  // Domain 218 of the client tests' range; no server runs there (tests/client_dds covers the DDS
  // path with one).
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun plan = run({"plan", "--map", map, "--start", "0,1", "--goal", "6,1", "--domain",
                           "218", "--server-wait-ms", "100"});
  EXPECT_EQ(plan.code, kExitUnavailable);
  EXPECT_NE(plan.err.find("no rstar server found within 100 ms on domain 218"), std::string::npos)
      << plan.err;
  EXPECT_TRUE(plan.out.empty());
  const CliRun scen = run({"scen", "--map", map, "--scen", write("c.scen", "version 1\n"),
                           "--domain", "218", "--server-wait-ms", "100"});
  EXPECT_EQ(scen.code, kExitUnavailable);
}

TEST_F(CliTest, BadOptionsAreUsageErrors) {
  const std::string map = write("corridor.map", kCorridorMap);
  const std::vector<std::string> base = {"plan",    "--local", "--map",  map,
                                         "--start", "0,1",     "--goal", "6,1"};
  const std::vector<std::vector<std::string>> bad = {{"--algorithm", "dijkstra"},
                                                     {"--variant", "fast"},
                                                     {"--weight", "0.5"},
                                                     {"--weight", "x"},
                                                     {"--costs", "10,30"},
                                                     {"--costs", "cheap"},
                                                     {"--K", "-1"},
                                                     {"--delta", "-2"},
                                                     {"--m", "-5"},
                                                     {"--timeout-ms", "-1"},
                                                     {"--format", "xml"},
                                                     {"--seed", "abc"},
                                                     {"--seed", "-1"},
                                                     {"--max-expansions", "-3"},
                                                     {"--no-such-option"}};
  for (const auto& extra : bad) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun r = run(args);
    EXPECT_EQ(r.code, kExitUsage) << extra.front() << " " << r.out;
    EXPECT_FALSE(r.err.empty()) << extra.front();
  }
  EXPECT_EQ(run({}).code, kExitUsage);
  EXPECT_EQ(run({"fly"}).code, kExitUsage);
  EXPECT_EQ(run({"plan", "--local", "--map", map}).code, kExitUsage);
}

TEST_F(CliTest, HelpDescribesEveryCommand) {
  const CliRun top = run({"--help"});
  EXPECT_EQ(top.code, kExitOk);
  for (const char* text : {"plan", "scen", "generate", "Exit codes", "--log-level"}) {
    EXPECT_NE(top.out.find(text), std::string::npos) << text;
  }
  const CliRun plan = run({"plan", "--help"});
  EXPECT_EQ(plan.code, kExitOk);
  for (const char* text : {"--local",
                           "--map",
                           "--start",
                           "--goal",
                           "--algorithm",
                           "--variant",
                           "--K",
                           "--delta",
                           "--m",
                           "--weight",
                           "--seed",
                           "--costs",
                           "--corner-cutting",
                           "--timeout-ms",
                           "--max-expansions",
                           "--format",
                           "--png",
                           "Examples:",
                           "rstar-client plan --local",
                           "=rstar",
                           "=tail_safe",
                           "=10,14"}) {
    EXPECT_NE(plan.out.find(text), std::string::npos) << text;
  }
  const CliRun scen = run({"scen", "--help"});
  EXPECT_EQ(scen.code, kExitOk);
  for (const char* text : {"--scen", "--limit", "csv", "Examples:"}) {
    EXPECT_NE(scen.out.find(text), std::string::npos) << text;
  }
  const CliRun generate = run({"generate", "--help"});
  EXPECT_EQ(generate.code, kExitOk);
  for (const char* text : {"--type", "--seed", "--out", "--maps", "Examples:"}) {
    EXPECT_NE(generate.out.find(text), std::string::npos) << text;
  }
}

TEST_F(CliTest, LogLevelIsAcceptedBeforeAndAfterTheCommand) {
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun before = run({"--log-level", "debug", "plan", "--local", "--map", map, "--start",
                             "0,1", "--goal", "6,1", "-a", "astar"});
  EXPECT_EQ(before.code, kExitOk) << before.err;
  EXPECT_NE(before.err.find("[debug]"), std::string::npos) << before.err;
  EXPECT_EQ(before.out.find("[debug]"), std::string::npos);
  const CliRun after = run(
      {"plan", "--local", "--map", map, "--start", "0,1", "--goal", "6,1", "--log-level", "off"});
  EXPECT_EQ(after.code, kExitOk) << after.err;
  EXPECT_EQ(run({"--log-level", "loud", "plan"}).code, kExitUsage);
}

// ---- png --------------------------------------------------------------------------------------

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i)
    v = (v << 8) | static_cast<unsigned char>(bytes.at(at + i));
  return v;
}

TEST_F(CliTest, PngIsAValidPictureScaledUpFromASmallGrid) {
  const std::string map = write("room.map", kRoomMap);
  const std::string png = path("room.png");
  const CliRun r = run({"plan", "--local", "--map", map, "--start", "0,0", "--goal", "5,3", "--png",
                        png, "-f", "json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  std::ifstream in(png, std::ios::binary);
  ASSERT_TRUE(in) << "no " << png;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  const std::uint32_t width = big_endian(bytes, 16);
  const std::uint32_t height = big_endian(bytes, 20);
  // 8×6 cells at ceil(500 / 8) = 63 pixels each, plus a margin that holds the markers.
  const PictureLayout layout = picture_layout(core::parse_movingai_map(kRoomMap));
  EXPECT_EQ(layout.scale, 63);
  EXPECT_GE(layout.margin, static_cast<std::int32_t>(layout.marker_radius));
  EXPECT_EQ(width, 8u * 63u + 2u * static_cast<std::uint32_t>(layout.margin));
  EXPECT_EQ(height, 6u * 63u + 2u * static_cast<std::uint32_t>(layout.margin));
  EXPECT_EQ(bytes[24], 8);  // bit depth
  EXPECT_EQ(bytes[25], 2);  // colour type RGB
  // R* with --png records Γ's states, and the JSON carries them.
  const json j = json::parse(r.out);
  ASSERT_TRUE(j.contains("states"));
  EXPECT_FALSE(j.at("states").empty());
}

TEST_F(CliTest, AnUnwritablePngIsAUsageError) {
  const std::string map = write("corridor.map", kCorridorMap);
  const CliRun r = run({"plan", "--local", "--map", map, "--start", "0,1", "--goal", "6,1", "--png",
                        path("no/such/dir/x.png")});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("cannot write PNG"), std::string::npos) << r.err;
}

TEST(Picture, DrawsPathAndMarkersOverTheGrid) {
  core::Grid grid(10, 10);
  grid.set_blocked({5, 0}, true);
  core::PlanResult result;
  result.status = core::Status::ok;
  for (int x = 0; x <= 4; ++x)
    result.path.push_back({x, 9});
  const Canvas picture = draw_plan(grid, {0, 9}, {4, 9}, result);
  const PictureLayout layout = picture_layout(grid);
  ASSERT_EQ(layout.scale, 50);
  ASSERT_EQ(picture.width(), 500 + 2 * layout.margin);
  const std::int32_t o = layout.margin;
  auto c = [&](std::int32_t x, std::int32_t y) { return picture.at(o + x, o + y); };
  const Rgb margin = picture.at(1, 1);
  EXPECT_LT(margin.r, 255);
  const Rgb free = c(5 * 50 + 25, 5 * 50 + 25);
  EXPECT_EQ(free.r, 255);
  const Rgb blocked = c(5 * 50 + 25, 25);
  EXPECT_LT(blocked.r, 100);
  const Rgb on_path = c(2 * 50 + 25, 9 * 50 + 25);
  EXPECT_GT(on_path.b, 200);
  EXPECT_LT(on_path.r, 100);
  const Rgb start = c(25, 9 * 50 + 25);
  EXPECT_GT(start.g, 150);
  EXPECT_LT(start.r, 50);
  const Rgb goal = c(4 * 50 + 25, 9 * 50 + 25);
  EXPECT_GT(goal.r, 200);
  EXPECT_LT(goal.g, 50);
}

// ---- scen -------------------------------------------------------------------------------------

constexpr std::string_view kCsvHeaderPrefix =
    "index,status,start_x,start_y,goal_x,goal_y,optimal,length,cost,cells,expansions,time_us";

struct ScenFixture {
  std::string map;
  std::string scen;
  std::vector<core::ScenarioProblem> problems;
};

class ScenTest : public CliTest {
 protected:
  // The room map with problems whose optimal lengths come from the test oracle (octile, no corner
  // cutting), written as a Moving AI scenario.
  ScenFixture fixture() {
    ScenFixture f;
    f.map = write("room.map", kRoomMap);
    const core::Grid grid = core::parse_movingai_map(kRoomMap);
    const std::vector<std::pair<core::Cell, core::Cell>> pairs = {
        {{0, 0}, {5, 3}}, {{0, 5}, {7, 0}}, {{4, 2}, {4, 2}}, {{7, 5}, {0, 0}}, {{2, 2}, {5, 1}}};
    for (const auto& [s, g] : pairs) {
      const auto cost = test::dijkstra_cost(grid, s, g, core::CostModel::octile(),
                                            core::DiagonalRule::no_corner_cutting);
      EXPECT_TRUE(cost.has_value());
      core::ScenarioProblem p;
      p.map = "room.map";
      p.map_width = 8;
      p.map_height = 6;
      p.start = s;
      p.goal = g;
      p.optimal_length = core::CostModel::octile().to_units(cost.value_or(0));
      f.problems.push_back(p);
    }
    f.scen = write("room.map.scen", core::format_movingai_scen(f.problems));
    return f;
  }
};

TEST_F(ScenTest, CsvHasTheHeaderAndOneOkRowPerProblemAtTheOptimalLength) {
  const ScenFixture f = fixture();
  const CliRun r = run(
      {"scen", "--local", "--map", f.map, "--scen", f.scen, "-a", "astar", "--costs", "octile"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), f.problems.size() + 1) << r.out;
  EXPECT_EQ(lines[0].substr(0, kCsvHeaderPrefix.size()), kCsvHeaderPrefix);
  const auto header = split_csv(lines[0]);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  for (std::size_t i = 0; i < f.problems.size(); ++i) {
    const auto row = split_csv(lines[i + 1]);
    ASSERT_EQ(row.size(), header.size()) << lines[i + 1];
    EXPECT_EQ(row[column("index")], std::to_string(i));
    EXPECT_EQ(row[column("status")], "ok");
    EXPECT_EQ(row[column("start_x")], std::to_string(f.problems[i].start.x));
    EXPECT_EQ(row[column("goal_y")], std::to_string(f.problems[i].goal.y));
    const double optimal = std::stod(row[column("optimal")]);
    EXPECT_NEAR(optimal, f.problems[i].optimal_length, 1e-9);
    EXPECT_NEAR(std::stod(row[column("length")]), optimal, 1e-4) << lines[i + 1];
    EXPECT_EQ(row[column("valid")], "1");
    if (optimal > 0) {
      EXPECT_NEAR(std::stod(row[column("ratio")]), 1.0, 1e-6);
    } else {
      EXPECT_EQ(row[column("ratio")], "");
    }
  }
  EXPECT_NE(r.err.find("scen: 5 problems, 5 ok"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mean length/optimal 1.0000"), std::string::npos) << r.err;
}

TEST_F(ScenTest, LimitRunsTheFirstProblemsOnly) {
  const ScenFixture f = fixture();
  const CliRun r = run({"scen", "--local", "--map", f.map, "--scen", f.scen, "--limit", "2"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[1].substr(0, 5), "0,ok,");
  EXPECT_EQ(lines[2].substr(0, 5), "1,ok,");
  EXPECT_NE(r.err.find("scen: 2 problems, 2 ok"), std::string::npos) << r.err;
}

TEST_F(ScenTest, ANegativeLimitIsAUsageError) {
  const ScenFixture f = fixture();
  const CliRun r = run({"scen", "--local", "--map", f.map, "--limit", "-1"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_TRUE(r.out.empty());
}

TEST_F(ScenTest, ScenDefaultsToTheMapNamePlusScen) {
  const ScenFixture f = fixture();
  const CliRun r = run({"scen", "--local", "--map", f.map, "-n", "1"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(lines_of(r.out).size(), 2u);
}

TEST_F(ScenTest, JsonIsAnArrayWithTheCsvFields) {
  const ScenFixture f = fixture();
  const CliRun r = run({"scen", "--local", "--map", f.map, "--scen", f.scen, "-a", "astar",
                        "--costs", "octile", "--format", "json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), f.problems.size());
  const auto header =
      split_csv(lines_of(run({"scen", "--local", "--map", f.map, "-n", "1"}).out)[0]);
  for (const json& row : j) {
    for (const std::string& field : header)
      EXPECT_TRUE(row.contains(field)) << field;
    EXPECT_EQ(row.at("status"), "ok");
    EXPECT_NEAR(row.at("length").get<double>(), row.at("optimal").get<double>(), 1e-4);
  }
  EXPECT_TRUE(j.at(2).at("ratio").is_null());  // start == goal: optimal 0
}

TEST_F(ScenTest, AScenarioForAnotherMapSizeIsAUsageError) {
  const ScenFixture f = fixture();
  std::vector<core::ScenarioProblem> problems = f.problems;
  problems[1].map_width = 512;
  const std::string scen = write("wrong.scen", core::format_movingai_scen(problems));
  const CliRun r = run({"scen", "--local", "--map", f.map, "--scen", scen});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("problem 1 is for a 512x6 map"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(ScenTest, AMalformedScenarioIsAUsageError) {
  const ScenFixture f = fixture();
  const std::string scen = write("bad.scen", "version 1\n0\troom.map\t8\n");
  const CliRun r = run({"scen", "--local", "--map", f.map, "--scen", scen});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("cannot read scenario"), std::string::npos) << r.err;
}

TEST_F(ScenTest, AnUnsolvableProblemMakesTheExitCodeOne) {
  const std::string map =
      write("split.map", "type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n..@..\n");
  core::ScenarioProblem p;
  p.map = "split.map";
  p.map_width = 5;
  p.map_height = 3;
  p.start = {0, 0};
  p.goal = {4, 2};
  p.optimal_length = 1;
  const std::string scen = write("split.map.scen", core::format_movingai_scen({p}));
  const CliRun r = run({"scen", "--local", "--map", map, "--scen", scen, "-a", "astar"});
  EXPECT_EQ(r.code, kExitNotOk);
  ASSERT_EQ(lines_of(r.out).size(), 2u);
  EXPECT_EQ(lines_of(r.out)[1].substr(0, 10), "0,no_path,");
}

TEST_F(ScenTest, RealMovingAiScenariosMatchTheirOptimalLengths) {
  const auto maps = test::maps_dir();
  if (!maps) GTEST_SKIP() << "RSTAR_MAPS_DIR is not set or missing: no Moving AI maps";
  const fs::path map = *maps / "movingai/street/Berlin_0_256.map";
  if (!fs::exists(map)) GTEST_SKIP() << map << " not found";
  const CliRun r = run({"scen", "--local", "--map", map.string(), "-a", "astar", "--costs",
                        "octile", "--limit", "60"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 61u);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto row = split_csv(lines[i]);
    ASSERT_EQ(row[1], "ok") << lines[i];
    EXPECT_NEAR(std::stod(row[7]), std::stod(row[6]), 1e-4) << lines[i];
  }
}

// ---- generate ---------------------------------------------------------------------------------

TEST_F(CliTest, GenerateWritesAMapAndAScenarioThatReadBack) {
  const std::string out = path("sub/rect_3.map");
  const CliRun r = run({"generate", "--type", "rect", "--seed", "3", "--out", out});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos);

  const core::Grid grid = core::read_movingai_map(out);
  EXPECT_EQ(grid.width(), 501);
  EXPECT_EQ(grid.height(), 501);
  const auto problems = core::read_movingai_scen(out + ".scen");
  ASSERT_EQ(problems.size(), 1u);
  const core::ScenarioProblem& p = problems[0];
  const core::TestbedTask task = core::generate_testbed(core::TestbedType::rect, 3);
  EXPECT_EQ(grid, task.grid);
  EXPECT_EQ(p.bucket, 0);
  EXPECT_EQ(p.map, "rect_3.map");
  EXPECT_EQ(p.map_width, 501);
  EXPECT_EQ(p.map_height, 501);
  EXPECT_EQ(p.start, task.start);
  EXPECT_EQ(p.goal, task.goal);
  const auto oracle = test::dijkstra_cost(grid, p.start, p.goal, core::CostModel::octile(),
                                          core::DiagonalRule::no_corner_cutting);
  ASSERT_TRUE(oracle.has_value());
  EXPECT_NEAR(p.optimal_length, core::CostModel::octile().to_units(*oracle), 1e-4);
}

TEST_F(CliTest, GenerateRejectsAnUnknownTypeAndAnUnreadableCityFolder) {
  EXPECT_EQ(run({"generate", "--type", "forest", "--out", path("x.map")}).code, kExitUsage);
  EXPECT_EQ(run({"generate", "--out", path("x.map")}).code, kExitUsage);
  EXPECT_EQ(run({"generate", "--type", "rect", "--seed", "-2", "--out", path("x.map")}).code,
            kExitUsage);
  const CliRun city = run({"generate", "--type", "city", "--seed", "1", "--out", path("c.map"),
                           "--maps", path("no_maps_here")});
  EXPECT_EQ(city.code, kExitUsage);
  EXPECT_NE(city.err.find("cannot generate a city testbed"), std::string::npos) << city.err;
  EXPECT_FALSE(fs::exists(path("c.map")));
}

// ---- Robot options -----------------------------------------------------------------------------

TEST(RobotOptions, PosesAndInflationParseAndReachTheLibrarysOptions) {
  EXPECT_EQ(parse_pose("1.5,-2"), (core::Pose2D{1.5, -2, 0}));
  EXPECT_EQ(parse_pose(" 0.25 , 3 , -1.5 "), (core::Pose2D{0.25, 3, -1.5}));
  EXPECT_THROW(parse_pose("1"), std::invalid_argument);
  EXPECT_THROW(parse_pose("1,2,3,4"), std::invalid_argument);
  EXPECT_THROW(parse_pose("1,y"), std::invalid_argument);
  EXPECT_THROW(parse_pose("1,inf"), std::invalid_argument);

  RobotCliOptions o;
  EXPECT_FALSE(o.any());
  o.start_pose = "1,2";
  o.goal_pose = "3,4,0.5";
  o.radius = 0.2;
  o.inflation = "0.5,3";
  o.costmap = true;
  o.tolerance = 0.25;
  o.smooth = true;
  const client::RobotOptions r = make_robot_options(o);
  EXPECT_TRUE(r.use_poses);
  EXPECT_EQ(r.start_pose, (core::Pose2D{1, 2, 0}));
  EXPECT_EQ(r.goal_pose, (core::Pose2D{3, 4, 0.5}));
  EXPECT_EQ(r.robot_radius, 0.2);
  EXPECT_EQ(r.inflation_radius, 0.5);
  EXPECT_EQ(r.cost_scaling_factor, 3);
  EXPECT_TRUE(r.costmap);
  EXPECT_EQ(r.goal_tolerance, 0.25);
  EXPECT_TRUE(r.smooth);

  o.inflation = "0.5";  // Nav2's default scaling when left out
  EXPECT_EQ(make_robot_options(o).cost_scaling_factor, 10);
  o.inflation = "0.5,0";
  EXPECT_EQ(make_robot_options(o).cost_scaling_factor, 0);
  o.goal_pose.clear();  // one pose alone
  EXPECT_THROW(make_robot_options(o), InputError);
}

TEST(RobotOptions, ARosMapTravelsWithItsRowsFlippedAndItsPlacement) {
  core::Grid grid(3, 2);
  grid.set_blocked({0, 0}, true);  // the image's top-left pixel
  core::RosMapMetadata m;
  m.resolution = 0.25;
  m.origin_x = -1;
  m.origin_y = 2;
  m.origin_yaw = 0.5;
  const client::OccupancyGrid wire = ros_grid_for_wire(grid, m);
  EXPECT_EQ(wire.width, 3);
  EXPECT_EQ(wire.height, 2);
  // OccupancyGrid row 0 is the image's bottom row: the blocked pixel is now in row 1.
  EXPECT_EQ(wire.data, (std::vector<std::int8_t>{0, 0, 0, 100, 0, 0}));
  EXPECT_FLOAT_EQ(wire.resolution, 0.25f);
  EXPECT_EQ(wire.origin_x, -1);
  EXPECT_EQ(wire.origin_y, 2);
  EXPECT_EQ(wire.origin_yaw, 0.5);
  EXPECT_EQ(flip_row({2, 0}, 2), (core::Cell{2, 1}));
  EXPECT_EQ(flip_row(flip_row({1, 1}, 2), 2), (core::Cell{1, 1}));
}

// A scale-mode map travels with its own levels (hand-worked: 2 × 2 pixels, thresholds 0.65 /
// 0.196; 0 → 100, 254 → 0, 90 → p 0.647059 → rint(99.35) = 99, 128 → p 0.498039 → 67) under
// occupied threshold 100, rows flipped; the tool's grid blocks the 100 alone. A trinary map
// travels as its grid, under the server's default threshold, as before.
TEST(RobotOptions, AScaleRosMapTravelsWithItsLevelsAndThreshold100) {
  const fs::path dir =
      fs::temp_directory_path() / ("rstar-cli-levels-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream pgm(dir / "lv.pgm", std::ios::binary);
    pgm << "P5\n2 2\n255\n" << '\x00' << '\xfe' << '\x5a' << '\x80';
  }
  for (const std::string mode : {"scale", "trinary"}) {
    SCOPED_TRACE(mode);
    const fs::path yaml = dir / (mode + ".yaml");
    std::ofstream(yaml) << "image: lv.pgm\nmode: " << mode
                        << "\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
                           "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    const core::Grid grid = load_grid(yaml);
    const std::optional<core::RosMapMetadata> m = ros_metadata(yaml.string());
    ASSERT_TRUE(m);
    const client::OccupancyGrid wire = ros_grid_for_wire(grid, *m);
    if (mode == "scale") {
      // Image rows (100, 0) and (99, 67); OccupancyGrid row 0 is the image's bottom row.
      EXPECT_EQ(wire.data, (std::vector<std::int8_t>{99, 67, 100, 0}));
      EXPECT_EQ(wire.occupied_threshold, 100);
      EXPECT_EQ(grid.blocked_count(), 1U);
    } else {
      // Trinary: 100, 0, -1, -1; unknown is blocked in the grid, so it travels as 100.
      EXPECT_EQ(wire.data, (std::vector<std::int8_t>{100, 100, 100, 0}));
      EXPECT_EQ(wire.occupied_threshold, 0);
      EXPECT_EQ(grid.blocked_count(), 3U);
    }
    EXPECT_TRUE(grid.is_blocked({0, 0}));
    EXPECT_TRUE(grid.is_free({1, 0}));
  }
  // The image read again must still fit the grid it was read into.
  const std::optional<core::RosMapMetadata> m = ros_metadata((dir / "scale.yaml").string());
  EXPECT_THROW((void)ros_grid_for_wire(core::Grid(3, 2), *m), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rstar::cli
