// The server's counters snapshot, status sample and log summary: see status.hpp.

#include "status.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <utility>

namespace rstar::server {

StatusReport::StatusReport(Sources sources) : sources_(sources) {}

void StatusReport::open(wire::dds::Participant& participant, const wire::EndpointOptions& where,
                        std::string host, std::string partition) {
  host_ = std::move(host);
  partition_ = std::move(partition);
  writer_.emplace(participant, where);
  last_summary_ = Clock::now();
}

ServerCounters StatusReport::snapshot() const {
  const Counters& n = sources_.counters;
  ServerCounters c;
  c.received = n.received.load();
  c.replied = n.replied.load();
  c.served = n.served.load();
  c.ok = n.ok.load();
  c.rejected = n.rejected.load();
  c.busy = n.busy.load();
  c.cancelled = n.cancelled.load();
  c.timed_out = n.timed_out.load();
  c.internal = n.internal.load();
  c.reply_failures = n.reply_failures.load();
  c.reply_waits = n.reply_waits.load();
  c.shed = n.shed.load();
  c.cancels = n.cancels.load();
  c.duplicates = n.duplicates.load();
  c.clients = sources_.board.clients();
  c.known_clients = sources_.clients.known();
  c.abandoned = n.abandoned.load();
  c.maps = sources_.maps.size();
  c.footprints_built = sources_.maps.footprints().built();
  c.footprints_reused = sources_.maps.footprints().reused();
  c.forbidden = n.forbidden.load();
  c.maps_refused = n.maps_refused.load();
  c.memory_in_use = sources_.memory.committed(sources_.maps.bytes());
  c.memory_budget = sources_.memory.budget();
  c.queue_depth = sources_.board.depth();
  c.in_flight = sources_.board.in_flight();
  return c;
}

void StatusReport::schedule_from(Clock::time_point now) {
  next_status_ = now + sources_.options.status_period;
}

void StatusReport::schedule_next(Clock::time_point now) {
  next_status_ = std::max(next_status_ + sources_.options.status_period, now);
}

void StatusReport::publish() {
  const ServerOptions& o = sources_.options;
  const ServerCounters c = snapshot();
  const LatencyWindow::Summary lat = sources_.latency.summary();
  wire::ServerStatusMsg st;
  st.server_id = o.server_id;
  st.host = host_;
  st.pid = static_cast<std::uint32_t>(::getpid());
  st.version = version();
  st.workers = static_cast<std::uint32_t>(o.workers);
  st.queue_depth = static_cast<std::uint32_t>(c.queue_depth);
  st.queue_capacity = static_cast<std::uint32_t>(o.queue_capacity);
  st.in_flight = static_cast<std::uint32_t>(c.in_flight);
  st.served = c.served;
  st.rejected = c.rejected;
  st.latency_p50_us = lat.p50_us;
  st.latency_p99_us = lat.p99_us;
  st.max_cells = o.max_cells;
  st.max_path_cells = o.max_path_cells;
  st.partition = partition_;
  st.clients = static_cast<std::uint32_t>(std::max(c.known_clients, c.clients));
  st.duplicates = c.duplicates;
  st.abandoned = c.abandoned;
  st.shed = c.shed;
  st.reply_failures = c.reply_failures;
  st.forbidden = c.forbidden;
  st.maps_refused = c.maps_refused;
  st.memory_in_use = c.memory_in_use;
  st.memory_budget = c.memory_budget;
  writer_->write(st);
}

void StatusReport::log_summary(Clock::time_point now, std::size_t replies_waiting) {
  using namespace std::chrono_literals;
  constexpr auto kSummaryPeriod = 10s;
  if (now - last_summary_ < kSummaryPeriod) return;
  const double seconds = std::chrono::duration<double>(now - last_summary_).count();
  const std::uint64_t served = sources_.counters.served.load();
  const std::uint64_t busy = sources_.counters.busy.load();
  const LatencyWindow::Summary lat = sources_.latency.summary(now);
  spdlog::info(
      "{:.1f} served/s, {} busy, latency p50 {} us p99 {} us, queue {}/{}, {} running, "
      "{} maps, {} replies waiting, {} shed in all",
      static_cast<double>(served - served_at_last_summary_) / seconds, busy - busy_at_last_summary_,
      lat.p50_us, lat.p99_us, sources_.board.depth(), sources_.options.queue_capacity,
      sources_.board.in_flight(), sources_.maps.size(), replies_waiting,
      sources_.counters.shed.load());
  last_summary_ = now;
  served_at_last_summary_ = served;
  busy_at_last_summary_ = busy;
}

void StatusReport::withdraw() {
  wire::ServerStatusMsg key;
  key.server_id = sources_.options.server_id;
  writer_->dispose(key);
}

}  // namespace rstar::server
