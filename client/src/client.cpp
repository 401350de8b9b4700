#include "rstar/client/client.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <utility>

#include "convert.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/security.hpp"

namespace rstar::client {

struct Participant::Impl {
  Impl(std::uint32_t domain, const std::filesystem::path& security_dir)
      : participant(wire::make_participant(domain, {security_dir, {}})) {}
  wire::dds::Participant participant;
};

Participant::Participant(std::uint32_t domain, const std::filesystem::path& security_dir)
    : impl_(std::make_shared<Impl>(domain, security_dir)) {}

std::uint32_t Participant::domain() const {
  return impl_->participant.domain_id();
}

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

/// While requests wait for a server, the dispatcher looks for one this often (matching is not
/// an event the endpoints report).
constexpr auto kDiscoveryPoll = 10ms;
/// The dispatcher's wait when nothing is due; it wakes earlier on replies, statuses and new work.
constexpr auto kIdleWait = 1s;
constexpr std::size_t kTakeBatch = 64;
/// Longer timeouts are cut to this, so that deadlines stay far from the clock's limits.
constexpr std::chrono::milliseconds kLongestTimeout = std::chrono::hours(24 * 365);
constexpr std::intptr_t kStatusToken = 2;
constexpr std::intptr_t kWakeToken = 3;

struct Pending {
  std::promise<Result> promise;
  Clock::time_point submitted;
  Clock::time_point deadline;
  /// Written to DDS (or being written). A request expires as lost once sent, no_server before.
  bool sent = false;
  /// The message, while no server is matched yet.
  std::optional<wire::PlanRequestMsg> unsent;
  /// What was asked, for the telemetry of a request refused before any search.
  std::uint64_t seed = 0;
  double weight = 0;
};

/// A server refuses an invalid request before planning and sends empty telemetry; core::Engine
/// reports the seed and weight asked for. The client reports them as Engine does.
bool refused_before_search(Status s) {
  return s == Status::start_invalid || s == Status::goal_invalid || s == Status::invalid_params;
}

std::chrono::microseconds since(Clock::time_point start, Clock::time_point now) {
  return std::chrono::duration_cast<std::chrono::microseconds>(now - start);
}

std::future<Result> ready(Result result) {
  std::promise<Result> promise;
  promise.set_value(std::move(result));
  return promise.get_future();
}

std::string millis_text(std::chrono::milliseconds ms) {
  return std::to_string(ms.count()) + " ms";
}

}  // namespace

struct Client::Impl {
  Impl(Participant shared, ClientOptions opts)
      : participant(std::move(shared)),
        options(std::move(opts)),
        requests(dds(), where()),
        id(requests.guid()),
        replies(dds(), replies_for(id)),
        cancels(dds(), where()),
        statuses(dds(), where()),
        maps(dds(), where()),
        wake(dds()),
        waitset(dds()) {
    // Replies are completed from Cyclone's receive thread as they arrive: the waiting call wakes
    // one thread hand-off sooner than through the dispatcher. Set in the body, when every member
    // the callback touches exists. The dispatcher still takes any it finds on its rounds.
    waitset.attach(statuses.condition(), kStatusToken);
    waitset.attach(wake, kWakeToken);
    replies.set_listener([this] { take_replies(); });
    dispatcher = std::thread([this] { dispatch(); });
  }

  ~Impl() {
    replies.clear_listener();  // waits for a callback in progress; none starts after
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    wake.trigger();
    dispatcher.join();
    std::unordered_map<std::uint64_t, Pending> left;
    {
      std::lock_guard lock(mutex);
      left.swap(pending);
      deadlines.clear();
    }
    const auto now = Clock::now();
    for (auto& [request_id, p] : left) {
      if (p.sent) send_cancel(request_id);
      Result r;
      r.status = Status::cancelled;
      r.message = "the client was destroyed before the reply came";
      r.request_id = request_id;
      r.latency = since(p.submitted, now);
      p.promise.set_value(std::move(r));
    }
  }

  const wire::dds::Participant& dds() const { return participant.impl_->participant; }

  wire::EndpointOptions where() const {
    wire::EndpointOptions o;
    o.partitions = options.partitions;
    return o;
  }
  wire::EndpointOptions replies_for(const wire::Guid& client) const {
    wire::EndpointOptions o = where();
    o.client_id = client;
    return o;
  }

  bool has_server() const { return requests.matched() > 0 && replies.matched() > 0; }

  // ---- Submitting -----------------------------------------------------------------------------

