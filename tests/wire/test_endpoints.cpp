// The typed endpoints the server and clients use, through the public headers only, on real
// Cyclone DDS over loopback: in one process, and across two processes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "rstar/wire/convert.hpp"
#include "rstar/wire/endpoints.hpp"
#include "wire_test_util.hpp"

extern char** environ;

namespace rstar::wire {
namespace {

using namespace std::chrono_literals;
using test::in_partition;
using test::kPatience;
using test::take_at_least;
using test::unique_partition;

constexpr std::uint32_t kDomain = 120;  // test_endpoints uses 120..139

TEST(Endpoints, PlanRequest501x501RoundTripsEveryField) {
  const auto where = in_partition(unique_partition());
  dds::Participant client_side(kDomain);
  dds::Participant server_side(kDomain);
  RequestWriter writer(client_side, where);
  RequestReader reader(server_side, where);
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));

  const PlanRequestMsg sent = test::full_request(501);
  writer.write(sent);
  std::vector<Received<PlanRequestMsg>> got;
  ASSERT_TRUE(take_at_least(server_side, reader, got, 1));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].problem.ok()) << got[0].problem.message;
  EXPECT_EQ(got[0].msg, sent);
  EXPECT_GT(got[0].source_time_ns, 0);
  // And it becomes a job for core, or is refused for where its random start / goal fall.
  const auto job = to_job(got[0].msg);
  if (!job) {
    EXPECT_THAT(job.problem().code,
                ::testing::AnyOf(StatusCode::start_invalid, StatusCode::goal_invalid))
        << job.problem().message;
  }
}

TEST(Endpoints, ZeroClientIdIsSentAsTheWriterGuid) {
  const auto where = in_partition(unique_partition());
  dds::Participant participant(kDomain + 1);
  RequestWriter writer(participant, where);
  RequestReader reader(participant, where);
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  PlanRequestMsg msg;
  msg.request_id = 5;
  msg.grid = MapRefMsg{"lab", 0};
  writer.write(msg);
  std::vector<Received<PlanRequestMsg>> got;
  ASSERT_TRUE(take_at_least(participant, reader, got, 1));
  EXPECT_EQ(got[0].msg.client_id, writer.guid());
  EXPECT_NE(writer.guid(), Guid{});
  EXPECT_EQ(std::get<MapRefMsg>(got[0].msg.grid).map_id, "lab");
}

TEST(Endpoints, ReplyReaderSeesOnlyItsOwnClientsReplies) {
  const auto where = in_partition(unique_partition());
  dds::Participant server(kDomain + 2);
  dds::Participant client(kDomain + 2);
  const Guid alice{1}, bob{2};
  EndpointOptions for_alice = where;
  for_alice.client_id = alice;
  EndpointOptions for_bob = where;
  for_bob.client_id = bob;
  ReplyWriter writer(server, where);
  ReplyReader alice_reader(client, for_alice);
  ReplyReader bob_reader(client, for_bob);
  ASSERT_TRUE(writer.wait_for_readers(2, kPatience));

  writer.write(test::full_reply(alice, 1, 3));
  writer.write(test::full_reply(bob, 2, 3));
  writer.write(test::full_reply(alice, 3, 3));
  // One writer's samples arrive in order: once alice has her second reply, bob's reply has been
  // through her reader's filter too.
  std::vector<Received<PlanReplyMsg>> for_a, for_b;
  ASSERT_TRUE(take_at_least(client, alice_reader, for_a, 2));
  ASSERT_TRUE(take_at_least(client, bob_reader, for_b, 1));
  alice_reader.take(for_a);
  ASSERT_EQ(for_a.size(), 2u);
  EXPECT_EQ(for_a[0].msg.request_id, 1u);
  EXPECT_EQ(for_a[1].msg.request_id, 3u);
  test::expect_same_reply(for_a[1].msg, test::full_reply(alice, 3, 3));
  ASSERT_EQ(for_b.size(), 1u);
  EXPECT_EQ(for_b[0].msg.request_id, 2u);
}

TEST(Endpoints, CancelsArrive) {
  const auto where = in_partition(unique_partition());
  dds::Participant participant(kDomain + 3);
  CancelWriter writer(participant, where);
  CancelReader reader(participant, where);
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  writer.write(CancelMsg{Guid{7}, 99});
  std::vector<Received<CancelMsg>> got;
  ASSERT_TRUE(take_at_least(participant, reader, got, 1));
  EXPECT_EQ(got[0].msg, (CancelMsg{Guid{7}, 99}));
  EXPECT_THROW(writer.dispose(CancelMsg{}), std::logic_error);
}

