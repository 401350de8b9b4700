#pragma once
// The experiment's remote mode (`experiment --remote`): the plan's runs go to running rstar
// servers through the load engine (load/load_engine.hpp: one client, grids by map reference, a
// closed loop of N requests in flight). Grids are generated, published and run a batch at a time,
// in plan order (the next batch prepared while the current one plans), and withdrawn once their
// runs are done, so the servers never hold more than kRemoteMapsHeld of the experiment's maps
// (a server holds at most 16 of one client's by default, --max-maps-per-client).
//
// What the wire cannot carry: the local runner's per-run deadline becomes the request's planning
// timeout, which a server counts from the request's arrival (its queue wait included) and cuts to
// its --max-timeout-ms; nothing else the local runner passes (it sets no expansion cap) is lost.
// The worker's CPU time is not known remotely: the records leave it at 0 with the server's id,
// and the report says "not measured (remote)".

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

#include "common/connection_options.hpp"
#include "experiment/experiment_run.hpp"
#include "rstar/client/client.hpp"

namespace rstar::cli {

/// Grids published at once: two batches of half as many, the next one published (and confirmed
/// held) while the current one plans, and each withdrawn when its runs are done.
inline constexpr std::size_t kRemoteMapsHeld = 16;

/// The service stopped planning the experiment's runs: a server went away or stopped answering
/// (exit_code kExitUnavailable), or answered without planning (kExitRejected, or kExitInternal
/// for internal). The runs recorded so far are valid for --resume.
class RemoteFailure : public std::runtime_error {
 public:
  RemoteFailure(const std::string& what, int exit_code)
      : std::runtime_error(what), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

struct RemoteOptions {
  ConnectionOptions connection;
  /// Requests in flight; 0 = 2 × the servers' workers (their ServerStatus), at least 2.
  std::size_t in_flight = 0;
  /// Folder of the Moving AI street maps the city grids are made from.
  std::string city_maps;
};

/// Plans through the servers one client reaches.
class RemoteBackend final : public RunBackend {
 public:
  /// `service` is connected (cli::connect). Reads the servers' statuses for the default of
  /// RemoteOptions::in_flight.
  RemoteBackend(std::unique_ptr<client::Client> service, const RemoteOptions& options);
  ~RemoteBackend() override;

  /// Throws RemoteFailure when a request gets no reply (lost, no server), no server holds a
  /// published map in time, or a server answers without planning (unknown_map, grid_too_large,
  /// malformed, internal); busy and shutting_down are retried.
  void run(const ExperimentPlan& plan, const std::vector<WorkUnit>& units, const RunSink& done,
           std::stop_token stop) override;
  std::size_t parallelism() const override { return in_flight_; }

  /// "1 server (2 workers), 4 requests in flight, domain 7, default partition".
  const std::string& description() const { return description_; }
  /// Sends repeated after a busy or shutting_down answer, over all run() calls.
  std::uint64_t retried() const { return retried_; }

  /// Where the wall time of run() went, for the log.
  struct Phases {
    std::size_t batches = 0;
    double generate_s = 0;  ///< generating the testbed grids (in this process, as locally)
    double publish_s = 0;   ///< publishing them and waiting until a server holds each
    double plan_s = 0;      ///< the closed loops, to the last reply of each batch
  };
  const Phases& phases() const { return phases_; }

 private:
  std::unique_ptr<client::Client> service_;
  RemoteOptions options_;
  std::size_t in_flight_ = 2;
  std::string description_;
  std::uint64_t retried_ = 0;
  Phases phases_;
};

}  // namespace rstar::cli