  std::future<Result> submit(const Request& request, std::chrono::milliseconds timeout) {
    const auto submitted = Clock::now();
    if (timeout.count() < 0) throw std::invalid_argument("negative timeout");
    timeout = std::min(timeout, kLongestTimeout);
    if (request.planning_timeout.count() < 0) {
      throw std::invalid_argument("negative planning timeout");
    }
    const auto planning_ms = static_cast<std::uint32_t>(std::min<std::int64_t>(
        request.planning_timeout.count(), std::numeric_limits<std::uint32_t>::max()));
    if (const detail::Refusal refusal = detail::check_sendable(request.grid);
        refusal.status != Status::ok) {
      Result r;
      r.status = refusal.status;
      r.message = refusal.message;
      r.request_id = request.id;
      r.latency = since(submitted, Clock::now());
      return ready(std::move(r));
    }
    // Throws std::invalid_argument for a cost model the wire cannot carry.
    wire::PlanRequestMsg msg =
        wire::to_request(request.query, detail::to_wire_grid(request.grid), 0, planning_ms);
    msg.client_id = id;

    const bool send_now = has_server();
    Pending p;
    p.submitted = submitted;
    p.deadline = submitted + timeout;
    p.sent = send_now;
    p.seed = request.query.seed;
    p.weight = request.query.weight;
    std::future<Result> future = p.promise.get_future();
    bool need_wake = false;
    {
      std::lock_guard lock(mutex);
      if (stopping) throw std::logic_error("plan on a client being destroyed");
      std::uint64_t request_id = request.id;
      if (request_id != 0) {
        if (pending.contains(request_id)) {
          throw std::invalid_argument("request id " + std::to_string(request_id) +
                                      " is already in flight");
        }
      } else {
        do {
          request_id = next_id.fetch_add(1, std::memory_order_relaxed);
        } while (pending.contains(request_id));
      }
      msg.request_id = request_id;
      if (!send_now) {
        p.unsent = std::move(msg);
        ++unsent;
        need_wake = true;
      }
      need_wake = need_wake || p.deadline < planned_wake;
      deadlines.emplace(p.deadline, request_id);
      pending.emplace(request_id, std::move(p));
    }
    if (need_wake) wake.trigger();
    if (send_now) send(msg);
    return future;
  }

  /// Writes a registered request; a write DDS refuses completes it at once.
  void send(const wire::PlanRequestMsg& msg) {
    try {
      requests.write(msg);
    } catch (const wire::dds::Error& e) {
      if (e.code() == wire::dds::Error::kTimeout) {
        fail(msg.request_id, Status::busy,
             "the servers' request queues are full (the write timed out): retry later");
      } else {
        fail(msg.request_id, Status::internal, std::string("sending the request: ") + e.what());
      }
    } catch (const std::length_error& e) {
      fail(msg.request_id, Status::grid_too_large, e.what());
    } catch (const std::exception& e) {
      fail(msg.request_id, Status::internal, std::string("sending the request: ") + e.what());
    }
  }

  void cancel(std::uint64_t request_id) {
    std::optional<Pending> unsent_entry;
    {
      std::lock_guard lock(mutex);
      const auto it = pending.find(request_id);
      if (it == pending.end()) return;
      if (!it->second.sent) {
        // Nothing went out: end it here, as a server would.
        unsent_entry = std::move(it->second);
        pending.erase(it);
        deadlines.erase({unsent_entry->deadline, request_id});
        --unsent;
      }
    }
    if (!unsent_entry) {
      send_cancel(request_id);
      return;
    }
    Result r;
    r.status = Status::cancelled;
    r.message = "cancelled before a server was reachable";
    r.request_id = request_id;
    r.latency = since(unsent_entry->submitted, Clock::now());
    unsent_entry->promise.set_value(std::move(r));
  }

  void send_cancel(std::uint64_t request_id) noexcept {
    try {
      cancels.write(wire::CancelMsg{id, request_id});
    } catch (...) {
      // Best effort: the server's own deadline ends the request anyway.
    }
  }

  // ---- Completing -------------------------------------------------------------------------------

  /// Removes the request and returns its entry, or nullopt when it is not in flight.
  std::optional<Pending> take_pending(std::uint64_t request_id) {
    std::lock_guard lock(mutex);
    const auto it = pending.find(request_id);
    if (it == pending.end()) return std::nullopt;
    Pending p = std::move(it->second);
    pending.erase(it);
    deadlines.erase({p.deadline, request_id});
    if (p.unsent) --unsent;
    return p;
  }

  bool complete(std::uint64_t request_id, Result&& r, Clock::time_point now) {
    std::optional<Pending> p = take_pending(request_id);
    if (!p) return false;
    r.request_id = request_id;
    r.latency = since(p->submitted, now);
    if (refused_before_search(r.status)) {
      r.telemetry.seed = p->seed;
      r.telemetry.weight = p->weight;
    }
    p->promise.set_value(std::move(r));
    return true;
  }

