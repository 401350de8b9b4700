// The server's parts that need no DDS: usable_cores against fake cgroup trees, the job board's
// bounds and fairness, the latency window, the map store, and the command line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "first_cpu.hpp"
#include "job_board.hpp"
#include "latency.hpp"
#include "map_store.hpp"
#include "rstar/server/run_server.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/convert.hpp"

namespace rstar::server {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

// ---- usable_cores -----------------------------------------------------------------------------

/// A fake cgroup mount in a temporary folder, removed afterwards.
class FakeCgroup : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("rstar-cgroup-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  void write(const fs::path& rel, const std::string& text) {
    fs::create_directories((root_ / rel).parent_path());
    std::ofstream(root_ / rel) << text;
  }
  /// Eight CPUs of affinity, this fake tree, and no /proc/self/cgroup unless written.
  CpuLimitSources sources(std::size_t affinity = 8) const {
    return {root_, root_ / "proc-self-cgroup", affinity};
  }

  fs::path root_;
};

TEST_F(FakeCgroup, V2QuotaIsRoundedUp) {
  write("cpu.max", "150000 100000\n");
  EXPECT_EQ(cgroup_cpu_limit(sources()), 2u);
  EXPECT_EQ(usable_cores(sources()), 2u);
  write("cpu.max", "200000 100000\n");
  EXPECT_EQ(usable_cores(sources()), 2u);
  write("cpu.max", "50000 100000\n");
  EXPECT_EQ(usable_cores(sources()), 1u);
}

TEST_F(FakeCgroup, V2MaxMeansTheAffinityCount) {
  write("cpu.max", "max 100000\n");
  EXPECT_EQ(cgroup_cpu_limit(sources()), 0u);
  EXPECT_EQ(usable_cores(sources(8)), 8u);
  EXPECT_EQ(usable_cores(sources(3)), 3u);
}

TEST_F(FakeCgroup, AQuotaAboveTheAffinityCountDoesNotRaiseIt) {
  write("cpu.max", "1600000 100000\n");
  EXPECT_EQ(usable_cores(sources(4)), 4u);
}

TEST_F(FakeCgroup, NoFilesMeanNoQuota) {
  EXPECT_EQ(cgroup_cpu_limit(sources()), 0u);
  EXPECT_EQ(usable_cores(sources(5)), 5u);
  const CpuLimitSources missing{root_ / "does-not-exist", root_ / "nor-this", 6};
  EXPECT_EQ(usable_cores(missing), 6u);
}

TEST_F(FakeCgroup, GarbageIsIgnored) {
  write("cpu.max", "lots 100000\n");
  EXPECT_EQ(usable_cores(sources(5)), 5u);
  write("cpu.max", "100000 0\n");
  EXPECT_EQ(usable_cores(sources(5)), 5u);
}