TEST(Endpoints, AListenerTakesSamplesAsTheyArriveUntilCleared) {
  const auto where = in_partition(unique_partition());
  dds::Participant participant(kDomain + 11);
  CancelWriter writer(participant, where);
  CancelReader reader(participant, where);
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::uint64_t> seen;
  std::atomic<int> calls{0};
  reader.set_listener([&] {
    ++calls;
    std::vector<Received<CancelMsg>> got;
    reader.take(got);  // from Cyclone's thread, inside the callback
    std::lock_guard lock(m);
    for (const auto& r : got)
      seen.push_back(r.msg.request_id);
    cv.notify_all();
  });
  for (std::uint64_t id = 1; id <= 20; ++id)
    writer.write(CancelMsg{Guid{3}, id});
  {
    std::unique_lock lock(m);
    ASSERT_TRUE(cv.wait_for(lock, kPatience, [&] { return seen.size() == 20; }));
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  }
  // Cleared: no call after clear_listener returns; the samples wait to be taken instead.
  reader.clear_listener();
  const int before = calls.load();
  writer.write(CancelMsg{Guid{3}, 21});
  std::vector<Received<CancelMsg>> got;
  ASSERT_TRUE(take_at_least(participant, reader, got, 1));
  EXPECT_EQ(got[0].msg.request_id, 21u);
  EXPECT_EQ(calls.load(), before);
  {
    std::lock_guard lock(m);
    EXPECT_EQ(seen.size(), 20u);
  }
}

