// rstar-client's DDS path end to end, in-process through run_cli against an in-process server:
// the same output as --local apart from times, status, and the exit codes of a missing server,
// a refused request and options the service cannot honour.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_cli.hpp"
#include "cli_run.hpp"
#include "client_dds_util.hpp"
#include "common/picture.hpp"
#include "png_pixels.hpp"
#include "rstar/core/map_io.hpp"
#include "rstar/core/testbed.hpp"

namespace rstar::cli {
namespace {

namespace fs = std::filesystem;
using client::test::server_options;
using client::test::start_server;
using client::test::unique_partition;
using nlohmann::json;

constexpr std::uint32_t kDomain = 200;  // test_cli_dds uses 200..215

using test::CliRun;
using test::run;

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

/// A testbed map and its scenario in a folder of their own.
class CliDds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rstar-cli-dds-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    core::TestbedOptions o;
    o.size = 101;
    task_ = core::generate_testbed(core::TestbedType::rect, 11, o);
    map_ = (dir_ / "bed.map").string();
    core::write_movingai_map(task_.grid, map_);
    std::vector<core::ScenarioProblem> problems;
    for (std::int32_t i = 0; i < 6; ++i) {
      core::ScenarioProblem p;
      p.map = "bed.map";
      p.map_width = p.map_height = 101;
      p.start = task_.start;
      p.goal = task_.goal;
      p.goal.y = (task_.goal.y + 7 * i) % 101;
      if (!task_.grid.is_free(p.goal)) p.goal = task_.goal;
      problems.push_back(p);
    }
    scen_ = (dir_ / "bed.map.scen").string();
    core::write_movingai_scen(problems, scen_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> service(std::uint32_t domain, const std::string& partition) const {
    return {"--domain", std::to_string(domain), "--partition", partition};
  }
  std::string cell(core::Cell c) const { return std::to_string(c.x) + "," + std::to_string(c.y); }

  fs::path dir_;
  core::TestbedTask task_;
  std::string map_;
  std::string scen_;
};

json without_times(json j) {
  if (j.is_array()) {
    for (auto& e : j)
      e = without_times(e);
  } else if (j.is_object()) {
    j.erase("time_us");
  }
  return j;
}

TEST_F(CliDds, PlanPrintsTheSameJsonOverDdsAsLocally) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain, partition));
  for (const char* algorithm : {"astar", "wastar", "rstar"}) {
    for (const char* variant : {"tail_safe", "paper"}) {
      if (std::string(algorithm) != "rstar" && std::string(variant) == "paper") continue;
      SCOPED_TRACE(std::string(algorithm) + " " + variant);
      const std::vector<std::string> args = {
          "plan",   "--map",          map_, "--start", cell(task_.start),
          "--goal", cell(task_.goal), "-a", algorithm, "--variant",
          variant,  "--seed",         "9",  "-f",      "json"};
      const CliRun local = run(with(args, {"--local"}));
      const CliRun remote = run(with(args, service(kDomain, partition)));
      ASSERT_EQ(local.code, kExitOk) << local.err;
      ASSERT_EQ(remote.code, kExitOk) << remote.err;
      EXPECT_EQ(without_times(json::parse(remote.out)), without_times(json::parse(local.out)));
      EXPECT_TRUE(json::parse(remote.out)["valid"].get<bool>());
    }
  }
  // Text too, apart from the time line.
  const std::vector<std::string> args = {
      "plan", "--map", map_, "--start", cell(task_.start), "--goal", cell(task_.goal)};
  auto drop_time = [](const std::string& text) {
    std::istringstream in(text);
    std::string kept;
    for (std::string line; std::getline(in, line);)
      if (line.find("time") == std::string::npos) kept += line + "\n";
    return kept;
  };
  const CliRun local = run(with(args, {"--local"}));
  const CliRun remote = run(with(args, service(kDomain, partition)));
  ASSERT_EQ(remote.code, kExitOk) << remote.err;
  EXPECT_EQ(drop_time(remote.out), drop_time(local.out));
}

