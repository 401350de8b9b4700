// The reply writer's side of the server: see replies.hpp.

#include "replies.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <thread>
#include <utility>

#include "ids.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using wire::StatusCode;
using wire::Validation;

/// Set while a thread holds a Deferral (the intake lock): a reply made then is handed to the
/// DDS thread instead of written (see send).
thread_local bool t_replies_deferred = false;
/// Set on the DDS thread, which parks replies and relieves intake while one of them waits.
thread_local bool t_dds_thread = false;

/// How long a reply may wait for a slow client before it is given up (see write_now); while the
/// server stops, kStopReplyPatience.
constexpr auto kReplyPatience = 30s;
constexpr auto kStopReplyPatience = 1s;
/// How long one attempt to write a reply blocks (the reply writer's max_blocking_time): between
/// attempts the DDS thread takes what waits in the readers (the relief).
constexpr auto kReplyWriteSlice = 20ms;
/// How long a reply waits for the reply writer to match a reader of its client's participant
/// (see await_client_reader), once per participant.
constexpr auto kReaderPatience = 500ms;

bool has_reader(const std::vector<wire::Guid>& readers, const ParticipantId& participant) {
  return std::any_of(readers.begin(), readers.end(), [&](const wire::Guid& g) {
    return std::equal(participant.begin(), participant.end(), g.begin());
  });
}

}  // namespace

Replies::Replies(const ServerOptions& options, Counters& counters, Changes& changes,
                 const std::atomic<bool>& stop_requested, std::function<void()> relieve)
    : options_(options),
      counters_(counters),
      changes_(changes),
      stop_requested_(stop_requested),
      relieve_(std::move(relieve)) {}

void Replies::open(wire::dds::Participant& participant, wire::EndpointOptions where) {
  // Its writes block kReplyWriteSlice at a time (write_now says why).
  where.qos = wire::qos::plan_reply();
  where.qos->reliable(kReplyWriteSlice);
  writer_.emplace(participant, where);
}

void Replies::on_dds_thread() {
  t_dds_thread = true;
}

Replies::Deferral::Deferral() : before_(t_replies_deferred) {
  t_replies_deferred = true;
}

Replies::Deferral::~Deferral() {
  t_replies_deferred = before_;
}

void Replies::reject(const JobKey& key, const Validation& problem, std::string_view algorithm,
                     std::int64_t transit_us) {
  wire::PlanReplyMsg reply = wire::to_reply(key.client_id, key.request_id, problem);
  reply.transit_us = transit_us;
  counters_.rejected.fetch_add(1);
  spdlog::debug("request {}:{} {} -> {}: {}", short_id(key.client_id), key.request_id, algorithm,
                wire::to_string(problem.code), problem.message);
  send(reply);
}

void Replies::drop(const Job& job, StatusCode code, std::string message) {
  wire::PlanReplyMsg reply =
      wire::to_reply(job.key.client_id, job.key.request_id, Validation::fail(code, message));
  reply.queue_wait_us = micros(Clock::now() - job.received);
  reply.transit_us = job.transit_us;
  spdlog::debug("request {}:{} {} -> {} after {} us queued", short_id(job.key.client_id),
                job.key.request_id, core::to_string(job.query.algorithm), wire::to_string(code),
                reply.queue_wait_us);
  send(reply);
}

void Replies::expired(const Job& job) {
  counters_.timed_out.fetch_add(1);
  drop(job, StatusCode::timeout,
       "deadline of " + std::to_string(job.timeout_ms) +
           " ms passed while queued; not planned (the timeout includes queue wait)");
}

void Replies::send(wire::PlanReplyMsg& reply) {
  if (t_replies_deferred) {
    {
      std::lock_guard lock(deferred_mutex_);
      deferred_.push_back(std::move(reply));
    }
    return;  // the listener wakes the DDS thread for them; the DDS thread flushes them itself
  }
  write_reply(reply);
}

std::size_t Replies::deferred_count() const {
  std::lock_guard lock(deferred_mutex_);
  return deferred_.size();
}

std::size_t Replies::held_count() const {
  std::lock_guard lock(deferred_mutex_);
  return deferred_.size() + flushing_;
}

void Replies::flush_deferred() {
  std::vector<wire::PlanReplyMsg> replies;
  {
    std::lock_guard lock(deferred_mutex_);
    replies.swap(deferred_);
    flushing_ = replies.size();
  }
  struct Done {  // on every path out
    Replies* self;
    ~Done() {
      std::lock_guard lock(self->deferred_mutex_);
      self->flushing_ = 0;
    }
  } done{this};
  for (wire::PlanReplyMsg& reply : replies) {
    write_reply(reply);
    std::lock_guard lock(deferred_mutex_);
    --flushing_;
  }
}

bool Replies::reader_settled(const ParticipantId& participant) {
  std::lock_guard lock(readers_mutex_);
  return readers_matched_.contains(participant) || readers_missing_.contains(participant);
}

void Replies::remember_reader(const wire::Guid& client, bool found) {
  const ParticipantId participant = participant_of(client);
  std::lock_guard lock(readers_mutex_);
  // Forgotten past 4096, so that departed clients do not pile up (those still here are looked
  // up again at their next reply).
  if (readers_matched_.size() + readers_missing_.size() > 4096) {
    readers_matched_.clear();
    readers_missing_.clear();
  }
  if (found) {
    readers_matched_.insert(participant);
  } else if (readers_missing_.insert(participant).second) {
    spdlog::debug("replies to {}: no reader of its participant matched after {} ms; written anyway",
                  short_id(client), kReaderPatience.count());
  }
}

