// The real rstar-server binary as a child process: SIGTERM with queued and running work, the
// worker count from --workers and from the CPU affinity, and the exit codes. Domains 165..169.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "first_cpu.hpp"
#include "rstar/server/server.hpp"
#include "server_test_util.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using rstar::test::ChildOptions;
using rstar::test::ChildProcess;
using test::kPatience;
using test::TestClient;
using wire::StatusCode;

constexpr std::uint32_t kDomain = 165;  // test_binary uses 165..169

/// rstar-server with these arguments; killed (SIGKILL) if the test leaves it running.
ChildProcess start_server(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {RSTAR_SERVER_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  return ChildProcess({.argv = argv});
}

/// Restricts the calling thread to the first CPU it may run on; false (with a failure) when it
/// cannot.
bool pin_to_one_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) {
    ADD_FAILURE() << "sched_getaffinity: " << std::strerror(errno);
    return false;
  }
  const cpu_set_t one = test::first_cpu_of(set);
  if (sched_setaffinity(0, sizeof one, &one) != 0) {
    ADD_FAILURE() << "sched_setaffinity: " << std::strerror(errno);
    return false;
  }
  return true;
}

/// start_server from a thread pinned to one CPU, so the child inherits that one-CPU affinity
/// mask; not started when the thread cannot be pinned.
ChildProcess start_pinned_server(const std::vector<std::string>& args) {
  std::optional<ChildProcess> child;
  std::thread spawner([&] {
    if (pin_to_one_cpu()) child.emplace(start_server(args));
  });
  spawner.join();
  return child ? std::move(*child) : ChildProcess(ChildOptions{});
}

/// The exit code, waiting at most kPatience; nullopt (with a failure) when it did not exit
/// normally in time.
std::optional<int> wait_exit(ChildProcess& server) {
  const auto status = server.wait_for(kPatience);
  if (!status) {
    ADD_FAILURE() << "rstar-server did not exit within the patience";
    return std::nullopt;
  }
  if (!status->exited()) {
    ADD_FAILURE() << "rstar-server ended by signal " << status->signal;
    return std::nullopt;
  }
  return status->code;
}

std::vector<std::string> base_args(std::uint32_t domain, const std::string& partition,
                                   const std::string& server_id) {
  return {"--domain", std::to_string(domain), "--partition", partition,     "--server-id",
          server_id,  "--status-period-ms",   "20",          "--log-level", "info"};
}

std::string server_id_for(const char* what) {
  return std::string("bin-") + what + "-" + std::to_string(::getpid());
}

TEST(Binary, SigtermAnswersEveryRequestExactlyOnceAndExitsZero) {
  const std::string partition = test::unique_partition();
  const std::string id = server_id_for("sigterm");
  auto args = base_args(kDomain, partition, id);
  args.insert(args.end(), {"--workers", "1", "--queue", "2", "--shutdown-grace-ms", "0"});
  auto server = start_server(args);
  ASSERT_TRUE(server.started()) << server.error();
  TestClient client(kDomain, partition);
  ASSERT_TRUE(client.connect());
  auto from_it = [&](auto pred) {
    return client.await_status(
        [&](const wire::ServerStatusMsg& s) { return s.server_id == id && pred(s); });
  };

  client.send(test::slow_request(1));  // runs
  ASSERT_TRUE(from_it([](const auto& s) { return s.in_flight == 1; }));
  client.send(test::slow_request(2));  // queued
  client.send(test::slow_request(3));  // queued
  ASSERT_TRUE(from_it([](const auto& s) { return s.queue_depth == 2; }));
  client.send(test::quick_request(4));  // busy
  client.send(test::quick_request(5));  // busy
  ASSERT_TRUE(client.await_replies(2));

  server.signal(SIGTERM);
  EXPECT_EQ(wait_exit(server), 0);
  ASSERT_TRUE(client.await_replies(5));
  EXPECT_EQ(client.reply_to(1)->status, StatusCode::shutting_down);  // stopped: grace 0
  EXPECT_THAT(client.reply_to(1)->message, ::testing::HasSubstr("planning stopped"));
  EXPECT_EQ(client.reply_to(2)->status, StatusCode::shutting_down);
  EXPECT_EQ(client.reply_to(3)->status, StatusCode::shutting_down);
  EXPECT_EQ(client.reply_to(4)->status, StatusCode::busy);
  EXPECT_EQ(client.reply_to(5)->status, StatusCode::busy);
  const auto counts = client.reply_counts();
  EXPECT_EQ(counts.size(), 5u);
  for (const auto& [request, n] : counts)
    EXPECT_EQ(n, 1) << "request " << request;
  for (const auto& r : client.replies())
    EXPECT_EQ(r.server_id, id);
  EXPECT_TRUE(client.await_status_gone(id));  // disposed on the way out
}