TEST_F(CliDds, ScenPrintsTheSameRowsOverDdsAsLocally) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 1, partition));
  const std::vector<std::string> args = {"scen", "--map", map_, "--scen", scen_, "-f", "json"};
  const CliRun local = run(with(args, {"--local"}));
  const CliRun remote =
      run(with(with(args, service(kDomain + 1, partition)), {"--in-flight", "4"}));
  ASSERT_EQ(local.code, kExitOk) << local.err;
  ASSERT_EQ(remote.code, kExitOk) << remote.err;
  const json l = json::parse(local.out);
  ASSERT_EQ(l.size(), 6u);
  EXPECT_EQ(without_times(json::parse(remote.out)), without_times(l));
}

TEST_F(CliDds, StatusListsTheServer) {
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(kDomain + 2, partition, 1);
  so.server_id = "cli-status-server";
  so.status_period = std::chrono::seconds(5);  // a status read at once predates the plan below
  const auto server = start_server(so);
  const CliRun plan =
      run(with({"plan", "--map", map_, "--start", cell(task_.start), "--goal", cell(task_.goal)},
               service(kDomain + 2, partition)));
  ASSERT_EQ(plan.code, kExitOk) << plan.err;
  const CliRun j =
      run(with({"status", "-f", "json", "--wait-ms", "20000"}, service(kDomain + 2, partition)));
  ASSERT_EQ(j.code, kExitOk) << j.err;
  const json list = json::parse(j.out);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["server_id"], "cli-status-server");
  EXPECT_EQ(list[0]["workers"], 1);
  EXPECT_EQ(list[0]["queue_capacity"], 64);
  EXPECT_EQ(list[0]["served"], 1) << "the status printed was older than the plan before it";
  EXPECT_EQ(list[0]["shed"], 0);
  EXPECT_EQ(list[0]["reply_failures"], 0);
  EXPECT_EQ(list[0]["abandoned"], 0);
  EXPECT_EQ(list[0]["partition"], "rstar.server.cli-status-server");
}

// --cached: at once, the last report, as a table. The server's next report is 10 minutes away,
// so a status without --cached waits all of its --wait-ms (2 minutes) for it: the bound tells the
// two apart without asking a DDS round trip to be fast.
TEST_F(CliDds, StatusCachedPrintsTheLastReportWithoutWaitingForTheNext) {
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(kDomain + 8, partition, 1);
  so.server_id = "cli-cached-server";
  so.status_period = std::chrono::minutes(10);
  const auto server = start_server(so);
  constexpr auto kWait = std::chrono::minutes(2);
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun text = run(with(
      {"status", "--cached", "--wait-ms", std::to_string(kWait / std::chrono::milliseconds(1))},
      service(kDomain + 8, partition)));
  const auto took = std::chrono::steady_clock::now() - t0;
  ASSERT_EQ(text.code, kExitOk) << text.err;
  EXPECT_EQ(text.out.rfind("SERVER", 0), 0u) << text.out;
  EXPECT_NE(text.out.find("cli-cached-server"), std::string::npos) << text.out;
  EXPECT_LT(took, kWait) << "--cached waited for the next report";
}

TEST_F(CliDds, WithoutAServerPlanScenAndStatusExitUnavailable) {
  const auto where = service(kDomain + 3, unique_partition());
  const CliRun plan = run(with({"plan", "--map", map_, "--start", cell(task_.start), "--goal",
                                cell(task_.goal), "--server-wait-ms", "200"},
                               where));
  EXPECT_EQ(plan.code, kExitUnavailable);
  EXPECT_NE(plan.err.find("no rstar server found within 200 ms on domain 203"), std::string::npos)
      << plan.err;
  EXPECT_TRUE(plan.out.empty());
  const CliRun scen = run(with({"scen", "--map", map_, "--server-wait-ms", "100"}, where));
  EXPECT_EQ(scen.code, kExitUnavailable);
  const CliRun status = run(with({"status", "--wait-ms", "100", "-f", "json"}, where));
  EXPECT_EQ(status.code, kExitUnavailable);
  EXPECT_EQ(json::parse(status.out), json::array());
}