TEST(Endpoints, AMatchListenerKnowsAWriterThatLeftRightAfterWriting) {
  const auto where = in_partition(unique_partition());
  dds::Participant server_side(kDomain + 12);
  dds::Participant client_side(kDomain + 12);
  CancelReader reader(server_side, where);
  std::mutex m;
  std::vector<MatchedWriter> learnt;
  reader.set_match_listener([&](const MatchedWriter& w) {
    std::lock_guard lock(m);
    learnt.push_back(w);
  });
  Guid writer_guid{};
  {
    CancelWriter writer(client_side, where);
    writer_guid = writer.guid();
    ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
    writer.write(CancelMsg{writer_guid, 5});
    ASSERT_TRUE(writer.wait_for_acks(kPatience));
  }  // deleted: discovery forgets it
  const auto give_up = std::chrono::steady_clock::now() + kPatience;
  while (reader.matched() != 0 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(10ms);  // polling a condition, not deciding by time
  ASSERT_EQ(reader.matched(), 0u);
  std::vector<Received<CancelMsg>> got;
  ASSERT_TRUE(take_at_least(server_side, reader, got, 1));
  ASSERT_EQ(got[0].msg.request_id, 5u);
  // Discovery no longer knows whose the sample is; what the listener learnt at match time does.
  EXPECT_EQ(reader.matched_writer_guid(got[0].publication), std::nullopt);
  std::lock_guard lock(m);
  ASSERT_EQ(learnt.size(), 1u);
  EXPECT_EQ(learnt[0].publication, got[0].publication);
  EXPECT_EQ(learnt[0].guid, writer_guid);
}

TEST(Endpoints, LateMapReaderGetsTheNewestVersionOfEachMap) {
  const auto where = in_partition(unique_partition());
  dds::Participant publisher_side(kDomain + 4);
  MapWriter writer(publisher_side, where);
  const MapMsg lab_v1{"lab", 1, test::random_grid(30, 20, 1)};
  const MapMsg lab_v2{"lab", 2, test::random_grid(40, 10, 2)};
  const MapMsg yard{"yard", 1, test::random_grid(5, 5, 3)};
  writer.write(lab_v1);
  writer.write(lab_v2);
  writer.write(yard);

  // A server that starts after the maps were published (transient-local, keep-last 1).
  dds::Participant server(kDomain + 4);
  MapReader reader(server, where);
  std::vector<Received<MapMsg>> got;
  ASSERT_TRUE(take_at_least(server, reader, got, 2));
  ASSERT_EQ(got.size(), 2u);
  std::sort(got.begin(), got.end(),
            [](const auto& a, const auto& b) { return a.msg.map_id < b.msg.map_id; });
  EXPECT_EQ(got[0].msg, lab_v2);
  EXPECT_EQ(got[1].msg, yard);
  EXPECT_TRUE(got[0].alive);
  EXPECT_TRUE(to_grid(got[0].msg.grid));

  // Withdrawn: the reader learns the key that went away.
  writer.dispose(yard);
  std::vector<Received<MapMsg>> gone;
  ASSERT_TRUE(take_at_least(server, reader, gone, 1));
  EXPECT_EQ(gone[0].msg.map_id, "yard");
  EXPECT_FALSE(gone[0].alive);
  EXPECT_TRUE(gone[0].problem.ok());
}

TEST(Endpoints, StatusGoesNotAliveWhenTheServerLeaves) {
  const auto where = in_partition(unique_partition());
  dds::Participant client(kDomain + 5);
  StatusReader reader(client, where);
  std::vector<Received<ServerStatusMsg>> got;
  {
    dds::Participant server(kDomain + 5);
    StatusWriter writer(server, where);
    ServerStatusMsg st{
        "srv-a",   "localhost",          1234, "0.1.0", 2, 0, 64, 0, 0, 0, 0, 0, 16'777'216,
        1'048'576, "rstar.server.srv-a", 0,    0,       0};
    writer.write(st);
    ASSERT_TRUE(take_at_least(client, reader, got, 1));
    EXPECT_EQ(got[0].msg, st);
    EXPECT_TRUE(got[0].alive);
    got.clear();
  }  // the server's writer goes away without disposing: its instance has no writers left
  ASSERT_TRUE(take_at_least(client, reader, got, 1));
  EXPECT_EQ(got[0].msg.server_id, "srv-a");
  EXPECT_FALSE(got[0].alive);
}

TEST(Endpoints, PartitionsKeepEndpointsApart) {
  const std::string base = unique_partition();
  dds::Participant participant(kDomain + 6);
  RequestWriter writer(participant, in_partition(base + "/a"));
  RequestReader elsewhere(participant, in_partition(base + "/b"));
  EXPECT_FALSE(writer.wait_for_readers(1, 200ms));  // a bounded negative check, not a sync
  RequestReader here(participant, in_partition(base + "/a"));
  EXPECT_TRUE(writer.wait_for_readers(1, kPatience));
  EXPECT_EQ(writer.matched(), 1u);
  EXPECT_EQ(elsewhere.matched(), 0u);
}

TEST(Endpoints, ServerLoopWakesOnRequestsAndOnShutdown) {
  const auto where = in_partition(unique_partition());
  dds::Participant participant(kDomain + 7);
  RequestReader requests(participant, where);
  RequestWriter client(participant, where);
  dds::GuardCondition shutdown(participant);
  dds::WaitSet waitset(participant);
  constexpr std::intptr_t kRequests = 1, kShutdown = 2;
  waitset.attach(requests.condition(), kRequests);
  waitset.attach(shutdown, kShutdown);
  ASSERT_TRUE(client.wait_for_readers(1, kPatience));

  PlanRequestMsg msg;
  msg.grid = MapRefMsg{"lab", 0};
  msg.request_id = 1;
  client.write(msg);
  std::size_t served = 0;
  std::thread stopper;
  for (bool running = true; running;) {
    const auto woken = waitset.wait(kPatience);
    if (woken.empty()) {
      ADD_FAILURE() << "nothing woke the loop";
      break;
    }
    for (const std::intptr_t token : woken) {
      if (token == kShutdown) running = false;
      if (token != kRequests) continue;
      std::vector<Received<PlanRequestMsg>> batch;
      served += requests.take(batch);
      // After the first request, another thread asks the loop to stop.
      if (!stopper.joinable()) stopper = std::thread([&] { shutdown.trigger(); });
    }
  }
  if (stopper.joinable()) stopper.join();
  EXPECT_EQ(served, 1u);
}

// Workers share one ReplyWriter; a client thread takes while they write (TSan watches).
TEST(Endpoints, ConcurrentWritersAndATakingThread) {
  const auto where = in_partition(unique_partition());
  dds::Participant server(kDomain + 9);
  dds::Participant client(kDomain + 9);
  ReplyWriter writer(server, where);
  ReplyReader reader(client, where);
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  constexpr int kWorkers = 4, kEach = 50;
  std::vector<Received<PlanReplyMsg>> got;
  std::thread taker([&] { take_at_least(client, reader, got, kWorkers * kEach); });
  std::vector<std::thread> workers;
  for (int w = 0; w < kWorkers; ++w) {
    workers.emplace_back([&, w] {
      for (int i = 0; i < kEach; ++i) {
        writer.write(test::full_reply(Guid{static_cast<std::uint8_t>(w)},
                                      static_cast<std::uint64_t>(i), 10));
      }
    });
  }
  for (auto& t : workers)
    t.join();
  taker.join();
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kWorkers * kEach));
  // Each worker's replies arrive complete and in its order.
  std::vector<std::uint64_t> next(kWorkers, 0);
  for (const auto& r : got) {
    const int w = r.msg.client_id[0];
    EXPECT_EQ(r.msg.request_id, next[w]++);
    EXPECT_EQ(r.msg.path.size(), 10u);
  }
}

