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
#include "rstar/wire/allocator.hpp"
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
/// With several servers matched on the common partitions and no status seen yet, a request waits
/// this long for one before it goes to all of them (servers older than scale-out publish none;
/// a status normally arrives within milliseconds of discovery, seconds in a sanitizer build).
constexpr auto kStatusGrace = 5s;
/// A server whose request writer timed out is passed over this long.
constexpr auto kStallPause = 2s;
/// A request whose write timed out with no other server to take it is written to the same one
/// again while it is younger than this (and its deadline allows): a stall of a few seconds (seen
/// right after another server died, while its writer lingered) is not a full queue. Beyond it the
/// request ends BUSY.
constexpr auto kWritePatience = 5s;
/// How long wait_for_server gives the servers it matched to be routed to (see there).
constexpr auto kRouteSettle = 1s;
constexpr std::intptr_t kWakeToken = 3;

struct Pending {
  std::promise<Result> promise;
  Clock::time_point submitted;
  Clock::time_point deadline;
  /// Written to DDS (or being written). A request expires as lost once sent, no_server before.
  bool sent = false;
  /// The message, kept for a re-send to another server.
  std::shared_ptr<const wire::PlanRequestMsg> msg;
  /// The server it was sent to; empty: the common partitions (or not sent yet).
  std::string server;
  /// Re-sends to another server after the one it was sent to went away.
  std::uint32_t failovers = 0;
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
        requests(std::make_shared<wire::RequestWriter>(dds(), where())),
        id(requests->guid()),
        replies(std::in_place, dds(), replies_for(id)),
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
    replies->set_listener([this] { take_replies(); });
    dispatcher = std::thread([this] { dispatch(); });
  }

  ~Impl() {
    replies->clear_listener();  // waits for a callback in progress; none starts after
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    wake.trigger();
    dispatcher.join();
    // The reply reader goes first: once nobody takes from it, late replies (a duplicate after a
    // failover, an answer to a request given up) fill its keep-all history, and Cyclone's receive
    // thread then waits for room that never comes, so that deleting the other entities (the map
    // writer's) hung. Seen as a rare hang of rstar-client at exit with two servers.
    replies.reset();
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

  /// A live server the client has a route to: its status, its own partition and a writer there.
  struct Route {
    std::shared_ptr<wire::RequestWriter> writer;
    ServerInfo info;
    /// This client's requests sent there and not yet completed.
    std::size_t outstanding = 0;
    /// A write there timed out: not chosen before this.
    Clock::time_point passed_over_until{};
    /// The writer matches the server's reader (refreshed by the dispatcher, outside `mutex`).
    bool matched = false;
  };

  /// Refreshes Route::matched for every route; not under `mutex` (see Links).
  void refresh_routes() {
    std::vector<std::pair<std::string, std::shared_ptr<wire::RequestWriter>>> writers;
    {
      std::lock_guard lock(mutex);
      for (const auto& [server_id, route] : routes)
        writers.emplace_back(server_id, route.writer);
    }
    std::vector<bool> matched;
    for (const auto& [server_id, writer] : writers)
      matched.push_back(writer->matched() > 0);
    std::lock_guard lock(mutex);
    for (std::size_t i = 0; i < writers.size(); ++i) {
      const auto it = routes.find(writers[i].first);
      if (it != routes.end() && it->second.writer == writers[i].second) {
        it->second.matched = matched[i];
      }
    }
  }

  /// Picks where a registered request goes now and records it in `p` (under `mutex`): the least
  /// loaded live server with a matched writer, or (allow_common, no route known) the common
  /// partitions. nullptr: nowhere yet.
  /// What DDS says is matched. Asked before taking `mutex`, never under it: a status call waits
  /// for the entity's lock, which a blocked write holds, while the reply listener (on Cyclone's
  /// receive thread, which also takes the acks the write waits for) needs `mutex`.
  struct Links {
    bool can_reply = false;            ///< the reply reader matches a server
    std::uint32_t common_readers = 0;  ///< servers matched on the common partitions
  };
  Links links() const { return {replies->matched() > 0, requests->matched()}; }

  std::shared_ptr<wire::RequestWriter> route_for(Pending& p, Clock::time_point now,
                                                 bool allow_common, const Links& l) {
    if (!l.can_reply) return nullptr;
    if (options.choose_server) {
      std::vector<std::pair<const std::string*, Route*>> best;
      double best_load = 0;
      for (auto& [server_id, route] : routes) {
        if (!route.matched || route.passed_over_until > now) continue;
        const double load =
            static_cast<double>(route.info.queue_depth + route.info.in_flight + route.outstanding) /
            std::max<std::uint32_t>(route.info.workers, 1);
        if (best.empty() || load < best_load - 1e-9) {
          best.clear();
          best_load = load;
        }
        if (load <= best_load + 1e-9) best.emplace_back(&server_id, &route);
      }
      if (!best.empty()) {
        // Equals in turn (by id: routes is ordered), so a burst between two statuses spreads.
        const auto& [server_id, route] = best[turn++ % best.size()];
        p.server = *server_id;
        ++route->outstanding;
        return route->writer;
      }
    }
    p.server.clear();
    if (!allow_common || (options.choose_server && !routes.empty())) return nullptr;
    const std::uint32_t matched = l.common_readers;
    if (matched == 0) return nullptr;
    if (options.choose_server && matched > 1 && now - p.submitted < kStatusGrace) return nullptr;
    return requests;
  }

  /// The request no longer counts against its server's load (under `mutex`).
  void leave_route(Pending& p) {
    if (p.server.empty()) return;
    if (const auto it = routes.find(p.server); it != routes.end() && it->second.outstanding > 0) {
      --it->second.outstanding;
    }
    p.server.clear();
  }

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
    auto msg = std::make_shared<wire::PlanRequestMsg>(
        wire::to_request(request.query, detail::to_wire_grid(request.grid), 0, planning_ms));
    detail::add_robot(request, *msg);
    msg->client_id = id;

    Pending p;
    p.submitted = submitted;
    p.deadline = submitted + timeout;
    p.seed = request.query.seed;
    p.weight = request.query.weight;
    std::future<Result> future = p.promise.get_future();
    bool need_wake = false;
    std::shared_ptr<wire::RequestWriter> writer;
    const Links l = links();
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
      msg->request_id = request_id;
      p.msg = msg;
      writer = route_for(p, submitted, true, l);
      p.sent = writer != nullptr;
      if (!p.sent) {
        ++unsent;
        need_wake = true;
      }
      need_wake = need_wake || p.deadline < planned_wake;
      deadlines.emplace(p.deadline, request_id);
      pending.emplace(request_id, std::move(p));
    }
    if (need_wake) wake.trigger();
    if (writer) send(*writer, *msg);
    return future;
  }

  /// Writes a registered request; a write DDS refuses completes it at once.
  void send(wire::RequestWriter& writer, const wire::PlanRequestMsg& msg) {
    try {
      writer.write(msg);
    } catch (const wire::dds::Error& e) {
      if (e.code() == wire::dds::Error::kTimeout) {
        if (resend_elsewhere(msg.request_id)) return;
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

  /// A write to a chosen server timed out: that server takes nothing (its queue is full, or it
  /// died and its lease has not run out yet). It is passed over for a while and the request goes
  /// to another live server if there is one, else to the same one (or the common partitions it
  /// went to) again within kWritePatience; false when neither.
  bool resend_elsewhere(std::uint64_t request_id) {
    const Links l = links();
    std::shared_ptr<wire::RequestWriter> writer;
    std::shared_ptr<const wire::PlanRequestMsg> msg;
    {
      std::lock_guard lock(mutex);
      const auto it = pending.find(request_id);
      if (it == pending.end()) return false;
      Pending& p = it->second;
      const auto now = Clock::now();
      const std::string stalled = p.server;  // empty: the common partitions
      const auto r = stalled.empty() ? routes.end() : routes.find(stalled);
      if (r != routes.end()) r->second.passed_over_until = now + kStallPause;
      leave_route(p);
      if (p.deadline <= now) return false;
      writer = route_for(p, now, false, l);
      if (writer) {
        if (!stalled.empty()) ++p.failovers;
      } else {
        // The only way there is: the same one once more.
        if (now - p.submitted >= kWritePatience) return false;
        if (stalled.empty()) {
          writer = requests;
        } else {
          if (r == routes.end() || !r->second.matched) return false;
          p.server = stalled;
          ++r->second.outstanding;
          writer = r->second.writer;
        }
      }
      msg = p.msg;
    }
    rewritten.fetch_add(1, std::memory_order_relaxed);
    send(*writer, *msg);
    return true;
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
        leave_route(*unsent_entry);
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
    if (!p.sent) --unsent;
    leave_route(p);
    return p;
  }

  bool complete(std::uint64_t request_id, Result&& r, Clock::time_point now) {
    std::optional<Pending> p = take_pending(request_id);
    if (!p) return false;
    r.request_id = request_id;
    r.latency = since(p->submitted, now);
    r.failovers = p->failovers;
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
        refresh_routes();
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
    while (replies->take(got, kTakeBatch) > 0) {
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
      // Writers for servers not routed yet, made outside the lock (they are DDS entities).
      std::map<std::string, std::shared_ptr<wire::RequestWriter>> made;
      if (options.choose_server) {
        std::set<std::string> known;
        {
          std::lock_guard lock(mutex);
          for (const auto& [server_id, route] : routes)
            known.insert(server_id);
        }
        for (const auto& s : got) {
          if (!s.alive || !s.problem.ok() || s.msg.partition.empty()) continue;
          if (known.contains(s.msg.server_id) || made.contains(s.msg.server_id)) continue;
          wire::EndpointOptions o;
          o.partitions = {s.msg.partition};
          made.emplace(s.msg.server_id, std::make_shared<wire::RequestWriter>(dds(), o));
        }
      }
      std::vector<std::string> gone;
      // Deleted after the lock: deleting a writer waits for Cyclone's receive thread, whose reply
      // listener may be waiting for the lock.
      std::vector<std::shared_ptr<wire::RequestWriter>> retired;
      {
        std::lock_guard lock(mutex);
        for (const auto& s : got) {
          const std::string& server_id = s.msg.server_id;
          if (!s.alive) {
            servers.erase(server_id);
            if (const auto r = routes.find(server_id); r != routes.end()) {
              retired.push_back(std::move(r->second.writer));
              routes.erase(r);
              gone.push_back(server_id);
            }
          } else if (s.problem.ok()) {
            ServerInfo info = detail::to_server_info(s.msg, s.source_time_ns);
            if (const auto r = routes.find(server_id); r != routes.end()) {
              r->second.info = info;
            } else if (const auto m = made.find(server_id); m != made.end()) {
              routes.emplace(server_id, Route{m->second, info, 0, {}, false});
            }
            servers[server_id] = std::move(info);
          }
        }
      }
      servers_changed.notify_all();
      retired.clear();
      if (!gone.empty()) fail_over(gone, Clock::now());
      got.clear();
    }
  }

  /// Requests outstanding on servers that went away: re-sent (same ids) to another live server
  /// while their deadline allows, else ended server_lost.
  void fail_over(const std::vector<std::string>& gone, Clock::time_point now) {
    std::vector<std::pair<std::shared_ptr<wire::RequestWriter>,
                          std::shared_ptr<const wire::PlanRequestMsg>>>
        resend;
    std::vector<std::uint64_t> lost_ids;
    const Links l = links();
    {
      std::lock_guard lock(mutex);
      for (auto& [request_id, p] : pending) {
        if (!p.sent || p.server.empty()) continue;
        if (std::find(gone.begin(), gone.end(), p.server) == gone.end()) continue;
        p.server.clear();  // its route is gone already
        std::shared_ptr<wire::RequestWriter> writer;
        if (p.deadline > now) writer = route_for(p, now, false, l);
        if (writer) {
          ++p.failovers;
          resend.emplace_back(std::move(writer), p.msg);
        } else {
          lost_ids.push_back(request_id);
        }
      }
    }
    for (const std::uint64_t request_id : lost_ids) {
      fail(request_id, Status::server_lost,
           "the server it was sent to went away and no other live server could take it");
    }
    for (const auto& [writer, msg] : resend)
      send(*writer, *msg);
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
        if (!it->second.sent) --unsent;
        leave_route(it->second);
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
    std::vector<std::pair<std::shared_ptr<wire::RequestWriter>,
                          std::shared_ptr<const wire::PlanRequestMsg>>>
        now_sendable;
    const Links l = links();
    {
      std::lock_guard lock(mutex);
      if (unsent == 0) return;
      const auto now = Clock::now();
      for (auto& [request_id, p] : pending) {
        if (p.sent) continue;
        auto writer = route_for(p, now, true, l);
        if (!writer) continue;
        p.sent = true;
        --unsent;
        now_sendable.emplace_back(std::move(writer), p.msg);
      }
    }
    for (const auto& [writer, msg] : now_sendable)
      send(*writer, *msg);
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
  /// On the common partitions; its GUID is the client id, whichever writer sends a request.
  std::shared_ptr<wire::RequestWriter> requests;
  wire::Guid id;  ///< this client's id: its request writer's GUID
  /// Optional only to be deleted first (see ~Impl).
  std::optional<wire::ReplyReader> replies;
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
  /// The live servers with a partition of their own, by id.
  std::map<std::string, Route> routes;
  std::uint64_t turn = 0;
  bool stopping = false;
  std::atomic<std::uint64_t> next_id{1};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> rewritten{0};

  std::thread dispatcher;
};

std::string tune_allocator_for_large_grids() {
  return wire::tune_allocator_for_large_samples();
}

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

bool Client::wait_for_maps(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  // Acknowledgements come from the map readers matched so far, and a server's map reader can
  // match later than its request reader: first, one map reader per server known.
  std::size_t known = matched_servers();
  {
    std::lock_guard lock(impl_->mutex);
    known = std::max(known, impl_->servers.size());
  }
  if (!impl_->maps.wait_for_readers(static_cast<std::uint32_t>(known), timeout)) return false;
  const auto left = std::max(Clock::duration::zero(), deadline - Clock::now());
  return impl_->maps.wait_for_acks(left);
}

bool Client::wait_for_server(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  if (!impl_->requests->wait_for_readers(1, timeout)) return false;
  const auto left = std::max(Clock::duration::zero(), deadline - Clock::now());
  if (!impl_->replies->wait_for_writers(1, left)) return false;
  if (!impl_->options.choose_server) return true;
  // Every server matched on the common partitions routed to, or the settle time over (a server
  // that publishes no partition never is).
  const auto settle_end = std::min(deadline, Clock::now() + kRouteSettle);
  for (;;) {
    const std::uint32_t servers = impl_->requests->matched();  // not under the mutex: see Links
    impl_->refresh_routes();
    std::size_t routed = 0;
    {
      std::lock_guard lock(impl_->mutex);
      for (const auto& [server_id, route] : impl_->routes)
        routed += route.matched ? 1 : 0;
    }
    if (routed >= servers || Clock::now() >= settle_end) return true;
    std::this_thread::sleep_for(kDiscoveryPoll);
  }
}

std::size_t Client::matched_servers() const {
  return std::min(impl_->requests->matched(), impl_->replies->matched());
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

std::uint64_t Client::rewritten_requests() const {
  return impl_->rewritten.load(std::memory_order_relaxed);
}

std::uint32_t Client::domain() const {
  return impl_->dds().domain_id();
}

}  // namespace rstar::client
