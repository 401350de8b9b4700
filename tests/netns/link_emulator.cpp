#include "link_emulator.hpp"

#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>
#include <exception>
#include <stdexcept>
#include <vector>

namespace rstar::netns {
namespace {

using Clock = std::chrono::steady_clock;

std::runtime_error sys_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

struct Frame {
  Clock::time_point due;
  std::vector<unsigned char> bytes;
};

}  // namespace

void run_in_netns(const std::string& ns, const std::function<void()>& fn) {
  std::exception_ptr failure;
  std::thread worker([&] {
    try {
      const std::string path = "/run/netns/" + ns;
      const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) throw sys_error("open " + path);
      const int rc = ::setns(fd, CLONE_NEWNET);
      ::close(fd);
      if (rc != 0) throw sys_error("setns into " + ns);
      fn();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  worker.join();
  if (failure) std::rethrow_exception(failure);
}

int open_tap_in(const std::string& ns, const std::string& name) {
  if (name.size() >= IFNAMSIZ) throw std::runtime_error("tap name too long: " + name);
  int tap = -1;
  run_in_netns(ns, [&] {
    const int fd = ::open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw sys_error("open /dev/net/tun in " + ns);
    ifreq ifr{};
    ifr.ifr_flags = IFF_TAP | IFF_NO_PI;
    std::memcpy(ifr.ifr_name, name.c_str(), name.size());
    if (::ioctl(fd, TUNSETIFF, &ifr) != 0) {
      const int e = errno;
      ::close(fd);
      errno = e;
      throw sys_error("TUNSETIFF " + name + " in " + ns);
    }
    tap = fd;
  });
  return tap;
}

LinkCounters LinkEmulator::Direction::snapshot() const {
  return {frames.load(), dropped.load(), overflow.load(), forwarded.load(), bytes.load()};
}

LinkEmulator::LinkEmulator(const std::string& ns_a, const std::string& tap_a,
                           const std::string& ns_b, const std::string& tap_b, LinkFaults faults,
                           std::uint64_t seed)
    : faults_(faults) {
  stop_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (stop_fd_ < 0) throw sys_error("eventfd");
  try {
    taps_[0] = open_tap_in(ns_a, tap_a);
    taps_[1] = open_tap_in(ns_b, tap_b);
  } catch (...) {
    for (int fd : taps_)
      if (fd >= 0) ::close(fd);
    ::close(stop_fd_);
    throw;
  }
  dirs_[0].in = taps_[0];
  dirs_[0].out = taps_[1];
  dirs_[1].in = taps_[1];
  dirs_[1].out = taps_[0];
  dirs_[0].thread = std::thread([this, seed] { forward(dirs_[0], seed); });
  dirs_[1].thread =
      std::thread([this, seed] { forward(dirs_[1], seed * 0x9E3779B97F4A7C15ULL + 1); });
}

LinkEmulator::~LinkEmulator() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto n = ::write(stop_fd_, &one, sizeof one);
  for (auto& d : dirs_)
    d.thread.join();
  for (int fd : taps_)
    ::close(fd);
  ::close(stop_fd_);
}

void LinkEmulator::set_faults(const LinkFaults& faults) {
  std::lock_guard lock(mutex_);
  faults_ = faults;
}

LinkFaults LinkEmulator::faults() const {
  std::lock_guard lock(mutex_);
  return faults_;
}

void LinkEmulator::forward(Direction& d, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::deque<Frame> queue;
  Clock::time_point last_due{};
  Clock::time_point wire_free{};
  std::vector<unsigned char> buffer(65'536 + 64);
  for (;;) {
    int timeout_ms = -1;
    if (!queue.empty()) {
      const auto wait = queue.front().due - Clock::now();
      // Round up so a frame is never sent early; a millisecond of late is within the jitter of a
      // loaded machine anyway.
      timeout_ms = static_cast<int>(std::max<std::int64_t>(
          0, (std::chrono::duration_cast<std::chrono::microseconds>(wait).count() + 999) / 1000));
    }
    pollfd fds[2] = {{d.in, POLLIN, 0}, {stop_fd_, POLLIN, 0}};
    if (::poll(fds, 2, timeout_ms) < 0 && errno != EINTR) return;
    if (fds[1].revents != 0) return;
    if ((fds[0].revents & POLLIN) != 0) {
      const LinkFaults f = faults();
      for (;;) {
        const ssize_t n = ::read(d.in, buffer.data(), buffer.size());
        if (n <= 0) break;  // EAGAIN: drained
        d.frames.fetch_add(1, std::memory_order_relaxed);
        if (f.loss > 0 && unit(random) < f.loss) {
          d.dropped.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        if (queue.size() >= kQueueLimit) {
          d.overflow.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        const auto now = Clock::now();
        auto delay = f.delay;
        if (f.jitter.count() > 0) {
          const double j = (unit(random) * 2 - 1) * static_cast<double>(f.jitter.count());
          delay = std::max(std::chrono::microseconds(0),
                           delay + std::chrono::microseconds(static_cast<std::int64_t>(j)));
        }
        Clock::time_point due = std::max(now + delay, last_due);
        if (f.rate_bits_per_s > 0) {
          // The frame leaves when the wire is free and takes its serialisation time.
          const auto serialise = std::chrono::nanoseconds(static_cast<std::int64_t>(
              static_cast<double>(n) * 8e9 / static_cast<double>(f.rate_bits_per_s)));
          wire_free = std::max(wire_free, now) + serialise;
          due = std::max(due, wire_free + delay);
        }
        last_due = due;
        queue.push_back({due, std::vector<unsigned char>(buffer.begin(), buffer.begin() + n)});
      }
    }
    const auto now = Clock::now();
    while (!queue.empty() && queue.front().due <= now) {
      const Frame& frame = queue.front();
      // A full egress queue or a device still down drops the frame, as a wire would.
      if (::write(d.out, frame.bytes.data(), frame.bytes.size()) > 0) {
        d.forwarded.fetch_add(1, std::memory_order_relaxed);
        d.bytes.fetch_add(frame.bytes.size(), std::memory_order_relaxed);
      }
      queue.pop_front();
    }
  }
}

}  // namespace rstar::netns
