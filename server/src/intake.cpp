// The server's way in: takes, authorises and hands on requests, cancels and maps. See
// intake.hpp.

#include "intake.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <set>
#include <utility>

#include "ids.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using wire::StatusCode;
using wire::Validation;

constexpr std::size_t kRequestBatch = 8;
/// Request batches relieve() takes at most before the reply it interrupted is tried again.
constexpr int kReliefBatches = 32;

/// The request's source timestamp to now, by the system clock; -1 without a timestamp.
std::int64_t transit_us(std::int64_t source_time_ns) {
  if (source_time_ns <= 0) return -1;
  const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::system_clock::now().time_since_epoch())
                                  .count();
  return (now_ns - source_time_ns) / 1000;
}

}  // namespace

Intake::Intake(Parts parts, std::function<void()> wake_dds)
    : parts_(parts), wake_dds_(std::move(wake_dds)) {}

void Intake::open(wire::dds::Participant& participant, const wire::EndpointOptions& where,
                  const std::string& own_partition) {
  // The map reader takes any number of map ids (MapStore holds 64 grids and refuses the rest):
  // with the topic's 64-instance limit, a 65th map id from clients that keep theirs registered
  // is a sample the reader cannot store, which Cyclone retries on its receive thread for as long
  // as the reader is full, and the server stops hearing anything (80 maps from two clients did
  // it). 64 samples at a time still wait for the taking.
  wire::EndpointOptions map_where = where;
  map_where.qos = wire::qos::map();
  map_where.qos->resource_limits(64, -1, 1);
  map_reader_.emplace(participant, map_where);
  cancels_.emplace(participant, where);
  // Requests are read on the configured partitions (a client that chose no server reaches every
  // server there) and on this server's own, where a client that chose it reaches it alone.
  wire::EndpointOptions intake = where;
  if (intake.partitions.empty()) intake.partitions.emplace_back();  // the default partition ""
  intake.partitions.push_back(own_partition);
  requests_.emplace(participant, intake);
  // Who wrote a sample is learnt when its writer matches, while discovery still lists it: a
  // client may write and delete its writer at once (a client being destroyed cancels what it has
  // outstanding; a map publisher disposes and leaves), and a sample taken after its writer left
  // could no longer be told whose it is. The writers that matched before the listeners were set
  // are learnt after; any still missed are asked for per sample (sender_of).
  const auto learn = [this](const wire::MatchedWriter& w) { senders_.learn({w}); };
  map_reader_->set_match_listener(learn);
  cancels_->set_match_listener(learn);
  requests_->set_match_listener(learn);
  senders_.learn(map_reader_->matched_writer_guids());
  senders_.learn(cancels_->matched_writer_guids());
  senders_.learn(requests_->matched_writer_guids());
}

void Intake::attach(wire::dds::WaitSet& waitset) const {
  constexpr std::intptr_t kRequests = 1, kCancels = 2, kMaps = 3;
  if (!parts_.options.intake_listener) waitset.attach(requests_->condition(), kRequests);
  waitset.attach(cancels_->condition(), kCancels);
  waitset.attach(map_reader_->condition(), kMaps);
}

void Intake::listen() {
  requests_->set_listener([this] { on_requests(); });
}

void Intake::unlisten() {
  if (requests_) requests_->clear_listener();
}

void Intake::close_requests() {
  requests_.reset();
}

void Intake::set_phase(Phase phase) {
  if (phase == Phase::stopping) {  // nothing else takes requests now
    phase_ = phase;
    return;
  }
  IntakeLock intake(*this);
  phase_ = phase;
}

void Intake::take_maps() {
  // One thread at a time takes and applies, so that a map's updates are applied in order; the
  // take itself is not under the intake lock (see IntakeLock).
  std::lock_guard in_order(map_take_mutex_);
  std::vector<wire::Received<wire::MapMsg>> got;
  while (map_reader_->take(got, 8) > 0) {
    // Who wrote each sample, and which participants have a map writer now (an id's owner holds
    // it while it is one of them); not under the intake lock, though it would be safe there.
    const std::set<ParticipantId> live = participants_of(map_reader_->matched_writer_guids());
    std::vector<std::optional<ParticipantId>> senders;
    for (const auto& sample : got) {
      const auto sender = sender_of(*map_reader_, sample.publication);
      senders.push_back(sender ? std::optional(participant_of(*sender)) : std::nullopt);
    }
    IntakeLock intake(*this);  // after the take: see IntakeLock
    for (std::size_t i = 0; i < got.size(); ++i) {
      const MapStore::Update u = parts_.maps.apply(got[i], senders[i], live);
      if (u.kind == MapStore::Update::Kind::refused) parts_.counters.maps_refused.fetch_add(1);
      parts_.changes.changed();
      switch (u.kind) {
        case MapStore::Update::Kind::stored:
        case MapStore::Update::Kind::replaced:
        case MapStore::Update::Kind::removed:
          spdlog::info("{}", u.message);
          break;
        case MapStore::Update::Kind::refused:
          // One line a second per sender: a participant publishing hundreds of maps does not
          // flood the log.
          if (const auto held =
                  map_log_.allow(senders[i].value_or(ParticipantId{}), Clock::now())) {
            spdlog::warn("{}{}", u.message,
                         *held == 0 ? std::string()
                                    : " (" + std::to_string(*held) +
                                          " more refused from this sender in the last second)");
          }
          break;
        case MapStore::Update::Kind::ignored:
          break;
      }
    }
    got.clear();
  }
}