  void fail(std::uint64_t request_id, Status status, std::string message) {
    Result r;
    r.status = status;
    r.message = std::move(message);
    complete(request_id, std::move(r), Clock::now());
  }

  // ---- The dispatch thread ----------------------------------------------------------------------

  void dispatch() {
    std::vector<std::intptr_t> triggered(3);
    for (;;) {
      try {
        wake.clear();
        take_replies();
        take_statuses();
        expire(Clock::now());
        flush_unsent();
        Clock::time_point wake_at;
        {
          std::lock_guard lock(mutex);
          if (stopping) return;
          const auto now = Clock::now();
          wake_at = deadlines.empty() ? now + kIdleWait : deadlines.begin()->first;
          if (unsent > 0) wake_at = std::min(wake_at, now + kDiscoveryPoll);
          planned_wake = wake_at;
        }
        const auto wait = std::max(Clock::duration::zero(), wake_at - Clock::now());
        waitset.wait(triggered, wait);
      } catch (...) {
        // A DDS failure here is not the callers' to see; back off and carry on.
        std::unique_lock lock(mutex);
        if (stopping) return;
        stop_changed.wait_for(lock, kDiscoveryPoll, [this] { return stopping; });
      }
    }
  }

  void take_replies() {
    std::vector<wire::Received<wire::PlanReplyMsg>> got;
    while (replies.take(got, kTakeBatch) > 0) {
      const auto now = Clock::now();
      for (auto& reply : got) {
        const std::uint64_t request_id = reply.msg.request_id;
        Result r;
        if (reply.problem.ok()) {
          r = detail::to_result(std::move(reply.msg));
        } else {
          r.status = Status::internal;
          r.message = "the reply could not be read: " + reply.problem.message;
          r.server_id = reply.msg.server_id;
        }
        if (!complete(request_id, std::move(r), now)) {
          dropped.fetch_add(1, std::memory_order_relaxed);
        }
      }
      got.clear();
    }
  }

  void take_statuses() {
    std::vector<wire::Received<wire::ServerStatusMsg>> got;
    while (statuses.take(got, kTakeBatch) > 0) {
      {
        std::lock_guard lock(mutex);
        for (const auto& s : got) {
          if (!s.alive) {
            servers.erase(s.msg.server_id);
          } else if (s.problem.ok()) {
            servers[s.msg.server_id] = detail::to_server_info(s.msg, s.source_time_ns);
          }
        }
      }
      servers_changed.notify_all();
      got.clear();
    }
  }

  void expire(Clock::time_point now) {
    std::vector<std::pair<std::uint64_t, Pending>> due;
    {
      std::lock_guard lock(mutex);
      while (!deadlines.empty() && deadlines.begin()->first <= now) {
        const std::uint64_t request_id = deadlines.begin()->second;
        deadlines.erase(deadlines.begin());
        const auto it = pending.find(request_id);
        if (it == pending.end()) continue;
        if (it->second.unsent) --unsent;
        due.emplace_back(request_id, std::move(it->second));
        pending.erase(it);
      }
    }
    for (auto& [request_id, p] : due) {
      const auto waited =
          std::chrono::duration_cast<std::chrono::milliseconds>(p.deadline - p.submitted);
      Result r;
      r.request_id = request_id;
      r.latency = since(p.submitted, now);
      if (p.sent) {
        send_cancel(request_id);
        r.status = Status::lost;
        r.message = "no reply within " + millis_text(waited);
      } else {
        r.status = Status::no_server;
        r.message = "no rstar server reachable within " + millis_text(waited) + " on domain " +
                    std::to_string(dds().domain_id()) + partitions_text();
      }
      p.promise.set_value(std::move(r));
    }
  }

  void flush_unsent() {
    if (!has_server()) return;
    std::vector<wire::PlanRequestMsg> now_sendable;
    {
      std::lock_guard lock(mutex);
      if (unsent == 0) return;
      for (auto& [request_id, p] : pending) {
        if (!p.unsent) continue;
        now_sendable.push_back(std::move(*p.unsent));
        p.unsent.reset();
        p.sent = true;
      }
      unsent = 0;
    }
    for (const auto& msg : now_sendable)
      send(msg);
  }

  std::string partitions_text() const {
    if (options.partitions.empty()) return " (default partition)";
    std::string text = " (partitions";
    for (const auto& p : options.partitions)
      text += " '" + p + "'";
    return text + ")";
  }