void Replies::await_client_reader(const wire::Guid& client) {
  // Discovery is per endpoint: the server can hold a client's request (its writer is known here)
  // before it has matched that client's reply reader, whose announcement may come later (a lost
  // datagram is sent again a heartbeat later); a reliable volatile reply written meanwhile
  // reaches no one. Seen as a first plan after wait_for_server that never got its reply.
  const ParticipantId participant = participant_of(client);
  if (reader_settled(participant)) return;
  const auto deadline = Clock::now() + kReaderPatience;
  for (;;) {
    const bool found = has_reader(writer_->matched_reader_guids(), participant);
    if (found || Clock::now() >= deadline) {
      remember_reader(client, found);
      return;
    }
    std::this_thread::sleep_for(1ms);
  }
}

void Replies::write_parked(bool all) {
  if (parked_.empty()) return;
  std::vector<wire::Guid> readers;
  try {
    readers = writer_->matched_reader_guids();
  } catch (const std::exception& e) {
    spdlog::debug("parked replies: matched readers unknown: {}", e.what());
    all = true;
  }
  const auto now = Clock::now();
  std::vector<Parked> ready, waiting;
  for (Parked& p : parked_) {
    const ParticipantId participant = participant_of(p.reply.client_id);
    const bool found = has_reader(readers, participant);
    if (found || now >= p.until) remember_reader(p.reply.client_id, found);
    if (all || found || now >= p.until || reader_settled(participant)) {
      ready.push_back(std::move(p));
    } else {
      waiting.push_back(std::move(p));
    }
  }
  parked_.swap(waiting);
  for (Parked& p : ready)
    write_now(p.reply);
}

void Replies::write_reply(wire::PlanReplyMsg& reply) {
  reply.server_id = options_.server_id;
  // A worker waits for its client's reader; the DDS thread takes every client's requests, and
  // holding it up for one client's discovery (or for a client that left, whose reader never
  // comes) would hold up all of them: it parks the reply and writes it from its loop once the
  // reader is matched or kReaderPatience has passed (write_parked). Intake's replies come at
  // once after the request, so they race discovery most: a flood's first 2,000 refusals under
  // TSan all went before the server knew the flooder's reader, and reached no one.
  try {
    if (!t_dds_thread) {
      await_client_reader(reply.client_id);
    } else if (const ParticipantId participant = participant_of(reply.client_id);
               !reader_settled(participant)) {
      if (has_reader(writer_->matched_reader_guids(), participant)) {
        remember_reader(reply.client_id, true);
      } else {
        parked_.push_back({std::move(reply), Clock::now() + kReaderPatience});
        return;
      }
    }
  } catch (const std::exception& e) {
    spdlog::debug("reply to {}:{}: matched readers unknown: {}", short_id(reply.client_id),
                  reply.request_id, e.what());
  }
  write_now(reply);
}

void Replies::write_now(wire::PlanReplyMsg& reply) {
  struct Announce {  // after the write, and on every path out of it
    Changes& changes;
    ~Announce() { changes.changed(); }
  } announce{changes_};
  // A reliable write waits while readers have not acknowledged enough of what was written: a
  // client that does not take its replies fast enough, or acknowledgements still on their way.
  // Its reply is not dropped for that: the write is tried again, kReplyWriteSlice at a time,
  // until it goes through or kReplyPatience has passed. A client that is gone stops holding the
  // writer back once its lease expires (its reader is then unmatched), well within that.
  //
  // The acknowledgements arrive on Cyclone's receive thread, which also delivers requests, and
  // it delivers a sample to a full reader by retrying until the reader has room. So while this
  // thread waits with intake paused (the listener leaves requests once kMaxDeferredReplies wait
  // here), the request reader fills, the receive thread stops, and no acknowledgement can
  // arrive: each reply would then wait kReplyPatience, for good. Between attempts the DDS
  // thread therefore takes what waits in the readers itself (relieve_): a flood is then taken
  // while its replies wait, and held (up to options_.max_held_replies), rather than left to
  // stop the receive thread.
  const auto first = Clock::now();
  constexpr int kAttemptsPerSecond = static_cast<int>(1'000ms / kReplyWriteSlice);
  for (int attempt = 1;; ++attempt) {
    try {
      writer_->write(reply);
      if (attempt > kAttemptsPerSecond) {
        spdlog::info("reply to {}:{} delivered after {} attempts", short_id(reply.client_id),
                     reply.request_id, attempt);
      }
      break;
    } catch (const wire::dds::Error& e) {
      const auto give_up = first + (stop_requested_.load() ? kStopReplyPatience : kReplyPatience);
      if (e.code() == wire::dds::Error::kTimeout && Clock::now() < give_up) {
        if (attempt == 1) {
          counters_.reply_waits.fetch_add(1);
          changes_.changed();
          spdlog::debug("reply to {}:{} waits for acknowledgements ({}); trying again",
                        short_id(reply.client_id), reply.request_id, e.what());
        } else if (attempt == kAttemptsPerSecond) {
          spdlog::warn("reply to {}:{} has waited 1 s: a client does not keep up; trying again",
                       short_id(reply.client_id), reply.request_id);
        }
        if (t_dds_thread) relieve_();
        continue;
      }
      counters_.reply_failures.fetch_add(1);
      spdlog::error("reply to {}:{} not delivered after {} attempts: {}", short_id(reply.client_id),
                    reply.request_id, attempt, e.what());
      break;
    } catch (const std::exception& e) {
      counters_.reply_failures.fetch_add(1);
      spdlog::error("reply to {}:{} failed: {}", short_id(reply.client_id), reply.request_id,
                    e.what());
      break;
    }
  }
  counters_.replied.fetch_add(1);
}

}  // namespace rstar::server
