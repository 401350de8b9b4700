// The user-space link emulator on its own: UDP echoes from host c (behind the emulated link) to
// host a, with loss and delay set. The loss ratio the emulator counts, the echoes that come back
// and the shortest round trip are checked against the settings with wide margins (counts, and a
// lower bound on time that load cannot break).

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "netns_test_util.hpp"

namespace rstar::netns {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr std::uint16_t kPort = 9000;

sockaddr_in endpoint(const std::string& address, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  ::inet_pton(AF_INET, address.c_str(), &a.sin_addr);
  return a;
}

/// An echo server on address:kPort inside a namespace, until destroyed.
class Echo {
 public:
  Echo(const std::string& ns, const std::string& address) {
    run_in_netns(ns, [&] {
      fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
      const sockaddr_in a = endpoint(address, kPort);
      if (fd_ < 0 || ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0)
        throw std::runtime_error(std::string("echo socket: ") + std::strerror(errno));
    });
    thread_ = std::thread([this] {
      char buf[2048];
      while (!stop_.load()) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) continue;
        sockaddr_in from{};
        socklen_t len = sizeof from;
        const ssize_t n =
            ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n > 0)
          ::sendto(fd_, buf, static_cast<std::size_t>(n), 0, reinterpret_cast<sockaddr*>(&from),
                   len);
      }
    });
  }
  ~Echo() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  Echo(const Echo&) = delete;
  Echo& operator=(const Echo&) = delete;

 private:
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct Pings {
  int sent = 0;
  int echoed = 0;
  std::chrono::microseconds min_rtt{std::chrono::hours(1)};
};

/// Sends `count` datagrams (one every `gap`) from `ns` to address:kPort and counts the echoes
/// that come back within `linger` of the last send.
Pings ping(const std::string& ns, const std::string& address, int count,
           std::chrono::microseconds gap, std::chrono::milliseconds linger) {
  Pings r;
  run_in_netns(ns, [&] {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    const sockaddr_in to = endpoint(address, kPort);
    std::vector<Clock::time_point> sent_at(static_cast<std::size_t>(count));
    std::vector<bool> seen(static_cast<std::size_t>(count), false);
    auto receive = [&](int timeout_ms) {
      pollfd p{fd, POLLIN, 0};
      while (::poll(&p, 1, timeout_ms) > 0) {
        std::int32_t seq = -1;
        if (::recv(fd, &seq, sizeof seq, 0) == sizeof seq && seq >= 0 && seq < count &&
            !seen[static_cast<std::size_t>(seq)]) {
          seen[static_cast<std::size_t>(seq)] = true;
          ++r.echoed;
          r.min_rtt =
              std::min(r.min_rtt, std::chrono::duration_cast<std::chrono::microseconds>(
                                      Clock::now() - sent_at[static_cast<std::size_t>(seq)]));
        }
        timeout_ms = 0;
      }
    };
    for (std::int32_t seq = 0; seq < count; ++seq) {
      sent_at[static_cast<std::size_t>(seq)] = Clock::now();
      if (::sendto(fd, &seq, sizeof seq, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) ==
          sizeof seq)
        ++r.sent;
      const auto next = Clock::now() + gap;
      while (Clock::now() < next)
        receive(static_cast<int>(std::max<std::int64_t>(
            0,
            std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count())));
    }
    for (const auto until = Clock::now() + linger; Clock::now() < until;)
      receive(10);
    ::close(fd);
  });
  return r;
}

TEST(LinkEmulator, DropsAndDelaysRoughlyAsConfigured) {
  RSTAR_REQUIRE_NETNS();
  HostsOptions options;
  options.names = {"a", "c"};
  options.faulty = {"c"};
  options.force_emulator = true;  // this test is about the emulator, netem or not
  options.seed = 42;
  Hosts hosts(options);
  LinkEmulator* link = hosts.emulator("c");
  ASSERT_NE(link, nullptr);
  Echo echo(hosts.netns("a"), hosts.address("a"));

  // A clean link first: the echoes all come back (ARP resolved, the path works).
  const Pings clean = ping(hosts.netns("c"), hosts.address("a"), 50, 2ms, 1000ms);
  EXPECT_EQ(clean.sent, 50);
  EXPECT_GE(clean.echoed, 49);  // the first may wait on ARP

  // 20 % loss each way and 15 ms each way.
  LinkFaults faults;
  faults.loss = 0.20;
  faults.delay = 15ms;
  faults.jitter = 2ms;
  link->set_faults(faults);
  const LinkCounters up0 = link->b_to_a(), down0 = link->a_to_b();  // a = c's tap, b = switch
  const Pings lossy = ping(hosts.netns("c"), hosts.address("a"), 1000, 1ms, 2000ms);
  const LinkCounters up = link->b_to_a(), down = link->a_to_b();
  const auto frames = [](const LinkCounters& a, const LinkCounters& b) {
    return static_cast<double>(a.frames - b.frames);
  };
  const double c_to_switch_loss =
      static_cast<double>(down.dropped - down0.dropped) / frames(down, down0);
  const double switch_to_c_loss = static_cast<double>(up.dropped - up0.dropped) / frames(up, up0);
  const double echoed = static_cast<double>(lossy.echoed) / lossy.sent;
  std::printf(
      "link emulator: loss set 20 %% each way: counted %.1f %% (c -> switch, %.0f frames), %.1f %% "
      "(switch -> c); echoes back %.1f %% (expected %.1f %%); shortest round trip %.1f ms (set "
      "2 x 15 ms +- 2 ms)\n",
      100 * c_to_switch_loss, frames(down, down0), 100 * switch_to_c_loss, 100 * echoed,
      100 * 0.8 * 0.8, static_cast<double>(lossy.min_rtt.count()) / 1000.0);
  EXPECT_GE(frames(down, down0), 1000);
  EXPECT_NEAR(c_to_switch_loss, 0.20, 0.06);
  EXPECT_NEAR(switch_to_c_loss, 0.20, 0.08);
  EXPECT_NEAR(echoed, 0.64, 0.12);
  EXPECT_EQ(down.overflow, 0u);
  // The delay is a floor: no echo can come back sooner than both ways' delay less the jitter.
  EXPECT_GE(lossy.min_rtt, 2 * (faults.delay - faults.jitter));
}

}  // namespace
}  // namespace rstar::netns
