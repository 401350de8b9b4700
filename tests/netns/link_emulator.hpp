#pragma once
// A user-space network link between two network namespaces, standing in for `tc qdisc netem` on
// kernels that lack it: one TAP device in each namespace, and a thread per direction that forwards
// Ethernet frames from one to the other with seeded random loss, a delay with jitter (a timed
// FIFO queue: frames keep their order), and optionally a rate limit. Counters per direction.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <random>
#include <string>
#include <thread>

namespace rstar::netns {

/// What the link does to each frame. Loss is a probability in [0, 1]; jitter draws each frame's
/// delay uniformly from [delay - jitter, delay + jitter] (never below the previous frame's).
struct LinkFaults {
  double loss = 0;
  std::chrono::microseconds delay{0};
  std::chrono::microseconds jitter{0};
  std::uint64_t rate_bits_per_s = 0;  // 0 = as fast as the emulator forwards
};

/// One direction's counts since the link was made.
struct LinkCounters {
  std::uint64_t frames = 0;     // read from the ingress tap
  std::uint64_t dropped = 0;    // lost on purpose (the loss probability)
  std::uint64_t overflow = 0;   // dropped because the delay queue was full
  std::uint64_t forwarded = 0;  // written to the egress tap
  std::uint64_t bytes = 0;      // forwarded bytes
};

class LinkEmulator {
 public:
  /// Creates TAP `tap_a` in the namespace named `ns_a` (as `ip netns` names it) and `tap_b` in
  /// `ns_b`, and starts forwarding between them. Throws std::runtime_error with the reason when a
  /// device cannot be made. The devices disappear with the emulator.
  LinkEmulator(const std::string& ns_a, const std::string& tap_a, const std::string& ns_b,
               const std::string& tap_b, LinkFaults faults = {}, std::uint64_t seed = 1);
  ~LinkEmulator();
  LinkEmulator(const LinkEmulator&) = delete;
  LinkEmulator& operator=(const LinkEmulator&) = delete;

  /// Changes the faults for frames read from now on (both directions).
  void set_faults(const LinkFaults& faults);
  LinkFaults faults() const;

  /// Counts of the direction a → b and b → a.
  LinkCounters a_to_b() const { return dirs_[0].snapshot(); }
  LinkCounters b_to_a() const { return dirs_[1].snapshot(); }

  /// Frames at most held in one direction's delay queue (netem's default limit is 1000).
  static constexpr std::size_t kQueueLimit = 10'000;

 private:
  struct Direction {
    int in = -1;
    int out = -1;
    std::atomic<std::uint64_t> frames{0}, dropped{0}, overflow{0}, forwarded{0}, bytes{0};
    std::thread thread;
    LinkCounters snapshot() const;
  };
  void forward(Direction& d, std::uint64_t seed);

  mutable std::mutex mutex_;
  LinkFaults faults_;
  int stop_fd_ = -1;  // an eventfd: readable once the emulator is being destroyed
  int taps_[2] = {-1, -1};
  Direction dirs_[2];
};

/// Opens a TAP device `name` (no packet-information header) in the network namespace `ns`, from a
/// short-lived thread that enters the namespace, so the caller's thread stays where it is. The fd
/// stays bound to that namespace's device. Throws std::runtime_error with the reason.
int open_tap_in(const std::string& ns, const std::string& name);

/// Runs `fn` on a thread that has entered the network namespace `ns` (sockets it makes live
/// there); rethrows what `fn` throws.
void run_in_netns(const std::string& ns, const std::function<void()>& fn);

}  // namespace rstar::netns
