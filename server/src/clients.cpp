// The client registry and the cancels that overtook their requests: see clients.hpp.

#include "clients.hpp"

#include <utility>

namespace rstar::server {

void Clients::track(std::uint64_t publication, const wire::Guid& client) {
  if (publication == 0) return;
  std::lock_guard lock(mutex_);
  if (writer_clients_[publication].insert(client).second) {
    client_writers_[client].insert(publication);
    known_ = client_writers_.size();
  }
}

std::vector<std::uint64_t> Clients::writers() const {
  std::lock_guard lock(mutex_);
  std::vector<std::uint64_t> known;
  known.reserve(writer_clients_.size());
  for (const auto& [writer, clients] : writer_clients_)
    known.push_back(writer);
  return known;
}

std::vector<wire::Guid> Clients::forget_departed(const std::vector<std::uint64_t>& known,
                                                 const std::set<std::uint64_t>& matched) {
  std::vector<wire::Guid> departed;
  std::lock_guard lock(mutex_);
  for (const std::uint64_t writer : known) {
    const auto w = writer_clients_.find(writer);
    if (w == writer_clients_.end() || matched.contains(writer)) continue;
    for (const wire::Guid& client : w->second) {
      auto c = client_writers_.find(client);
      if (c == client_writers_.end()) continue;
      c->second.erase(w->first);
      if (!c->second.empty()) continue;
      client_writers_.erase(c);
      tombstones_.forget_client(client);
      departed.push_back(client);
    }
    writer_clients_.erase(w);
  }
  known_ = client_writers_.size();
  return departed;
}

void Clients::remember_cancel(const JobKey& key, Clock::time_point expiry) {
  std::lock_guard lock(mutex_);
  tombstones_.add(key, expiry);
}

bool Clients::cancelled_before(const JobKey& key, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  return tombstones_.consume(key, now);
}

// ---- Tombstones -----------------------------------------------------------------------------

void Clients::Tombstones::add(const JobKey& key, Clock::time_point expiry) {
  if (expiry_.contains(key)) return;
  while (order_.size() >= kMaxTombstones)
    pop_oldest();
  expiry_.emplace(key, expiry);
  order_.push_back(key);
}

bool Clients::Tombstones::consume(const JobKey& key, Clock::time_point now) {
  while (!order_.empty()) {
    const auto it = expiry_.find(order_.front());
    if (it != expiry_.end() && it->second > now) break;
    pop_oldest();
  }
  return expiry_.erase(key) != 0;  // its order_ entry goes when it reaches the front
}

void Clients::Tombstones::forget_client(const wire::Guid& client) {
  std::erase_if(expiry_, [&](const auto& entry) { return entry.first.client_id == client; });
  std::erase_if(order_, [&](const JobKey& key) { return key.client_id == client; });
}

void Clients::Tombstones::pop_oldest() {
  expiry_.erase(order_.front());
  order_.pop_front();
}

}  // namespace rstar::server