  // Declaration order is construction order: the participant outlives every entity, and the
  // dispatcher starts last.
  Participant participant;
  ClientOptions options;
  wire::RequestWriter requests;
  wire::Guid id;  ///< this client's id: its request writer's GUID
  wire::ReplyReader replies;
  wire::CancelWriter cancels;
  wire::StatusReader statuses;
  wire::MapWriter maps;
  wire::dds::GuardCondition wake;
  wire::dds::WaitSet waitset;

  mutable std::mutex mutex;
  std::condition_variable servers_changed;
  std::condition_variable stop_changed;
  std::unordered_map<std::uint64_t, Pending> pending;
  std::set<std::pair<Clock::time_point, std::uint64_t>> deadlines;
  std::size_t unsent = 0;
  /// When the dispatcher means to wake next: a request due earlier must wake it.
  Clock::time_point planned_wake = Clock::time_point::min();
  std::map<std::string, ServerInfo> servers;
  bool stopping = false;
  std::atomic<std::uint64_t> next_id{1};
  std::atomic<std::uint64_t> dropped{0};

  std::thread dispatcher;
};

// options is copied, not moved: the arguments' evaluation order is unspecified.
Client::Client(ClientOptions options)
    : Client(Participant(options.domain, options.security_dir), options) {}

Client::Client(Participant participant, ClientOptions options)
    : impl_(std::make_unique<Impl>(std::move(participant), std::move(options))) {}

Client::~Client() = default;

Result Client::plan(const Request& request, std::chrono::milliseconds timeout) {
  return impl_->submit(request, timeout).get();
}

Result Client::plan(const Request& request) {
  return plan(request, impl_->options.default_timeout);
}

std::future<Result> Client::plan_async(Request request, std::chrono::milliseconds timeout) {
  return impl_->submit(request, timeout);
}

std::future<Result> Client::plan_async(Request request) {
  return plan_async(std::move(request), impl_->options.default_timeout);
}

std::uint64_t Client::new_request_id() {
  return impl_->next_id.fetch_add(1, std::memory_order_relaxed);
}

void Client::cancel(std::uint64_t request_id) {
  impl_->cancel(request_id);
}

void Client::publish_map(const std::string& id, std::uint32_t version, const core::Grid& grid) {
  publish_map(id, version, to_occupancy(grid));
}

void Client::publish_map(const std::string& id, std::uint32_t version, const OccupancyGrid& grid) {
  if (id.empty() || id.size() > wire::kMaxIdLength) {
    throw std::invalid_argument("map id must have 1.." + std::to_string(wire::kMaxIdLength) +
                                " characters");
  }
  if (version == 0) throw std::invalid_argument("map version must be >= 1");
  if (const detail::Refusal refusal = detail::check_sendable(grid); refusal.status != Status::ok) {
    throw std::invalid_argument("map '" + id + "': " + refusal.message);
  }
  impl_->maps.write(wire::MapMsg{id, version, detail::to_wire(grid)});
}

void Client::withdraw_map(const std::string& id) {
  wire::MapMsg key;
  key.map_id = id;
  impl_->maps.dispose(key);
  // Disposed but registered, the instance would still take one of the topic's 64 instances in
  // this writer and in every server's reader: after 64 maps no new one would arrive.
  impl_->maps.unregister(key);
}

bool Client::wait_for_server(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  if (!impl_->requests.wait_for_readers(1, timeout)) return false;
  const auto left = std::max(Clock::duration::zero(), deadline - Clock::now());
  return impl_->replies.wait_for_writers(1, left);
}

std::size_t Client::matched_servers() const {
  return std::min(impl_->requests.matched(), impl_->replies.matched());
}

std::vector<ServerInfo> Client::servers(std::chrono::milliseconds settle) {
  const auto deadline = Clock::now() + settle;
  std::unique_lock lock(impl_->mutex);
  for (;;) {
    const std::size_t listed = impl_->servers.size();
    if (listed > 0 && listed >= matched_servers()) break;
    const auto now = Clock::now();
    if (now >= deadline) break;
    // Statuses wake this; matching does not, so look again shortly.
    impl_->servers_changed.wait_until(lock, std::min(deadline, now + kDiscoveryPoll));
  }
  std::vector<ServerInfo> out;
  out.reserve(impl_->servers.size());
  for (const auto& [server_id, info] : impl_->servers)
    out.push_back(info);
  return out;
}

std::size_t Client::pending() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->pending.size();
}

std::uint64_t Client::dropped_replies() const {
  return impl_->dropped.load(std::memory_order_relaxed);
}

std::uint32_t Client::domain() const {
  return impl_->dds().domain_id();
}

}  // namespace rstar::client
