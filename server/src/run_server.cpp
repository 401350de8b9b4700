#include "rstar/server/run_server.hpp"

#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "rstar/wire/allocator.hpp"

namespace rstar::server {
namespace {

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "a signal";
  }
}

void configure_logging(const std::string& level) {
  auto logger = std::make_shared<spdlog::logger>(
      "rstar-server", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%t] %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(std::move(logger));
}

/// "512M", "2G", "1048576": bytes; nullopt when it is not such a number.
std::optional<std::uint64_t> parse_bytes(const std::string& text) {
  std::size_t used = 0;
  std::uint64_t value = 0;
  try {
    value = std::stoull(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  const std::string suffix = text.substr(used);
  int shift = 0;
  if (suffix == "K" || suffix == "k") {
    shift = 10;
  } else if (suffix == "M" || suffix == "m") {
    shift = 20;
  } else if (suffix == "G" || suffix == "g") {
    shift = 30;
  } else if (!suffix.empty()) {
    return std::nullopt;
  }
  if (shift > 0 && value > (UINT64_MAX >> shift)) return std::nullopt;
  return value << shift;
}

}  // namespace

std::optional<CommandLine> parse_command_line(std::span<const std::string> args, std::ostream& out,
                                              std::ostream& err, int& exit_code) {
  CommandLine cl;
  ServerOptions& o = cl.options;
  std::optional<std::uint32_t> domain;
  std::uint64_t status_period_ms = static_cast<std::uint64_t>(o.status_period.count());
  std::uint64_t grace_ms = static_cast<std::uint64_t>(o.shutdown_grace.count());
  std::uint64_t spin_us = static_cast<std::uint64_t>(o.idle_spin.count());

  CLI::App app(
      "rstar-server: plans paths on occupancy grids for clients over DDS (R*, A*, WA*).\n"
      "Every option can also be set from the environment variable named beside it; a\n"
      "flag on the command line wins. CYCLONEDDS_URI configures Cyclone DDS as usual.",
      "rstar-server");
  app.set_version_flag("--version", std::string("rstar-server ") + version());
  app.add_option("--domain", domain, "DDS domain id (default: CYCLONEDDS_URI's, else 0)")
      ->envname("RSTAR_DOMAIN")
      ->check(CLI::Range(0, 232));
  app.add_option("--partition", o.partitions,
                 "DDS partition of every endpoint; repeat for several (default: the default "
                 "partition). In the environment: comma-separated")
      ->envname("RSTAR_PARTITIONS")
      ->delimiter(',');
  app.add_option("--workers", o.workers,
                 "planning threads; 0 = the usable cores (CPU affinity "
                 "and cgroup quota)")
      ->envname("RSTAR_WORKERS")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  app.add_option("--queue", o.queue_capacity,
                 "requests that may wait for a worker; beyond it a request is answered busy")
      ->envname("RSTAR_QUEUE")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20));
  app.add_option("--max-cells", o.max_cells, "largest grid accepted, width x height cells")
      ->envname("RSTAR_MAX_CELLS")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{16'777'216}));
  app.add_option("--max-path-cells", o.max_path_cells, "longest path sent back, in cells")
      ->envname("RSTAR_MAX_PATH_CELLS")
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{1}, std::uint32_t{1'048'576}));
  app.add_option("--default-timeout-ms", o.default_timeout_ms,
                 "timeout of a request that gives none; queue wait counts")
      ->envname("RSTAR_DEFAULT_TIMEOUT_MS")
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{1}, UINT32_MAX));
  app.add_option("--max-timeout-ms", o.max_timeout_ms, "longer request timeouts are cut to this")
      ->envname("RSTAR_MAX_TIMEOUT_MS")
      ->capture_default_str()
      ->check(CLI::Range(std::uint32_t{1}, UINT32_MAX));
  app.add_option("--security", o.security_dir,
                 "DDS Security: a directory with identity_ca.pem, cert.pem, key.pem, "
                 "permissions_ca.pem, governance.p7s and permissions.p7s (see "
                 "docker/security/make-dev-pki.sh); plugins from RSTAR_SECURITY_PLUGINS, else "
                 "Debian's libddsc0debian folder (default: no security)")
      ->envname("RSTAR_SECURITY_DIR");
  app.add_option("--server-id", o.server_id,
                 "this server's id in replies and status (default: "
                 "<host>-<pid>)")
      ->envname("RSTAR_SERVER_ID");
  app.add_option("--status-period-ms", status_period_ms, "how often ServerStatus is published")
      ->envname("RSTAR_STATUS_PERIOD_MS")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{3'600'000}));
  app.add_option("--shutdown-grace-ms", grace_ms,
                 "on SIGINT / SIGTERM, how long running requests may finish before they are "
                 "stopped (their reply then says shutting_down)")
      ->envname("RSTAR_SHUTDOWN_GRACE_MS")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{3'600'000}));
  app.add_option("--idle-spin-us", spin_us,
                 "how long an idle worker polls the queue before it sleeps: a request arriving "
                 "meanwhile skips a thread wake-up (lower latency at low load, up to this much CPU "
                 "per idle moment; 0 = never spin)")
      ->envname("RSTAR_IDLE_SPIN_US")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{100'000}));
  app.add_option("--max-held-replies", o.max_held_replies,
                 "replies held while a client that does not take its replies keeps the reply "
                 "writer waiting; beyond it requests are dropped unanswered and counted as shed")
      ->envname("RSTAR_MAX_HELD_REPLIES")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 24));
  app.add_option("--max-maps-per-client", o.max_maps_per_client,
                 "maps one client participant may have held here at once (the server holds 64); "
                 "beyond it a map with a new id is refused by name and counted")
      ->envname("RSTAR_MAX_MAPS_PER_CLIENT")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{64}));
  std::string max_memory;
  app.add_option(
         "--max-memory", max_memory,
         "bytes (suffix K, M, G) committed at most to held maps, held request grids and "
         "workspaces; a request past it is answered busy (grid_too_large if it could "
         "never fit). Each worker counts 64 MiB kept plus a workspace bound of 64 MiB + 64 B "
         "per grid cell, so a budget under about 130 MiB per worker refuses every "
         "request. Default: 85 % of the cgroup's memory limit, else of half the "
         "physical memory")
      ->envname("RSTAR_MAX_MEMORY");
  std::string intake = o.intake_listener ? "listener" : "thread";
  app.add_option("--intake", intake,
                 "where requests are taken: listener (on Cyclone's receive thread as they arrive: "
                 "one thread hand-off less per request) or thread (the server's DDS thread, woken "
                 "by its waitset)")
      ->envname("RSTAR_INTAKE")
      ->capture_default_str()
      ->check(CLI::IsMember({"listener", "thread"}));
  app.add_option("--log-level", cl.log_level,
                 "trace, debug (one line per request), info (a summary every 10 s), warn, error, "
                 "critical, off")
      ->envname("RSTAR_LOG_LEVEL")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));

  std::vector<std::string> argv(args.rbegin(), args.rend());  // CLI11 wants them reversed
  try {
    app.parse(argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    exit_code = code == 0 ? kExitOk : kExitUsage;
    return std::nullopt;
  }
  if (domain) o.domain = *domain;
  if (!max_memory.empty()) {
    const auto bytes = parse_bytes(max_memory);
    if (!bytes || *bytes < (std::uint64_t{16} << 20)) {
      err << "--max-memory '" << max_memory
          << "': a number of bytes of at least 16M, with an optional K, M or G suffix\n";
      exit_code = kExitUsage;
      return std::nullopt;
    }
    o.max_memory = *bytes;
  }
  o.status_period = std::chrono::milliseconds(status_period_ms);
  o.shutdown_grace = std::chrono::milliseconds(grace_ms);
  o.idle_spin = std::chrono::microseconds(spin_us);
  o.intake_listener = intake == "listener";
  if (o.default_timeout_ms > o.max_timeout_ms) {
    err << "--default-timeout-ms " << o.default_timeout_ms << " is over --max-timeout-ms "
        << o.max_timeout_ms << "\n";
    exit_code = kExitUsage;
    return std::nullopt;
  }
  exit_code = kExitOk;
  return cl;
}

int run_server(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  int exit_code = kExitOk;
  const auto cl = parse_command_line(args, out, err, exit_code);
  if (!cl) return exit_code;

  // Before any thread exists, so every thread inherits the mask and only sigwait sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  if (const int rc = pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr); rc != 0) {
    err << "rstar-server: pthread_sigmask failed (" << rc << ")\n";
    return kExitFailure;
  }

  try {
    configure_logging(cl->log_level);
    spdlog::info("{}", wire::tune_allocator_for_large_samples());
    Server server(cl->options);
    server.start();

    std::atomic<bool> done{false};
    std::thread signals([&] {
      for (;;) {
        int sig = 0;
        if (sigwait(&stop_signals, &sig) != 0) continue;
        if (done.load()) return;
        if (!server.stop_requested()) {
          spdlog::info("{} received", signal_name(sig));
          server.request_stop();
        } else {
          spdlog::warn("{} received again: already stopping", signal_name(sig));
        }
      }
    });
    server.wait();
    done = true;
    pthread_kill(signals.native_handle(), SIGTERM);  // blocked everywhere: only wakes sigwait
    signals.join();
    spdlog::default_logger()->flush();
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    err << "rstar-server: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    err << "rstar-server: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace rstar::server