// More requests than a reader holds (32) while the server takes none: the writes beyond the
// limit block for the reliability's max_blocking_time, then fail with DDS_RETCODE_TIMEOUT, so the
// client knows; every write that succeeded arrives, in order, once the server takes.
TEST(Endpoints, RequestsBeyondTheReaderLimitTimeOutAtTheWriter) {
  const auto where = in_partition(unique_partition());
  dds::Participant client(kDomain + 10);
  dds::Participant server(kDomain + 10);
  EndpointOptions impatient = where;
  impatient.qos = qos::plan_request();
  impatient.qos->reliable(20ms);  // the default blocks for 1 s
  RequestWriter writer(client, impatient);
  RequestReader reader(server, where);
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  std::uint64_t accepted = 0;
  int refused = 0;
  for (int i = 0; i < 36; ++i) {
    PlanRequestMsg msg;
    msg.request_id = accepted;
    msg.grid = test::random_grid(64, 64, static_cast<std::uint64_t>(i));
    try {
      writer.write(msg);
      ++accepted;
    } catch (const dds::Error& e) {
      EXPECT_EQ(e.code(), dds::Error::kTimeout) << e.what();
      ++refused;
    }
  }
  EXPECT_GE(accepted, 32u);
  EXPECT_GT(refused, 0);
  std::vector<Received<PlanRequestMsg>> got;
  ASSERT_TRUE(take_at_least(server, reader, got, accepted));
  reader.take(got);
  ASSERT_EQ(got.size(), accepted);
  for (std::uint64_t i = 0; i < accepted; ++i)
    EXPECT_EQ(got[i].msg.request_id, i);
}

// Two processes over real loopback UDP with the shipped configuration: the 501 x 501 request
// and a reply with every field set, each compared in full on the other side.
TEST(Endpoints, RoundTripWithAnotherProcess) {
  const std::string partition = unique_partition();
  const std::uint32_t domain = kDomain + 8;
  const std::string domain_arg = std::to_string(domain);
  const char* argv[] = {RSTAR_WIRE_ECHO_PEER, domain_arg.c_str(), partition.c_str(), nullptr};
  pid_t peer = 0;
  ASSERT_EQ(
      posix_spawn(&peer, RSTAR_WIRE_ECHO_PEER, nullptr, nullptr, const_cast<char**>(argv), environ),
      0);

  dds::Participant participant(domain);
  const PlanRequestMsg request = test::full_request(501);
  EndpointOptions mine = in_partition(partition);
  mine.client_id = request.client_id;
  ReplyReader replies(participant, mine);
  RequestWriter requests(participant, in_partition(partition));
  CancelWriter done(participant, in_partition(partition));
  bool peer_ok = requests.wait_for_readers(1, kPatience) && replies.wait_for_writers(1, kPatience);
  EXPECT_TRUE(peer_ok) << "the peer process never matched";
  if (peer_ok) {
    requests.write(request);
    std::vector<Received<PlanReplyMsg>> got;
    EXPECT_TRUE(take_at_least(participant, replies, got, 1));
    if (!got.empty()) {
      EXPECT_TRUE(got[0].problem.ok()) << got[0].problem.message;
      test::expect_same_reply(got[0].msg,
                              test::full_reply(request.client_id, request.request_id, 1002));
    }
    EXPECT_TRUE(done.wait_for_readers(1, kPatience));
    done.write(CancelMsg{request.client_id, request.request_id});
  }
  int status = 0;
  ASSERT_EQ(waitpid(peer, &status, 0), peer);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the peer saw a different request (3) or timed out";
}

}  // namespace
}  // namespace rstar::wire
