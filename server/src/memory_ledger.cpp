#include "memory_ledger.hpp"

#include <unistd.h>

#include <exception>
#include <fstream>
#include <optional>
#include <string>

#include "rstar/server/server.hpp"

namespace rstar::server {

std::uint64_t MemoryLedger::running_workspaces() const {
  std::uint64_t sum = 0;
  std::size_t n = 0;
  for (auto it = workspaces_.rbegin(); it != workspaces_.rend() && n < workers_; ++it, ++n)
    sum += *it;
  return sum;
}

MemoryLedger::Verdict MemoryLedger::reserve(Need need, std::uint64_t maps_bytes,
                                            std::unique_ptr<Charge>& charge) {
  // Alone on an idle server: its grid, its workspace and what the workers keep.
  if (need.grid_bytes + need.workspace_bytes + kept_ > budget_) return Verdict::never;
  std::lock_guard lock(mutex_);
  const auto it = workspaces_.insert(need.workspace_bytes);
  const std::uint64_t total = maps_bytes + grids_ + need.grid_bytes + running_workspaces() + kept_;
  if (total > budget_) {
    workspaces_.erase(it);
    return Verdict::busy;
  }
  grids_ += need.grid_bytes;
  charge = std::make_unique<Charge>(*this, need);
  return Verdict::fits;
}

void MemoryLedger::release(Need need) {
  std::lock_guard lock(mutex_);
  grids_ -= need.grid_bytes;
  if (const auto it = workspaces_.find(need.workspace_bytes); it != workspaces_.end())
    workspaces_.erase(it);
}

std::uint64_t MemoryLedger::committed(std::uint64_t maps_bytes) const {
  std::lock_guard lock(mutex_);
  return maps_bytes + grids_ + running_workspaces() + kept_;
}

namespace {

/// The first number in a file (a cgroup limit); nullopt when absent or "max".
std::optional<std::uint64_t> read_limit(const char* path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return std::nullopt;
  try {
    return std::stoull(word);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

std::uint64_t memory_budget_default() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGE_SIZE);
  const std::uint64_t physical =
      pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                            : std::uint64_t{4} << 30;
  std::uint64_t limit = physical / 2;
  for (const char* path :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    // cgroup v1 reports "no limit" as a huge number: only a limit below physical memory counts.
    if (const auto l = read_limit(path); l && *l < physical) {
      limit = *l;
      break;
    }
  }
  return limit / 100 * 85;
}

}  // namespace rstar::server
