#include "senders.hpp"

#include <algorithm>

namespace rstar::server {

ParticipantId participant_of(const wire::Guid& guid) {
  ParticipantId p;
  std::copy_n(guid.begin(), p.size(), p.begin());
  return p;
}

std::optional<wire::Guid> SenderDirectory::find(std::uint64_t publication) const {
  std::lock_guard lock(mutex_);
  const auto it = writers_.find(publication);
  if (it == writers_.end()) return std::nullopt;
  return it->second;
}

void SenderDirectory::learn(const std::vector<wire::MatchedWriter>& writers) {
  std::lock_guard lock(mutex_);
  if (writers_.size() + writers.size() > kMaxWriters) writers_.clear();
  for (const wire::MatchedWriter& w : writers)
    writers_.insert_or_assign(w.publication, w.guid);
}

std::set<ParticipantId> participants_of(const std::vector<wire::MatchedWriter>& writers) {
  std::set<ParticipantId> out;
  for (const wire::MatchedWriter& w : writers)
    out.insert(participant_of(w.guid));
  return out;
}

}  // namespace rstar::server