TEST(Binary, SigintLetsTheRunningRequestFinish) {
  const std::string partition = test::unique_partition();
  const std::string id = server_id_for("sigint");
  auto args = base_args(kDomain + 1, partition, id);
  // A grace far longer than the search, even under a sanitizer on a loaded machine: the test is
  // that a running request is let finish, not how long the default grace is.
  args.insert(args.end(), {"--workers", "1", "--shutdown-grace-ms", "25000"});
  auto server = start_server(args);
  ASSERT_TRUE(server.started()) << server.error();
  TestClient client(kDomain + 1, partition);
  ASSERT_TRUE(client.connect());
  static const wire::OccupancyGridMsg grid = wire::to_occupancy(test::walled_goal_grid(1024));
  core::Query q;
  q.start = {1, 1};
  q.goal = {1021, 1021};
  q.algorithm = core::Algorithm::astar;
  client.send(wire::to_request(q, grid, 1, 60'000));
  ASSERT_TRUE(client.await_status([&](const wire::ServerStatusMsg& s) {
    return s.server_id == id && s.in_flight + s.served > 0;
  }));
  server.signal(SIGINT);
  EXPECT_EQ(wait_exit(server), 0);
  const auto reply = client.reply_to(1);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->status, StatusCode::no_path) << reply->message;
  EXPECT_EQ(client.reply_counts().at(1), 1);
}

TEST(Binary, WorkersFollowTheFlag) {
  const std::string partition = test::unique_partition();
  const std::string id = server_id_for("workers");
  auto args = base_args(kDomain + 2, partition, id);
  args.insert(args.end(), {"--workers", "3"});
  auto server = start_server(args);
  ASSERT_TRUE(server.started()) << server.error();
  TestClient client(kDomain + 2, partition);
  const auto status =
      client.await_status([&](const wire::ServerStatusMsg& s) { return s.server_id == id; });
  ASSERT_TRUE(status);
  EXPECT_EQ(status->workers, 3u);
  server.signal(SIGTERM);
  EXPECT_EQ(wait_exit(server), 0);
}

TEST(Binary, WorkersDefaultToTheUsableCoresAndFollowTheCpuAffinity) {
  const std::string partition = test::unique_partition();
  const std::string pinned_id = server_id_for("pinned");
  const std::string free_id = server_id_for("free");
  auto pinned = start_pinned_server(base_args(kDomain + 3, partition, pinned_id));
  auto free = start_server(base_args(kDomain + 3, partition, free_id));
  ASSERT_TRUE(pinned.started()) << pinned.error();
  ASSERT_TRUE(free.started()) << free.error();
  TestClient client(kDomain + 3, partition);
  const auto one =
      client.await_status([&](const wire::ServerStatusMsg& s) { return s.server_id == pinned_id; });
  const auto all =
      client.await_status([&](const wire::ServerStatusMsg& s) { return s.server_id == free_id; });
  ASSERT_TRUE(one);
  ASSERT_TRUE(all);
  EXPECT_EQ(one->workers, 1u);
  EXPECT_EQ(all->workers, usable_cores());  // same machine, same cgroup as this test
  pinned.signal(SIGTERM);
  free.signal(SIGTERM);
  EXPECT_EQ(wait_exit(pinned), 0);
  EXPECT_EQ(wait_exit(free), 0);
}

TEST(Binary, ABadOptionExitsWithTheUsageCode) {
  auto server = start_server({"--queue", "0"});
  ASSERT_TRUE(server.started()) << server.error();
  EXPECT_EQ(wait_exit(server), 2);
}

}  // namespace
}  // namespace rstar::server