TEST_F(FakeCgroup, V1QuotaInTheCpuHierarchy) {
  write("cpu,cpuacct/cpu.cfs_quota_us", "250000\n");
  write("cpu,cpuacct/cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(usable_cores(sources()), 3u);
}

TEST_F(FakeCgroup, V1MinusOneMeansNoQuota) {
  write("cpu/cpu.cfs_quota_us", "-1\n");
  write("cpu/cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(cgroup_cpu_limit(sources()), 0u);
  EXPECT_EQ(usable_cores(sources(7)), 7u);
}

TEST_F(FakeCgroup, V1FilesAtTheRoot) {
  write("cpu.cfs_quota_us", "100000\n");
  write("cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(usable_cores(sources()), 1u);
}

TEST_F(FakeCgroup, TheProcessesOwnCgroupAndItsAncestorsCount) {
  // v2: this process sits in /app/worker; the quota is on /app.
  write("proc-self-cgroup", "0::/app/worker\n");
  write("app/cpu.max", "300000 100000\n");
  write("app/worker/cpu.max", "max 100000\n");
  EXPECT_EQ(usable_cores(sources()), 3u);
  // The tightest one wins.
  write("app/worker/cpu.max", "100000 100000\n");
  EXPECT_EQ(usable_cores(sources()), 1u);
}

TEST_F(FakeCgroup, V1MembershipNamesTheCpuHierarchy) {
  write("proc-self-cgroup", "4:memory:/other\n3:cpu,cpuacct:/svc\n0::/\n");
  write("cpu,cpuacct/svc/cpu.cfs_quota_us", "400000\n");
  write("cpu,cpuacct/svc/cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(usable_cores(sources()), 4u);
}

TEST(UsableCores, FollowsTheAffinityMaskAndIsAtLeastOne) {
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  const auto affinity = static_cast<std::size_t>(CPU_COUNT(&set));
  // The real machine: never above the affinity count, never zero.
  EXPECT_GE(usable_cores(), 1u);
  EXPECT_LE(usable_cores(), affinity);
  // In a thread pinned to one CPU, sched_getaffinity(0) reports that thread's mask.
  std::size_t pinned = 0;
  std::thread([&] {
    const cpu_set_t one = test::first_cpu_of(set);
    ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);
    pinned = usable_cores();
  }).join();
  EXPECT_EQ(pinned, 1u);
}

// ---- JobBoard ---------------------------------------------------------------------------------

JobPtr job(std::uint8_t client, std::uint64_t id,
           Clock::time_point deadline = Clock::time_point::max()) {
  auto j = std::make_shared<Job>();
  j->key = {wire::Guid{client}, id};
  j->deadline = deadline;
  return j;
}

TEST(JobBoard, IsBoundedAndRefusesDuplicates) {
  JobBoard board(2);
  EXPECT_EQ(board.push(job(1, 1)), JobBoard::Push::queued);
  EXPECT_EQ(board.push(job(1, 1)), JobBoard::Push::duplicate);
  EXPECT_EQ(board.push(job(2, 1)), JobBoard::Push::queued);  // same id, other client
  EXPECT_TRUE(board.full());
  EXPECT_EQ(board.push(job(3, 1)), JobBoard::Push::full);
  EXPECT_EQ(board.depth(), 2u);
  const JobPtr running = board.pop();
  EXPECT_EQ(board.in_flight(), 1u);
  EXPECT_EQ(board.push(job(1, 1)), JobBoard::Push::duplicate);  // still running
  board.finish(*running);
  EXPECT_EQ(board.in_flight(), 0u);
}

// A long idle spin (60 s) must not delay anything: a push is seen by the spinning pop(), and
// close() ends it. Were either missed, the pop would sit out the spin and the waits below would
// fail.
TEST(JobBoard, AnIdleSpinEndsOnAPushAndOnClose) {
  JobBoard board(4, std::chrono::seconds(60));
  auto first = std::async(std::launch::async, [&] { return board.pop(); });
  // Pacing, not a decision: the board shows no "a pop is spinning" to wait on; a pop that has not
  // started yet when the push comes sees it anyway, and the test passes as it should.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let it start spinning
  board.pause(true);
  board.push(job(1, 1));
  EXPECT_EQ(first.wait_for(std::chrono::milliseconds(50)), std::future_status::timeout)
      << "a paused board handed out a job";
  board.pause(false);
  ASSERT_EQ(first.wait_for(std::chrono::seconds(20)), std::future_status::ready);
  const JobPtr j = first.get();
  ASSERT_NE(j, nullptr);
  EXPECT_EQ(j->key.request_id, 1u);
  board.finish(*j);

  auto second = std::async(std::launch::async, [&] { return board.pop(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // pacing, as above
  EXPECT_TRUE(board.close().empty());
  ASSERT_EQ(second.wait_for(std::chrono::seconds(20)), std::future_status::ready);
  EXPECT_EQ(second.get(), nullptr);
}

TEST(JobBoard, CountsClientsAndTakesOneClientsQueuedJobs) {
  JobBoard board(8);
  board.push(job(1, 1));
  board.push(job(1, 2));
  board.push(job(2, 1));
  EXPECT_EQ(board.clients(), 2u);
  const JobPtr running = board.pop();  // client 1's first
  board.push(job(3, 1));
  EXPECT_EQ(board.clients(), 3u);
  const std::vector<JobPtr> taken = board.take_client(wire::Guid{1});
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0]->key.request_id, 2u);
  EXPECT_EQ(board.depth(), 2u);
  EXPECT_EQ(board.clients(), 3u);  // its running job is still held
  board.finish(*running);
  EXPECT_EQ(board.clients(), 2u);
  EXPECT_TRUE(board.take_client(wire::Guid{9}).empty());
  EXPECT_EQ(board.pop()->key.client_id[0], 2);  // the rotation lost client 1
  EXPECT_EQ(board.pop()->key.client_id[0], 3);
}

TEST(JobBoard, TakesFromClientsInRoundRobin) {
  JobBoard board(16);
  for (std::uint64_t id = 1; id <= 4; ++id)
    board.push(job(1, id));  // a burst from client 1
  board.push(job(2, 1));
  board.push(job(3, 1));
  board.push(job(2, 2));
  std::vector<std::pair<int, std::uint64_t>> order;
  while (board.depth() > 0) {
    const JobPtr j = board.pop();
    order.emplace_back(j->key.client_id[0], j->key.request_id);
    board.finish(*j);
  }
  const std::vector<std::pair<int, std::uint64_t>> expected = {{1, 1}, {2, 1}, {3, 1}, {1, 2},
                                                               {2, 2}, {1, 3}, {1, 4}};
  EXPECT_EQ(order, expected);
}

TEST(JobBoard, CancelRemovesAQueuedJobAndStopsARunningOne) {
  JobBoard board(4);
  board.push(job(1, 1));
  board.push(job(1, 2));
  const JobPtr running = board.pop();
  const auto queued = board.cancel({wire::Guid{1}, 2});
  EXPECT_EQ(queued.where, JobBoard::Where::queued);
  EXPECT_EQ(board.depth(), 0u);
  const auto live = board.cancel({wire::Guid{1}, 1});
  EXPECT_EQ(live.where, JobBoard::Where::running);
  EXPECT_TRUE(running->stop.stop_requested());
  EXPECT_EQ(board.cancel({wire::Guid{1}, 3}).where, JobBoard::Where::unknown);
}

TEST(JobBoard, ExpiresQueuedJobsByDeadline) {
  JobBoard board(4);
  const auto t0 = Clock::now();
  board.push(job(1, 1, t0 + 10ms));
  board.push(job(2, 1, t0 + 30ms));
  board.push(job(1, 2, t0 + 20ms));
  EXPECT_EQ(board.next_deadline(), t0 + 10ms);
  const auto expired = board.take_expired(t0 + 20ms);
  ASSERT_EQ(expired.size(), 2u);
  EXPECT_EQ(board.depth(), 1u);
  EXPECT_EQ(board.next_deadline(), t0 + 30ms);
  EXPECT_EQ(board.pop()->key.client_id[0], 2);
}

TEST(JobBoard, PauseHoldsJobsAndCloseReleasesEveryWorker) {
  JobBoard board(4);
  board.pause(true);
  board.push(job(1, 1));
  board.push(job(1, 2));
  std::vector<JobPtr> got(2);
  std::thread w1([&] { got[0] = board.pop(); });
  std::thread w2([&] { got[1] = board.pop(); });
  // Paused: neither takes a job. close() returns both queued jobs and wakes both workers.
  const auto queued = board.close();
  w1.join();
  w2.join();
  EXPECT_EQ(queued.size(), 2u);
  EXPECT_EQ(got[0], nullptr);
  EXPECT_EQ(got[1], nullptr);
  EXPECT_EQ(board.push(job(1, 3)), JobBoard::Push::closed);
}

// ---- LatencyWindow ----------------------------------------------------------------------------

TEST(LatencyWindow, BucketsAreOrderedAndCoverEverything) {
  for (std::size_t i = 1; i < LatencyWindow::kBuckets; ++i) {
    EXPECT_LE(LatencyWindow::upper_bound_us(i - 1), LatencyWindow::upper_bound_us(i));
  }
  for (std::uint64_t us : {0ull, 1ull, 7ull, 1000ull, 123'456ull, 10'000'000'000ull}) {
    const std::size_t b = LatencyWindow::bucket_of(us);
    EXPECT_GE(LatencyWindow::upper_bound_us(b), us);
    if (b > 0) {
      EXPECT_LT(LatencyWindow::upper_bound_us(b - 1), us);
    }
  }
}

TEST(LatencyWindow, PercentilesWithinABucketAndOnlyOverTheWindow) {
  LatencyWindow w(1s, 10);
  const auto t0 = Clock::time_point{} + 1000s;
  EXPECT_EQ(w.summary(t0).count, 0u);
  for (int i = 0; i < 98; ++i)
    w.record(1000us, t0);
  w.record(50'000us, t0);
  w.record(50'000us, t0);
  const auto s = w.summary(t0);
  EXPECT_EQ(s.count, 100u);
  EXPECT_GE(s.p50_us, 1000u);
  EXPECT_LE(s.p50_us, 1190u);
  EXPECT_GE(s.p99_us, 50'000u);
  EXPECT_LE(s.p99_us, 59'500u);
  // Nine seconds later the slot is still in; ten seconds later it has left the window.
  EXPECT_EQ(w.summary(t0 + 9s).count, 100u);
  EXPECT_EQ(w.summary(t0 + 10s).count, 0u);
  // A slot reused for a later second starts empty.
  w.record(10us, t0 + 10s);
  EXPECT_EQ(w.summary(t0 + 10s).count, 1u);
}

// ---- MapStore ---------------------------------------------------------------------------------

wire::Received<wire::MapMsg> map_sample(std::string id, std::uint32_t version, int side,
                                        bool alive = true) {
  wire::Received<wire::MapMsg> r;
  r.msg.map_id = std::move(id);
  r.msg.version = version;
  r.msg.grid = wire::to_occupancy(core::Grid(side, side));
  r.alive = alive;
  return r;
}

/// The samples of a writer DDS no longer knows (no owner, no quota).
struct Anonymous {
  wire::Received<wire::MapMsg> sample;
};
Anonymous anyone(std::string id, std::uint32_t version, int side, bool alive = true) {
  return {map_sample(std::move(id), version, side, alive)};
}

/// A MapStore whose apply() takes anonymous samples, as the tests above want.
struct Store : MapStore {
  using MapStore::apply;
  using MapStore::MapStore;
  Update apply(const Anonymous& a) { return MapStore::apply(a.sample, std::nullopt, {}); }
};

TEST(MapStore, HoldsTheNewestVersionAndSaysWhatItHolds) {
  Store store(wire::Limits{1000, 100});
  EXPECT_EQ(store.apply(anyone("lab", 1, 10)).kind, MapStore::Update::Kind::stored);
  EXPECT_NE(store.find({"lab", 0}).grid, nullptr);
  EXPECT_NE(store.find({"lab", 1}).grid, nullptr);
  EXPECT_EQ(store.find({"lab", 2}).grid, nullptr);
  const auto replaced = store.apply(anyone("lab", 2, 12));
  EXPECT_EQ(replaced.kind, MapStore::Update::Kind::replaced);
  EXPECT_THAT(replaced.message, HasSubstr("replaces version 1"));
  EXPECT_EQ(store.find({"lab", 0}).grid->width(), 12);
  EXPECT_EQ(store.find({"lab", 1}).grid, nullptr);
  EXPECT_THAT(store.describe_miss({"lab", 1}), HasSubstr("holds version 2"));
  EXPECT_EQ(store.size(), 1u);

  // Over the limits: refused, and a request for it is told why.
  EXPECT_EQ(store.apply(anyone("big", 1, 40)).kind, MapStore::Update::Kind::refused);
  EXPECT_EQ(store.find({"big", 0}).grid, nullptr);
  EXPECT_THAT(store.describe_miss({"big", 0}), HasSubstr("refused: grid_too_large"));
  EXPECT_THAT(store.describe_miss({"yard", 0}), HasSubstr("it holds 'lab' version 2"));

  EXPECT_EQ(store.apply(anyone("lab", 0, 1, false)).kind, MapStore::Update::Kind::removed);
  EXPECT_EQ(store.find({"lab", 0}).grid, nullptr);
  EXPECT_THAT(store.describe_miss({"lab", 0}), HasSubstr("holds no maps"));
}

// A costmap's values between free and occupied become a cost layer kept with its grid and
// counted in the store's bytes; a map of obstacles only keeps none. Padded bytes: (w + 2)(h + 2).
TEST(MapStore, KeepsACostmapsCostsWithItsGridAndCountsThem) {
  Store store(wire::Limits{1000, 100});
  Anonymous plain = anyone("plain", 1, 8);
  ASSERT_EQ(store.apply(plain).kind, MapStore::Update::Kind::stored);
  EXPECT_EQ(store.find({"plain", 0}).costs, nullptr);
  EXPECT_EQ(store.bytes(), 10u * 10u);
  Anonymous costly = anyone("costly", 1, 8);
  costly.sample.msg.grid.data[9] = 30;  // cell (1, 1): below the threshold 65, a cost
  ASSERT_EQ(store.apply(costly).kind, MapStore::Update::Kind::stored);
  const wire::HeldGrid held = store.find({"costly", 0});
  ASSERT_NE(held.costs, nullptr);
  EXPECT_TRUE(held.costs->matches(*held.grid));
  EXPECT_GT(held.costs->at({1, 1}), 0);
  EXPECT_EQ(held.costs->at({2, 1}), 0);
  EXPECT_TRUE(held.grid->is_free({1, 1}));
  EXPECT_EQ(store.bytes(), 3u * 10u * 10u);
  EXPECT_EQ(store.apply(anyone("costly", 0, 1, false)).kind, MapStore::Update::Kind::removed);
  EXPECT_EQ(store.bytes(), 10u * 10u);
}

TEST(MapStore, HoldsAtMostItsLimitOfGridsAndRemembersAtMostItsLimitOfIds) {
  Store store(wire::Limits{1000, 100});
  for (std::size_t i = 0; i < MapStore::kMaxMaps; ++i)
    ASSERT_EQ(store.apply(anyone("m" + std::to_string(i), 1, 4)).kind,
              MapStore::Update::Kind::stored);
  // One more id: refused, by name; a new version of one held still replaces it.
  const auto over = store.apply(anyone("extra", 1, 4));
  EXPECT_EQ(over.kind, MapStore::Update::Kind::refused);
  EXPECT_THAT(store.describe_miss({"extra", 0}), HasSubstr("holds 64 maps"));
  EXPECT_EQ(store.apply(anyone("m0", 2, 5)).kind, MapStore::Update::Kind::replaced);
  // Withdrawing one makes room for a new one (the refused id included).
  EXPECT_EQ(store.apply(anyone("m1", 0, 1, false)).kind, MapStore::Update::Kind::removed);
  EXPECT_EQ(store.apply(anyone("extra", 2, 4)).kind, MapStore::Update::Kind::replaced);
  EXPECT_NE(store.find({"extra", 0}).grid, nullptr);
  EXPECT_EQ(store.apply(anyone("m1", 1, 4)).kind, MapStore::Update::Kind::refused);
  // Ids, refused ones included, stop at kMaxIds: then a new id is not remembered.
  for (std::size_t i = store.ids(); i < MapStore::kMaxIds; ++i)
    store.apply(anyone("r" + std::to_string(i), 1, 4));
  EXPECT_EQ(store.ids(), MapStore::kMaxIds);
  EXPECT_EQ(store.size(), MapStore::kMaxMaps);
  const auto forgotten = store.apply(anyone("one-too-many", 1, 4));
  EXPECT_EQ(forgotten.kind, MapStore::Update::Kind::refused);
  EXPECT_THAT(forgotten.message, HasSubstr("remembers 1024 map ids"));
  EXPECT_EQ(store.ids(), MapStore::kMaxIds);
}

ParticipantId participant(std::uint8_t n) {
  ParticipantId p{};
  p.fill(n);
  return p;
}

TEST(MapStore, AnIdBelongsToItsFirstPublisherWhileThatPublisherLives) {
  MapStore store(wire::Limits{1000, 100});
  const ParticipantId robot = participant(1), other = participant(2);
  const std::set<ParticipantId> both = {robot, other};
  ASSERT_EQ(store.apply(map_sample("lab", 1, 10), robot, both).kind,
            MapStore::Update::Kind::stored);
  // Another live participant can neither replace nor withdraw it.
  const auto hijack = store.apply(map_sample("lab", 9, 12), other, both);
  EXPECT_EQ(hijack.kind, MapStore::Update::Kind::refused);
  EXPECT_THAT(hijack.message, HasSubstr("belongs to participant 010101"));
  EXPECT_EQ(store.apply(map_sample("lab", 0, 1, false), other, both).kind,
            MapStore::Update::Kind::refused);
  // A writer DDS no longer knows cannot either, while the owner lives.
  EXPECT_EQ(store.apply(map_sample("lab", 9, 12), std::nullopt, both).kind,
            MapStore::Update::Kind::refused);
  EXPECT_EQ(store.find({"lab", 0}).grid->width(), 10);
  // The owner replaces its own.
  EXPECT_EQ(store.apply(map_sample("lab", 2, 11), robot, both).kind,
            MapStore::Update::Kind::replaced);
  // Once the owner is gone, the id is free to take.
  const std::set<ParticipantId> only_other = {other};
  EXPECT_EQ(store.apply(map_sample("lab", 3, 12), other, only_other).kind,
            MapStore::Update::Kind::replaced);
  EXPECT_EQ(store.find({"lab", 0}).grid->width(), 12);
  EXPECT_EQ(store.apply(map_sample("lab", 4, 12), robot, both).kind,
            MapStore::Update::Kind::refused);
}

TEST(MapStore, EachParticipantHoldsAtMostItsQuotaOfGrids) {
  MapStore store(wire::Limits{1000, 100}, /*per_participant=*/3);
  const ParticipantId greedy = participant(1), robot = participant(2);
  const std::set<ParticipantId> both = {greedy, robot};
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(store.apply(map_sample("g" + std::to_string(i), 1, 4), greedy, both).kind,
              MapStore::Update::Kind::stored);
  const auto over = store.apply(map_sample("g3", 1, 4), greedy, both);
  EXPECT_EQ(over.kind, MapStore::Update::Kind::refused);
  EXPECT_THAT(over.message, HasSubstr("its quota (--max-maps-per-client 3)"));
  EXPECT_THAT(store.describe_miss({"g3", 0}), HasSubstr("quota"));
  // A new version of one it holds is not a new grid.
  EXPECT_EQ(store.apply(map_sample("g0", 2, 5), greedy, both).kind,
            MapStore::Update::Kind::replaced);
  // Everyone else still has room.
  EXPECT_EQ(store.apply(map_sample("r0", 1, 4), robot, both).kind, MapStore::Update::Kind::stored);
  EXPECT_EQ(store.size(), 4u);
  // Ids it may have remembered (refused ones too) stop at kMaxIdsPerParticipant.
  for (std::size_t i = 4; i < 200; ++i)
    store.apply(map_sample("g" + std::to_string(i), 1, 4), greedy, both);
  EXPECT_LE(store.ids(), MapStore::kMaxIdsPerParticipant + 1);
  // Withdrawing one of its own makes room for the next.
  EXPECT_EQ(store.apply(map_sample("g1", 0, 1, false), greedy, both).kind,
            MapStore::Update::Kind::removed);
  EXPECT_EQ(store.apply(map_sample("g-next", 1, 4), greedy, both).kind,
            MapStore::Update::Kind::stored);
  EXPECT_EQ(store.bytes(), 7u * 7u + 3u * (6u * 6u));  // padded cells: g0 (5²), g2, g-next, r0
}

// ---- The command line -------------------------------------------------------------------------

/// Sets environment variables for one test and restores them after.
class Environment {
 public:
  void set(const char* name, const char* value) {
    const char* old = std::getenv(name);
    saved_.emplace_back(name, old ? std::optional<std::string>(old) : std::nullopt);
    ::setenv(name, value, 1);
  }
  ~Environment() {
    for (auto it = saved_.rbegin(); it != saved_.rend(); ++it) {
      if (it->second) {
        ::setenv(it->first.c_str(), it->second->c_str(), 1);
      } else {
        ::unsetenv(it->first.c_str());
      }
    }
  }

 private:
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

std::optional<CommandLine> parse(std::vector<std::string> args, int& code,
                                 std::string* error = {}) {
  std::ostringstream out, err;
  auto cl = parse_command_line(args, out, err, code);
  if (error != nullptr) *error = err.str();
  return cl;
}

TEST(CommandLine, FlagsSetEveryOption) {
  int code = -1;
  const auto cl = parse({"--domain",
                         "7",
                         "--partition",
                         "a",
                         "--partition",
                         "b",
                         "--workers",
                         "3",
                         "--queue",
                         "9",
                         "--max-cells",
                         "1000",
                         "--max-path-cells",
                         "50",
                         "--default-timeout-ms",
                         "100",
                         "--max-timeout-ms",
                         "200",
                         "--server-id",
                         "s1",
                         "--status-period-ms",
                         "250",
                         "--shutdown-grace-ms",
                         "0",
                         "--log-level",
                         "debug"},
                        code);
  ASSERT_TRUE(cl);
  EXPECT_EQ(code, kExitOk);
  const ServerOptions& o = cl->options;
  EXPECT_EQ(o.domain, 7u);
  EXPECT_EQ(o.partitions, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(o.workers, 3u);
  EXPECT_EQ(o.queue_capacity, 9u);
  EXPECT_EQ(o.max_cells, 1000u);
  EXPECT_EQ(o.max_path_cells, 50u);
  EXPECT_EQ(o.default_timeout_ms, 100u);
  EXPECT_EQ(o.max_timeout_ms, 200u);
  EXPECT_EQ(o.server_id, "s1");
  EXPECT_EQ(o.status_period, 250ms);
  EXPECT_EQ(o.shutdown_grace, 0ms);
  EXPECT_EQ(cl->log_level, "debug");
}

TEST(CommandLine, DefaultsWithoutFlagsOrEnvironment) {
  int code = -1;
  const auto cl = parse({}, code);
  ASSERT_TRUE(cl);
  EXPECT_EQ(cl->options.domain, ServerOptions::kConfigDomain);
  EXPECT_EQ(cl->options.workers, 0u);
  EXPECT_EQ(cl->options.queue_capacity, 64u);
  EXPECT_EQ(cl->log_level, "info");
}

TEST(CommandLine, TheEnvironmentSetsWhatNoFlagDoes) {
  Environment env;
  env.set("RSTAR_DOMAIN", "12");
  env.set("RSTAR_WORKERS", "5");
  env.set("RSTAR_QUEUE", "11");
  env.set("RSTAR_PARTITIONS", "x,y");
  env.set("RSTAR_MAX_TIMEOUT_MS", "9000");
  env.set("RSTAR_LOG_LEVEL", "warn");
  int code = -1;
  const auto cl = parse({"--workers", "2"}, code);  // the flag wins
  ASSERT_TRUE(cl);
  EXPECT_EQ(cl->options.domain, 12u);
  EXPECT_EQ(cl->options.workers, 2u);
  EXPECT_EQ(cl->options.queue_capacity, 11u);
  EXPECT_EQ(cl->options.partitions, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(cl->options.max_timeout_ms, 9000u);
  EXPECT_EQ(cl->log_level, "warn");
}

TEST(CommandLine, BadValuesAreUsageErrors) {
  int code = -1;
  std::string error;
  EXPECT_FALSE(parse({"--queue", "0"}, code, &error));
  EXPECT_EQ(code, kExitUsage);
  EXPECT_THAT(error, HasSubstr("--queue"));
  EXPECT_FALSE(parse({"--log-level", "loud"}, code));
  EXPECT_EQ(code, kExitUsage);
  EXPECT_FALSE(parse({"--default-timeout-ms", "5000", "--max-timeout-ms", "10"}, code, &error));
  EXPECT_EQ(code, kExitUsage);
  EXPECT_THAT(error, HasSubstr("over --max-timeout-ms"));
  EXPECT_FALSE(parse({"--bogus"}, code));
  EXPECT_EQ(code, kExitUsage);
  EXPECT_FALSE(parse({"--help"}, code));
  EXPECT_EQ(code, kExitOk);
}

}  // namespace
}  // namespace rstar::server