void Intake::on_requests() noexcept {
  bool wake = true;  // after a failure too: the DDS thread takes what is left
  try {
    // A map published just before the request that names it is held first (it arrived first):
    // the DDS thread, woken by it, may not have taken it yet.
    take_maps();
    bool left = false;
    {
      IntakeLock intake(*this);
      for (;;) {
        if (parts_.replies.held_count() >=
            std::min(Replies::kMaxDeferredReplies, parts_.options.max_held_replies)) {
          left = true;  // the DDS thread takes the rest as it writes these
          break;
        }
        if (!take_requests(phase_.load())) break;
      }
    }
    wake = left || parts_.replies.deferred_count() > 0;
  } catch (const std::exception& e) {
    spdlog::error("request listener: {}", e.what());
  } catch (...) {
    spdlog::error("request listener: unknown exception");
  }
  if (!wake) return;
  try {
    wake_dds_();
  } catch (const std::exception& e) {
    spdlog::error("request listener: waking the DDS thread: {}", e.what());
  } catch (...) {
  }
}

bool Intake::take_and_answer_requests(Phase phase) {
  bool took = false;
  {
    IntakeLock intake(*this);
    took = take_requests(phase);
  }
  parts_.replies.flush_deferred();
  return took;
}

bool Intake::take_requests(Phase phase) {
  request_batch_.clear();
  if (paused_.load() && phase != Phase::stopping) return false;
  // A few at a time: each may hold a grid of up to 16 MiB.
  if (requests_->take(request_batch_, kRequestBatch) == 0) return false;
  for (const auto& sample : request_batch_) {
    parts_.counters.received.fetch_add(1);
    try {
      // Before anything else: a request acts only for the participant that wrote it.
      if (!authorised(sender_of(*requests_, sample.publication), sample.msg.client_id,
                      sample.msg.request_id, "request", &sample.problem)) {
        continue;
      }
      parts_.clients.track(sample.publication, sample.msg.client_id);
      transit_us_ = transit_us(sample.source_time_ns);
      parts_.admission.admit(sample, phase == Phase::serving, transit_us_);
    } catch (const std::exception& e) {
      // admit() answers every failure it knows; this is for the ones it does not.
      spdlog::error("request {}:{}: {}", short_id(sample.msg.client_id), sample.msg.request_id,
                    e.what());
      try {
        parts_.replies.reject(
            {sample.msg.client_id, sample.msg.request_id},
            Validation::fail(StatusCode::internal, std::string("server error: ") + e.what()), "-",
            transit_us_);
      } catch (...) {
      }
    }
  }
  request_batch_.clear();
  return true;
}

void Intake::take_cancels() {
  take_cancels_held();
  parts_.replies.flush_deferred();  // the cancelled requests' replies, made under the intake lock
}

void Intake::take_cancels_held() {
  std::vector<wire::Received<wire::CancelMsg>> got;
  while (cancels_->take(got, 64) > 0) {
    IntakeLock intake(*this);  // after the take: see IntakeLock
    for (const auto& sample : got) {
      try {
        parts_.counters.cancels.fetch_add(1);
        if (!authorised(sender_of(*cancels_, sample.publication), sample.msg.client_id,
                        sample.msg.request_id, "cancel")) {
          continue;
        }
        if (sample.problem.ok()) handle_cancel(sample.msg);
        parts_.changes.changed();
      } catch (const std::exception& e) {
        spdlog::error("cancel {}:{}: {}", short_id(sample.msg.client_id), sample.msg.request_id,
                      e.what());
      }
    }
    got.clear();
  }
}

void Intake::handle_cancel(const wire::CancelMsg& msg) {
  const JobKey key{msg.client_id, msg.request_id};
  const JobBoard::Cancelled c = parts_.board.cancel(key);
  switch (c.where) {
    case JobBoard::Where::queued:
      parts_.counters.cancelled.fetch_add(1);
      parts_.replies.drop(*c.job, StatusCode::cancelled, "cancelled by the client while queued");
      break;
    case JobBoard::Where::running:
      spdlog::debug("request {}:{} cancel: stopping the search", short_id(key.client_id),
                    key.request_id);
      break;  // the worker answers cancelled (or with the outcome if it finished first)
    case JobBoard::Where::unknown:
      // Not seen yet, or already answered: remember it long enough for a late request.
      parts_.clients.remember_cancel(
          key, Clock::now() + std::chrono::milliseconds(parts_.options.max_timeout_ms));
      break;
  }
}

