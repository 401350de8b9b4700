#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.hpp"
#include "cli/run_cli.hpp"
#include "common/service.hpp"
#include "rstar/client/client.hpp"

namespace rstar::cli {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

void write_table(std::ostream& out, const std::vector<client::ServerInfo>& servers) {
  const std::vector<std::string> header = {
      "SERVER",   "HOST", "PID",       "VERSION", "WORKERS", "QUEUE",     "IN_FLIGHT", "SERVED",
      "REJECTED", "SHED", "FORBIDDEN", "P50_US",  "P99_US",  "MAX_CELLS", "MEMORY_MB"};
  std::vector<std::vector<std::string>> rows;
  for (const client::ServerInfo& s : servers) {
    rows.push_back(
        {s.id, s.host, std::to_string(s.pid), s.version, std::to_string(s.workers),
         std::to_string(s.queue_depth) + "/" + std::to_string(s.queue_capacity),
         std::to_string(s.in_flight), std::to_string(s.served), std::to_string(s.rejected),
         std::to_string(s.shed), std::to_string(s.forbidden), std::to_string(s.latency_p50_us),
         std::to_string(s.latency_p99_us), std::to_string(s.max_cells),
         std::to_string(s.memory_in_use >> 20) + "/" + std::to_string(s.memory_budget >> 20)});
  }
  std::vector<std::size_t> widths(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    widths[c] = header[c].size();
    for (const auto& row : rows)
      widths[c] = std::max(widths[c], row[c].size());
  }
  auto write_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c > 0) line += "  ";
      line += row[c];
      if (c + 1 < row.size()) line.append(widths[c] - row[c].size(), ' ');
    }
    out << line << '\n';
  };
  write_row(header);
  for (const auto& row : rows)
    write_row(row);
}

void write_json(std::ostream& out, const std::vector<client::ServerInfo>& servers) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const client::ServerInfo& s : servers) {
    list.push_back({{"server_id", s.id},
                    {"host", s.host},
                    {"pid", s.pid},
                    {"version", s.version},
                    {"workers", s.workers},
                    {"queue_depth", s.queue_depth},
                    {"queue_capacity", s.queue_capacity},
                    {"in_flight", s.in_flight},
                    {"served", s.served},
                    {"rejected", s.rejected},
                    {"latency_p50_us", s.latency_p50_us},
                    {"latency_p99_us", s.latency_p99_us},
                    {"max_cells", s.max_cells},
                    {"max_path_cells", s.max_path_cells},
                    {"partition", s.partition},
                    {"clients", s.clients},
                    {"duplicates", s.duplicates},
                    {"abandoned", s.abandoned},
                    {"shed", s.shed},
                    {"reply_failures", s.reply_failures},
                    {"forbidden", s.forbidden},
                    {"maps_refused", s.maps_refused},
                    {"memory_in_use", s.memory_in_use},
                    {"memory_budget", s.memory_budget}});
  }
  out << list.dump(2) << '\n';
}

/// The servers' next reports after `first`: a status read at once is the one each server last
/// published, up to a status period old (a plan made just before is not in it yet). Waits until
/// every server in `first` has written a newer one (by its own timestamp, so clocks need not
/// agree) or is gone, or `left()` runs out; then the latest of each.
template <class Left>
std::vector<client::ServerInfo> next_reports(client::Client& service,
                                             const std::vector<client::ServerInfo>& first,
                                             Left left) {
  std::map<std::string, std::int64_t> seen;
  for (const client::ServerInfo& s : first)
    seen[s.id] = s.updated_ns;
  std::vector<client::ServerInfo> now = first;
  for (;;) {
    const bool all_newer = std::all_of(seen.begin(), seen.end(), [&](const auto& entry) {
      const auto it = std::find_if(
          now.begin(), now.end(), [&](const client::ServerInfo& s) { return s.id == entry.first; });
      return it == now.end() || it->updated_ns != entry.second;
    });
    if (all_newer || left() <= std::chrono::milliseconds::zero()) return now;
    std::this_thread::sleep_for(std::min<std::chrono::milliseconds>(left(), 20ms));
    now = service.servers();
  }
}

}  // namespace

CLI::App* add_status_command(CLI::App& app, StatusCommand& command) {
  CLI::App* status = app.add_subcommand(
      "status", "List the live rstar servers with their load and limits (over DDS)");
  add_connection_options(*status, command.connection, /*planning=*/false);
  status->add_option("--format,-f", command.format, "Output: text (a table) or json (an array)")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  status
      ->add_option("--wait-ms", command.wait_ms,
                   "How long to wait for servers to appear and report: the list is printed as "
                   "soon as every matched server has sent its next report (with --cached: has "
                   "reported at all), or when this runs out, with what each sent last")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{3'600'000}))
      ->capture_default_str();
  status->add_flag("--cached", command.cached,
                   "Print each server's status as first received (up to one status period old: "
                   "1 s by default) instead of waiting for its next one");
  status->footer(
      "Columns: QUEUE is waiting/capacity; P50_US and P99_US are the server's request latency\n"
      "(arrival to reply) over its last window; MAX_CELLS the largest grid it accepts; SHED the\n"
      "requests it dropped unanswered because its limit of replies waiting to be written was\n"
      "reached (0 unless a client stops taking its replies while others flood it); FORBIDDEN\n"
      "the requests and cancels it refused because their client id was not their sender's;\n"
      "MEMORY_MB its committed memory (maps, held grids, workspaces) over its --max-memory.\n"
      "The figures are each server's first report after the command starts: it waits, within\n"
      "--wait-ms, up to one status period for it (1 s by default); a server that reports less\n"
      "often than --wait-ms is printed as it last reported. --cached prints the last at once.\n"
      "\n"
      "Examples:\n"
      "  rstar-client status\n"
      "  rstar-client status --domain 7 --format json --wait-ms 500\n"
      "\n"
      "Exit codes: 0 at least one server listed, 2 bad command line, 3 no server within\n"
      "--wait-ms (the JSON output is then []).");
  return status;
}

int run_status(const StatusCommand& command, Context& context) {
  ConnectionOptions connection = command.connection;
  const auto deadline = Clock::now() + std::chrono::milliseconds(command.wait_ms);
  const std::unique_ptr<client::Client> service = make_client(connection, context.err);
  if (!service) return kExitUnavailable;
  const auto left = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
        std::max(Clock::duration::zero(), deadline - Clock::now()));
  };
  std::vector<client::ServerInfo> servers;
  if (service->wait_for_server(left())) servers = service->servers(left());
  if (!command.cached && !servers.empty()) servers = next_reports(*service, servers, left);
  if (command.format == "json") {
    write_json(context.out, servers);
  } else if (!servers.empty()) {
    write_table(context.out, servers);
  }
  if (servers.empty()) {
    context.err << "error: no rstar server found within " << command.wait_ms << " ms on "
                << where_text(connection, service->domain()) << '\n';
    return kExitUnavailable;
  }
  return kExitOk;
}

}  // namespace rstar::cli