TEST_F(CliDds, TheDomainComesFromRstarDomainToo) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 4, partition));
  ASSERT_EQ(::setenv("RSTAR_DOMAIN", std::to_string(kDomain + 4).c_str(), 1), 0);
  ASSERT_EQ(::setenv("RSTAR_PARTITIONS", partition.c_str(), 1), 0);
  const CliRun r = run({"plan", "--map", map_, "--start", cell(task_.start), "--goal",
                        cell(task_.goal), "-f", "json"});
  ::unsetenv("RSTAR_DOMAIN");
  ::unsetenv("RSTAR_PARTITIONS");
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(json::parse(r.out)["status"], "ok");
}

TEST_F(CliDds, ARefusedRequestExitsRejected) {
  const std::string partition = unique_partition();
  server::ServerOptions so = server_options(kDomain + 5, partition);
  so.max_cells = 100;  // the 101x101 map is over it
  const auto server = start_server(so);
  const CliRun r =
      run(with({"plan", "--map", map_, "--start", cell(task_.start), "--goal", cell(task_.goal)},
               service(kDomain + 5, partition)));
  EXPECT_EQ(r.code, kExitRejected);
  EXPECT_NE(r.err.find("answered grid_too_large"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  const CliRun scen =
      run(with({"scen", "--map", map_, "-n", "2"}, service(kDomain + 5, partition)));
  EXPECT_EQ(scen.code, kExitRejected);
  EXPECT_NE(scen.err.find("problem 0: the server"), std::string::npos) << scen.err;
}

TEST_F(CliDds, PlanningOutcomesExitAsLocally) {
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kDomain + 6, partition));
  // A blocked goal: goal_invalid, exit 1 both ways.
  core::Cell blocked{};
  for (std::int32_t x = 0; x < 101; ++x)
    if (task_.grid.is_blocked({x, 50})) blocked = {x, 50};
  const std::vector<std::string> args = {
      "plan", "--map", map_, "--start", cell(task_.start), "--goal", cell(blocked), "-f", "json"};
  const CliRun local = run(with(args, {"--local"}));
  const CliRun remote = run(with(args, service(kDomain + 6, partition)));
  EXPECT_EQ(local.code, kExitNotOk);
  EXPECT_EQ(remote.code, kExitNotOk) << remote.err;
  EXPECT_EQ(without_times(json::parse(remote.out)), without_times(json::parse(local.out)));
}

TEST_F(CliDds, MaxExpansionsIsLocalOnly) {
  const CliRun r =
      run({"plan", "--map", map_, "--start", cell(task_.start), "--goal", cell(task_.goal),
           "--max-expansions", "10", "--domain", std::to_string(kDomain + 7)});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_NE(r.err.find("--max-expansions"), std::string::npos) << r.err;
}