void Intake::relieve() noexcept {
  try {
    take_maps();
    take_cancels_held();
    if (!requests_) return;  // stopping: the reader is gone
    IntakeLock intake(*this);
    const Phase phase = phase_.load();
    const std::size_t max_held = parts_.options.max_held_replies;
    for (int batch = 0; batch < kReliefBatches; ++batch) {
      // Intake replies waiting to be written (the listener's, those made here, and the rest of
      // the batch being written) against the limit. Only a client that keeps the reply writer
      // waiting while others flood gets past it (tens of seconds at thousands of requests a
      // second with the default).
      if (parts_.replies.held_count() < max_held) {
        if (!take_requests(phase)) return;
        continue;
      }
      // No room left to hold a reply: take and drop, so that the receive thread stays free.
      request_batch_.clear();
      const std::size_t n = requests_->take(request_batch_, kRequestBatch);
      request_batch_.clear();
      if (n == 0) return;
      parts_.counters.received.fetch_add(n);
      parts_.counters.shed.fetch_add(n);
      const auto now = Clock::now();
      if (now - last_shed_log_ >= 1s) {
        last_shed_log_ = now;
        spdlog::error(
            "{} replies wait for a client that does not take them: requests are dropped "
            "unanswered until they can be written ({} so far)",
            max_held, parts_.counters.shed.load());
      }
    }
  } catch (const std::exception& e) {
    spdlog::error("taking requests while a reply waits: {}", e.what());
  } catch (...) {
    spdlog::error("taking requests while a reply waits: unknown exception");
  }
}

void Intake::sweep_departed_clients() {
  // The writers known before DDS is asked which are matched: one that matches (and sends, and is
  // tracked by the listener) after the question is not taken for one that left.
  std::vector<std::uint64_t> known;
  {
    IntakeLock intake(*this);
    known = parts_.clients.writers();
    if (known.empty()) return;
  }
  const std::vector<std::uint64_t> live = requests_->matched_writers();  // not under the lock
  const std::set<std::uint64_t> matched(live.begin(), live.end());
  IntakeLock intake(*this);
  for (const wire::Guid& client : parts_.clients.forget_departed(known, matched)) {
    const std::vector<JobPtr> dropped = parts_.board.take_client(client);
    parts_.counters.abandoned.fetch_add(dropped.size());
    spdlog::info("client {} left: {} queued requests dropped unanswered, running ones finish",
                 short_id(client), dropped.size());
  }
  parts_.changes.changed();
}

// ---- Senders --------------------------------------------------------------------------------

template <class Reader>
std::optional<wire::Guid> Intake::sender_of(const Reader& reader, std::uint64_t publication) {
  if (publication == 0) return std::nullopt;
  if (auto known = senders_.find(publication)) return known;
  // A writer seen for the first time: DDS discovery says whose it is (the reader's own locks
  // only, as a take; see wire::ReaderOf::matched_writer_guid).
  auto guid = reader.matched_writer_guid(publication);
  if (guid) senders_.learn({wire::MatchedWriter{publication, *guid}});
  return guid;
}

bool Intake::authorised(std::optional<wire::Guid> sender, const wire::Guid& client_id,
                        std::uint64_t request_id, std::string_view what,
                        const Validation* problem) {
  if (sender && participant_of(*sender) == participant_of(client_id)) return true;
  if (sender && problem != nullptr && !problem->ok()) {
    // Garbage whose client id is garbage too: what is wrong with it is the first thing to say,
    // and it is said to the writer that sent it, never to the id it happens to carry.
    wire::PlanReplyMsg reply = wire::to_reply(*sender, request_id, *problem);
    parts_.counters.rejected.fetch_add(1);
    parts_.replies.send(reply);
    return false;
  }
  parts_.counters.forbidden.fetch_add(1);
  parts_.changes.changed();
  std::string why;
  if (sender) {
    why = std::string(what) + " " + std::to_string(request_id) + " names client " +
          hex_prefix(client_id) + ", which is not the participant that wrote it (" +
          hex_prefix(*sender) +
          "): this server acts only for a request's sender; set client_id to your request "
          "writer's GUID";
  } else {
    why = std::string(what) + " " + std::to_string(request_id) + " for client " +
          hex_prefix(client_id) +
          " refused: its writer left before the server could tell whose it was";
  }
  if (const auto held =
          forbidden_log_.allow(sender ? participant_of(*sender) : ParticipantId{}, Clock::now())) {
    spdlog::warn("forbidden: {}{}", why,
                 *held == 0 ? std::string()
                            : " (" + std::to_string(*held) +
                                  " more from this sender in the last second, not logged)");
  }
  // Answered to the writer that sent it (its own client id), never to the one it named; a
  // sender that left has nobody to answer.
  if (sender) {
    wire::PlanReplyMsg reply =
        wire::to_reply(*sender, request_id, Validation::fail(StatusCode::forbidden, why));
    if (what == "request") parts_.counters.rejected.fetch_add(1);
    parts_.replies.send(reply);
  }
  return false;
}

}  // namespace rstar::server
