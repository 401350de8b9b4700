// What DDS Security keeps off the wire: an rstar-server and an rstar-client plan an inline grid in
// a network namespace this test creates (so the only traffic on its loopback is theirs), while an
// AF_PACKET socket on that loopback records every packet. The grid has a row whose occupancy
// bytes form a distinctive 64-byte pattern. Without security the pattern must be found (so the
// check can fail); with the governance of make-dev-pki.sh (payloads and submessages encrypted) it
// must not be. Needs root (CAP_SYS_ADMIN for the namespace, CAP_NET_RAW for the socket): CI runs
// as root; elsewhere, with CI unset, the tests skip with a message.
//
// dds-domains-netns: 230, 231 (the namespace is this test's own: nothing else is on its loopback)

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <poll.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "security_test_util.hpp"

namespace rstar::test {
namespace {

constexpr int kWidth = 64;

/// One row of the map: cell x is blocked when bit x of a fixed pseudo-random sequence is set.
std::string pattern_row() {
  std::string row;
  std::uint32_t state = 0x2545F491u;
  for (int x = 0; x < kWidth; ++x) {
    state = state * 1664525u + 1013904223u;
    row += (state >> 28) & 1u ? '@' : '.';
  }
  return row;
}

/// The map: three free rows (the path runs along the first) and the pattern row.
std::string map_text() {
  const std::string free(kWidth, '.');
  return "type octile\nheight 4\nwidth " + std::to_string(kWidth) + "\nmap\n" + free + "\n" + free +
         "\n" + free + "\n" + pattern_row() + "\n";
}

/// The pattern row as its occupancy bytes on the wire (100 blocked, 0 free).
std::string pattern_bytes() {
  std::string bytes;
  for (char c : pattern_row())
    bytes += c == '@' ? static_cast<char>(100) : '\0';
  return bytes;
}

/// What one planning exchange in a fresh network namespace put on the wire.
struct Capture {
  /// Why the namespace or the capture could not be set up (empty when they were).
  std::string setup_error;
  /// errno of that failure, for telling "not permitted" from other failures.
  int setup_errno = 0;
  std::optional<int> client_exit;
  std::string client_out, client_err, server_err;
  std::string wire;  ///< every captured packet, back to back
  std::size_t packets = 0;
};

void drain(int fd, Capture& c) {
  std::vector<char> buffer(1 << 16);
  for (;;) {
    const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), MSG_DONTWAIT);
    if (n <= 0) return;
    c.wire.append(buffer.data(), static_cast<std::size_t>(n));
    ++c.packets;
  }
}

/// Runs in its own thread: that thread moves to a new network namespace, and the server and
/// client it starts inherit it.
void capture_in_new_netns(const fs::path& scratch, std::uint32_t domain,
                          const std::optional<fs::path>& pki, Capture& c) {
  const auto fail = [&](const std::string& what) {
    c.setup_errno = errno;
    c.setup_error = what + ": " + std::strerror(errno);
  };
  if (::unshare(CLONE_NEWNET) != 0) return fail("unshare(CLONE_NEWNET)");

  const int ctl = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (ctl < 0) return fail("socket(AF_INET)");
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  const bool up = ::ioctl(ctl, SIOCGIFFLAGS, &ifr) == 0 &&
                  (ifr.ifr_flags |= IFF_UP | IFF_RUNNING, ::ioctl(ctl, SIOCSIFFLAGS, &ifr) == 0);
  ::close(ctl);
  if (!up) return fail("ip link set lo up (SIOCSIFFLAGS)");

  const int raw = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
  if (raw < 0) return fail("socket(AF_PACKET, SOCK_RAW)");
  const int rcvbuf = 16 << 20;
  (void)::setsockopt(raw, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf);
  sockaddr_ll at{};
  at.sll_family = AF_PACKET;
  at.sll_protocol = htons(ETH_P_ALL);
  at.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
  if (::bind(raw, reinterpret_cast<const sockaddr*>(&at), sizeof at) != 0) {
    fail("bind(AF_PACKET, lo)");
    ::close(raw);
    return;
  }

  const fs::path map = scratch / "pattern.map";
  write_text(map, map_text());
  const std::string d = std::to_string(domain);
  const std::string partition = unique_partition();
  std::vector<std::string> server_args = {RSTAR_SERVER_BINARY, "--domain",  d,  "--partition",
                                          partition,           "--workers", "1"};
  std::vector<std::string> client_args = {RSTAR_CLIENT_BINARY, "plan",    "--domain", d,
                                          "--partition",       partition, "--map",    map.string(),
                                          "--start",           "0,0",     "--goal",   "63,0",
                                          "--server-wait-ms",  "30000",   "--format", "json"};
  if (pki) {
    server_args.insert(server_args.end(), {"--security", (*pki / "server").string()});
    client_args.insert(client_args.end(), {"--security", (*pki / "client").string()});
  }
  try {
    ChildProcess server = start_child(server_args, scratch / "server.out", scratch / "server.err");
    ChildProcess client = start_child(client_args, scratch / "client.out", scratch / "client.err");
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    pollfd p{raw, POLLIN, 0};
    while (!client.poll() && std::chrono::steady_clock::now() < deadline) {
      (void)::poll(&p, 1, 50);
      drain(raw, c);
    }
    if (const auto status = client.wait_for(1ms)) c.client_exit = status->shell_code();
    // The server's last words (its status disposed, its goodbyes) are on the wire too.
    server.signal(SIGTERM);
    while (!server.poll() && std::chrono::steady_clock::now() < deadline) {
      (void)::poll(&p, 1, 50);
      drain(raw, c);
    }
    drain(raw, c);
    c.client_out = client.out();
    c.client_err = client.err();
    c.server_err = server.err();
  } catch (const std::exception& e) {
    c.setup_error = e.what();
  }
  ::close(raw);
}