// The robot options of `plan` reach the request and the reply's robot members come back printed,
// on a ROS map whose origin is not zero: map_server puts the image's bottom row at the origin, so
// pose (x, y) lies in pixel column ⌊(x + 1)/0.5⌋ and image row 9 − ⌊(y − 2)/0.5⌋ (20 × 10 pixels
// of 0.5 m, origin (−1, 2, 0)), computed here by hand.
TEST_F(CliDds, PlanTakesRobotOptionsOnARosMapAndPrintsThePoses) {
  constexpr std::uint32_t kRobotDomain = 84;
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kRobotDomain, partition));
  {
    std::ofstream yaml(dir_ / "lab.yaml");
    yaml << "image: lab.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::string pixels(200, static_cast<char>(254));
    pixels[2 * 20 + 15] = 0;  // image row 2, column 15: map (6.75, 5.75)
    std::ofstream pgm(dir_ / "lab.pgm", std::ios::binary);
    pgm << "P5\n20 10\n255\n" << pixels;
  }
  const std::string yaml = (dir_ / "lab.yaml").string();
  const std::vector<std::string> base =
      with({"plan", "--map", yaml, "-a", "astar", "-f", "json"}, service(kRobotDomain, partition));

  // Start (0.1, 2.3): column 2, bottom row 0 = image row 9. Goal (6.6, 5.9) is the blocked pixel
  // (column 15, image row 2); within 0.6 m the nearest free centre is one pixel away.
  CliRun r = run(with(base, {"--start-pose", "0.1,2.3", "--goal-pose", "6.6,5.9,1.25",
                             "--tolerance", "0.6", "--smooth"}));
  ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["robot"]["start_used"], json::array({2, 9}));
  const json goal_used = j["robot"]["goal_used"];
  EXPECT_DOUBLE_EQ(std::hypot(goal_used[0].get<int>() - 15, goal_used[1].get<int>() - 2), 1.0);
  EXPECT_NE(j["robot"]["note"].get<std::string>().find("is blocked"), std::string::npos);
  EXPECT_LE(j["length"].get<double>(), j["robot"]["planned_length"].get<double>() + 1e-9);
  EXPECT_TRUE(j["valid"].get<bool>());
  const json path = j["path"];
  const json poses = j["poses"];
  ASSERT_EQ(poses.size(), path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    SCOPED_TRACE("pose " + std::to_string(i));
    const int c = path[i][0].get<int>();
    const int image_row = path[i][1].get<int>();
    EXPECT_NEAR(poses[i][0].get<double>(), -1.0 + (c + 0.5) * 0.5, 1e-9);
    EXPECT_NEAR(poses[i][1].get<double>(), 2.0 + ((9 - image_row) + 0.5) * 0.5, 1e-9);
  }
  EXPECT_DOUBLE_EQ(poses.back()[2].get<double>(), 1.25);

  // The text output says the same in short.
  r = run(with(with({"plan", "--map", yaml, "-a", "astar"}, service(kRobotDomain, partition)),
               {"--start-pose", "0.1,2.3", "--goal-pose", "6.6,5.9", "--tolerance", "0.6"}));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_NE(r.out.find("planned between   (2,9) -> "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("first pose        (0.250, 2.250, yaw"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("note              goal (6.60, 5.90) is blocked"), std::string::npos)
      << r.out;

  // --radius and --inflation reach the server and are planned (the one obstacle, pixel (15, 2),
  // is far from start and goal); --costmap reaches it, and on this trinary map (values 0, 100 and
  // -1 only: no costs) plans the path it plans without.
  for (const std::vector<std::string>& extra :
       std::vector<std::vector<std::string>>{{"--radius", "0.5"}, {"--inflation", "0.5,2"}}) {
    r = run(with(base, with({"--start-pose", "0.1,2.3", "--goal-pose", "3,3"}, extra)));
    EXPECT_EQ(r.code, kExitOk) << extra.front() << ": " << r.err << r.out;
  }
  r = run(with(base, {"--start-pose", "0.1,2.3", "--goal-pose", "3,3"}));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto without = json::parse(r.out)["path"];
  r = run(with(base, {"--start-pose", "0.1,2.3", "--goal-pose", "3,3", "--costmap"}));
  ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
  EXPECT_EQ(json::parse(r.out)["path"], without) << r.out;

  // Bad robot options are the command line's fault.
  for (const std::vector<std::string>& extra : std::vector<std::vector<std::string>>{
           {"--start-pose", "1,x", "--goal-pose", "3,3"},
           {"--start-pose", "1,2"},
           {"--start-pose", "1,2", "--goal-pose", "3,3", "--start", "0,0"},
           {"--inflation", "-1"},
           {"--start-pose", "1,2", "--goal-pose", "3,3", "--local"}}) {
    r = run(with(base, extra));
    EXPECT_EQ(r.code, kExitUsage) << extra.front() << ": " << r.err;
  }
  // scen takes --smooth: every row's dense smoothed path passes check_path, no longer than the
  // unsmoothed plan's (the rows are otherwise as without it).
  r = run(with({"scen", "--map", map_, "-a", "astar", "-f", "json", "--smooth"},
               service(kRobotDomain, partition)));
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const CliRun plain = run(
      with({"scen", "--map", map_, "-a", "astar", "-f", "json"}, service(kRobotDomain, partition)));
  ASSERT_EQ(plain.code, kExitOk) << plain.err;
  const json smoothed_rows = json::parse(r.out);
  const json plain_rows = json::parse(plain.out);
  ASSERT_EQ(smoothed_rows.size(), plain_rows.size());
  for (std::size_t i = 0; i < smoothed_rows.size(); ++i) {
    EXPECT_TRUE(smoothed_rows[i]["valid"].get<bool>()) << i;
    EXPECT_LE(smoothed_rows[i]["length"].get<double>(),
              plain_rows[i]["length"].get<double>() + 1e-9);
  }
  r = run(with({"scen", "--map", map_, "--tolerance", "1"}, service(kRobotDomain, partition)));
  EXPECT_EQ(r.code, kExitUsage) << r.err;
  // A Moving AI map has nothing for --costmap to cost: refused rather than a no-op.
  r = run(with({"scen", "--map", map_, "--costmap"}, service(kRobotDomain, partition)));
  EXPECT_EQ(r.code, kExitUsage) << r.err;
  EXPECT_NE(r.err.find("a Moving AI map has none"), std::string::npos) << r.err;

  // Metric options need a map with a resolution: a Moving AI map has none.
  r = run(with({"plan", "--map", map_, "--start", cell(task_.start), "--goal", cell(task_.goal),
                "--tolerance", "1"},
               service(kRobotDomain, partition)));
  EXPECT_EQ(r.code, kExitUsage) << r.err;
  EXPECT_NE(r.err.find("ROS map_server"), std::string::npos) << r.err;
}

// --costmap on a scale-mode and on a raw-mode ROS map: the map's own levels travel, and 1..99 are
// costs. 21 × 9 pixels of free (level 0) with a band of columns 8..12 at level 99 on image rows
// 1..7, level 100 (obstacle) below it on row 8, free above it on row 0. From (1,4) to (19,4) the
// straight row costs 18 steps of 10 without costs, but 5 band cells at nearly triple a step with
// them; the way round through row 0 costs 4 diagonals + 3 steps, 4 steps, 4 diagonals + 3 steps =
// 212 (10/14), and row 8 is blocked. So without --costmap (and with --local) the path is the
// straight row through the band, and with it the path crosses the band's columns on row 0 only.
TEST_F(CliDds, CostmapPlansOnTheLevelsOfAScaleOrRawRosMap) {
  constexpr std::uint32_t kCostmapDomain = 209;  // of 200..215; 221 is the load tests'
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kCostmapDomain, partition));
  // Scale mode, thresholds 0.65 / 0.196, p = (255 − v)/255: 254 → p 0.004 free (0); 90 → p
  // 0.647059, rint(100 · (p − 0.196)/0.454) = 99; 0 → p 1 occupied (100). Raw: the pixel itself.
  struct Mode {
    std::string name;
    std::uint8_t free, band, obstacle;
  };
  for (const Mode& mode : {Mode{"scale", 254, 90, 0}, Mode{"raw", 0, 99, 100}}) {
    SCOPED_TRACE(mode.name);
    const std::string stem = "band_" + mode.name;
    {
      std::ofstream yaml(dir_ / (stem + ".yaml"));
      yaml << "image: " << stem << ".pgm\nmode: " << mode.name
           << "\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
              "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
      std::string pixels(21 * 9, static_cast<char>(mode.free));
      for (int x = 8; x <= 12; ++x) {
        for (int y = 1; y <= 7; ++y)
          pixels[static_cast<std::size_t>(y * 21 + x)] = static_cast<char>(mode.band);
        pixels[static_cast<std::size_t>(8 * 21 + x)] = static_cast<char>(mode.obstacle);
      }
      std::ofstream pgm(dir_ / (stem + ".pgm"), std::ios::binary);
      pgm << "P5\n21 9\n255\n" << pixels;
    }
    const std::vector<std::string> base = {"plan",    "--map", (dir_ / (stem + ".yaml")).string(),
                                           "--start", "1,4",   "--goal",
                                           "19,4",    "-a",    "astar",
                                           "-f",      "json"};
    const auto in_band = [](const json& c) {
      return c[0].get<int>() >= 8 && c[0].get<int>() <= 12 && c[1].get<int>() >= 1;
    };

    CliRun r = run(with(base, service(kCostmapDomain, partition)));
    ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
    const json without = json::parse(r.out);
    EXPECT_TRUE(without["valid"].get<bool>());
    ASSERT_EQ(without["path"].size(), 19U) << r.out;
    for (const json& c : without["path"])
      EXPECT_EQ(c[1].get<int>(), 4) << r.out;  // the straight row, through the band
    r = run(with(base, {"--local"}));
    ASSERT_EQ(r.code, kExitOk) << r.err;
    EXPECT_EQ(json::parse(r.out)["path"], without["path"]) << r.out;

    r = run(with(with(base, service(kCostmapDomain, partition)), {"--costmap"}));
    ASSERT_EQ(r.code, kExitOk) << r.err << r.out;
    const json with_costs = json::parse(r.out);
    EXPECT_TRUE(with_costs["valid"].get<bool>()) << r.out;  // checked against the tool's grid
    const json& path = with_costs["path"];
    ASSERT_FALSE(path.empty());
    EXPECT_EQ(path.front(), json::array({1, 4}));
    EXPECT_EQ(path.back(), json::array({19, 4}));
    int band_columns_on_row_0 = 0;
    for (const json& c : path) {
      EXPECT_FALSE(in_band(c)) << c << " in " << r.out;
      if (c[0].get<int>() >= 8 && c[0].get<int>() <= 12) ++band_columns_on_row_0;
    }
    EXPECT_EQ(band_columns_on_row_0, 5) << r.out;
    EXPECT_NEAR(with_costs["length"].get<double>(), 8 * std::sqrt(2.0) + 10, 1e-9) << r.out;
  }
}

