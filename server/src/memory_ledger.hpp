#pragma once
// The server's memory budget (ServerOptions::max_memory): what held maps, the grids of the
// requests it holds and its workers' workspaces may commit together. Each accepted request
// reserves its inline grid and the most workspace its search can grow (core::Engine's bound for
// its grid); the reservation goes when the job does. Only `workers` searches run at once, so the
// workspaces count as the largest `workers` reservations, plus what each worker keeps between
// requests (the rest is trimmed after every reply).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>

namespace rstar::server {

class MemoryLedger {
 public:
  MemoryLedger(std::uint64_t budget, std::size_t workers, std::uint64_t kept_per_worker)
      : budget_(budget), workers_(workers), kept_(kept_per_worker * workers) {}
  MemoryLedger(const MemoryLedger&) = delete;
  MemoryLedger& operator=(const MemoryLedger&) = delete;

  struct Need {
    std::uint64_t grid_bytes = 0;       ///< an inline grid held by the job (0 by reference)
    std::uint64_t workspace_bytes = 0;  ///< the most a worker's workspace grows for it
  };
  /// Releases its reservation when destroyed.
  class Charge {
   public:
    Charge(MemoryLedger& ledger, Need need) : ledger_(ledger), need_(need) {}
    ~Charge() { ledger_.release(need_); }
    Charge(const Charge&) = delete;
    Charge& operator=(const Charge&) = delete;

   private:
    MemoryLedger& ledger_;
    Need need_;
  };
  enum class Verdict { fits, busy, never };

  /// Reserves `need` when it fits besides what is committed (maps_bytes: the held maps'); busy
  /// when it does not now, never when it would not fit an idle server either.
  Verdict reserve(Need need, std::uint64_t maps_bytes, std::unique_ptr<Charge>& charge);
  /// Bytes committed now, the held maps' included.
  std::uint64_t committed(std::uint64_t maps_bytes) const;
  std::uint64_t budget() const { return budget_; }

 private:
  void release(Need need);
  /// The largest `workers_` workspace reservations, summed (under mutex_).
  std::uint64_t running_workspaces() const;

  const std::uint64_t budget_;
  const std::size_t workers_;
  const std::uint64_t kept_;
  mutable std::mutex mutex_;
  std::uint64_t grids_ = 0;
  std::multiset<std::uint64_t> workspaces_;
};

}  // namespace rstar::server