Capture capture(const fs::path& scratch, std::uint32_t domain, const std::optional<fs::path>& pki) {
  Capture c;
  std::thread t([&] { capture_in_new_netns(scratch, domain, pki, c); });
  t.join();
  return c;
}

/// Why the capture could not run, and whether that is a reason to skip: only a missing
/// privilege, and only outside CI.
struct NotRun {
  bool skip = false;
  std::string why;
};
std::optional<NotRun> not_run(const Capture& c) {
  if (c.setup_error.empty()) return std::nullopt;
  const bool not_permitted = c.setup_errno == EPERM || c.setup_errno == EACCES;
  if (not_permitted && std::getenv("CI") == nullptr) {
    return NotRun{true, "needs root (a network namespace and a raw socket): " + c.setup_error};
  }
  return NotRun{false, "cannot set up the capture: " + c.setup_error};
}

// Skips or fails the test when the capture could not run.
#define RSTAR_REQUIRE_CAPTURE(c)                       \
  if (const auto not_run_ = not_run(c); not_run_) {    \
    if (not_run_->skip) GTEST_SKIP() << not_run_->why; \
    FAIL() << not_run_->why;                           \
  }

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(WireCapture, WithoutSecurityTheGridCrossesTheWireInClearText) {
  TempDir dir;
  const Capture c = capture(dir.path(), 231, std::nullopt);
  RSTAR_REQUIRE_CAPTURE(c);
  ASSERT_EQ(c.client_exit, 0) << c.client_err << "\nserver: " << c.server_err;
  EXPECT_NE(c.client_out.find("\"status\": \"ok\""), std::string::npos) << c.client_out;
  EXPECT_GT(c.packets, 0u);
  std::cout << "captured " << c.packets << " packets, " << c.wire.size() << " bytes\n";
  EXPECT_TRUE(contains(c.wire, pattern_bytes()))
      << c.packets << " packets, " << c.wire.size() << " bytes captured; the check that "
      << "security must pass finds nothing even in clear text";
}

TEST(WireCapture, WithSecurityNoGridCrossesTheWireInClearText) {
  TempDir dir;
  const fs::path pki = dir.path() / "pki";
  ASSERT_TRUE(make_pki(pki, dir.path()));
  const Capture c = capture(dir.path(), 230, pki);
  RSTAR_REQUIRE_CAPTURE(c);
  ASSERT_EQ(c.client_exit, 0) << c.client_err << "\nserver: " << c.server_err;
  EXPECT_NE(c.client_out.find("\"status\": \"ok\""), std::string::npos) << c.client_out;
  EXPECT_GT(c.packets, 0u);
  std::cout << "captured " << c.packets << " packets, " << c.wire.size() << " bytes\n";
  EXPECT_FALSE(contains(c.wire, pattern_bytes()))
      << "the grid's occupancy bytes are in clear text in the " << c.packets << " packets";
}

}  // namespace
}  // namespace rstar::test