// plan --png with a robot on a ROS map: the picture's path is the server's smoothed path, the
// plan before smoothing (asked for again by the tool) is under it in its own colour where they
// differ, and is the server's own unsmoothed plan (a second run without --smooth, read here from
// its JSON); the band is where a brute-force distance check puts it, in the image's rows; the
// start asked for inside the band is ringed, the start the server planned from filled.
TEST_F(CliDds, PngOfASmoothedRobotPlanDrawsTheServersPathOverThePlanBeforeIt) {
  constexpr std::uint32_t kPngDomain = 210;  // of 200..215
  const std::string partition = unique_partition();
  const auto server = start_server(server_options(kPngDomain, partition));
  // 30 × 20 pixels of 0.1 m; a wall in columns 12..17, image rows 4..15.
  constexpr int kW = 30;
  constexpr int kH = 20;
  std::string pixels(kW * kH, static_cast<char>(254));
  for (int y = 4; y <= 15; ++y)
    for (int x = 12; x <= 17; ++x)
      pixels[static_cast<std::size_t>(y * kW + x)] = 0;
  {
    std::ofstream yaml(dir_ / "wall.yaml");
    yaml << "image: wall.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::ofstream pgm(dir_ / "wall.pgm", std::ios::binary);
    pgm << "P5\n" << kW << ' ' << kH << "\n255\n" << pixels;
  }
  const auto blocked = [&](int x, int y) {
    return pixels[static_cast<std::size_t>(y * kW + x)] == 0;
  };
  // Radius 0.25 m = 2.5 cells (squared distances 5 and below in the band, 8 and above not); the
  // start (10, 8) is 2 cells from the wall, inside the band.
  const std::vector<std::string> base =
      with({"plan", "--map", (dir_ / "wall.yaml").string(), "-a", "astar", "-f", "json", "--start",
            "10,8", "--goal", "27,8", "--radius", "0.25", "--inflation", "0.5,5"},
           service(kPngDomain, partition));
  const std::string png = (dir_ / "wall.png").string();
  const CliRun smoothed = run(with(base, {"--smooth", "--png", png}));
  ASSERT_EQ(smoothed.code, kExitOk) << smoothed.err << smoothed.out;
  EXPECT_EQ(smoothed.err.find("not drawn"), std::string::npos) << smoothed.err;
  const CliRun raw = run(base);
  ASSERT_EQ(raw.code, kExitOk) << raw.err << raw.out;

  using Cell = std::pair<int, int>;
  const auto cells = [](const json& path) {
    std::vector<Cell> out;
    for (const json& c : path)
      out.emplace_back(c[0].get<int>(), c[1].get<int>());
    return out;
  };
  const json answer = json::parse(smoothed.out);
  const std::vector<Cell> smooth_path = cells(answer["path"]);
  const std::vector<Cell> raw_path = cells(json::parse(raw.out)["path"]);
  const Cell asked{10, 8};
  const Cell used{answer["robot"]["start_used"][0].get<int>(),
                  answer["robot"]["start_used"][1].get<int>()};
  const Cell goal{27, 8};
  ASSERT_NE(used, asked);  // led out of the band
  ASSERT_FALSE(smooth_path.empty());
  ASSERT_NE(smooth_path, raw_path);

  const test::PngPixels picture(png);
  constexpr int kScale = (500 + kW - 1) / kW;  // picture.hpp: at least 500 pixels wide
  const int margin = (picture.width() - kW * kScale) / 2;
  ASSERT_EQ(picture.width(), kW * kScale + 2 * margin);
  const auto at_centre = [&](Cell c) {
    return picture.at(margin + c.first * kScale + kScale / 2,
                      margin + c.second * kScale + kScale / 2);
  };
  const auto colour = [](Rgb c) { return test::Pixel{c.r, c.g, c.b}; };
  const auto on = [](const std::vector<Cell>& path, Cell c) {
    return std::find(path.begin(), path.end(), c) != path.end();
  };
  std::size_t raw_only = 0;
  std::size_t band = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const Cell c{x, y};
      if (c == asked || c == used || c == goal) continue;  // markers
      SCOPED_TRACE("cell " + std::to_string(x) + "," + std::to_string(y));
      const test::Pixel p = at_centre(c);
      if (on(smooth_path, c)) {
        EXPECT_EQ(p, colour(kPathColour));
        continue;
      }
      if (on(raw_path, c)) {
        EXPECT_EQ(p, colour(kRawPathColour));
        ++raw_only;
        continue;
      }
      int nearest = INT32_MAX;  // squared, cells
      for (int by = 0; by < kH; ++by)
        for (int bx = 0; bx < kW; ++bx)
          if (blocked(bx, by))
            nearest = std::min(nearest, (bx - x) * (bx - x) + (by - y) * (by - y));
      if (nearest == 0) {
        EXPECT_EQ(p, colour(kBlockedColour));
      } else if (nearest * 4 <= 25) {  // ≤ 2.5²
        EXPECT_EQ(p, colour(kBandColour));
        ++band;
      } else {
        EXPECT_NE(p, colour(kBandColour));
        EXPECT_NE(p, colour(kBlockedColour));
      }
    }
  }
  EXPECT_GT(raw_only, 0u);
  EXPECT_GT(band, 0u);
  // The start asked for: a ring of the start's colour on the side away from the start used.
  const double marker = std::max(5.0, kScale * 0.45);
  const int side = used.first < asked.first ? 1 : -1;
  const double cx = margin + (asked.first + 0.5) * kScale;
  const double cy = margin + (asked.second + 0.5) * kScale;
  EXPECT_EQ(
      picture.at(static_cast<int>(std::floor(cx + side * (marker - 1.5))), static_cast<int>(cy)),
      colour(kStartColour));
  EXPECT_EQ(at_centre(used), colour(kStartColour));
}

}  // namespace
}  // namespace rstar::cli
