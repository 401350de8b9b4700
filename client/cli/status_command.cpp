#include <CLI/CLI.hpp>
#include <chrono>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/run_cli.hpp"
#include "cli/service.hpp"
#include "rstar/client/client.hpp"

namespace rstar::cli {
namespace {

using Clock = std::chrono::steady_clock;

void write_table(std::ostream& out, const std::vector<client::ServerInfo>& servers) {
  const std::vector<std::string> header = {"SERVER",   "HOST",   "PID",       "VERSION",
                                           "WORKERS",  "QUEUE",  "IN_FLIGHT", "SERVED",
                                           "REJECTED", "P50_US", "P99_US",    "MAX_CELLS"};
  std::vector<std::vector<std::string>> rows;
  for (const client::ServerInfo& s : servers) {
    rows.push_back({s.id, s.host, std::to_string(s.pid), s.version, std::to_string(s.workers),
                    std::to_string(s.queue_depth) + "/" + std::to_string(s.queue_capacity),
                    std::to_string(s.in_flight), std::to_string(s.served),
                    std::to_string(s.rejected), std::to_string(s.latency_p50_us),
                    std::to_string(s.latency_p99_us), std::to_string(s.max_cells)});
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
                    {"max_path_cells", s.max_path_cells}});
  }
  out << list.dump(2) << '\n';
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
                   "How long to wait for servers to appear and report; the list is printed as "
                   "soon as every matched server has reported")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{3'600'000}))
      ->capture_default_str();
  status->footer(
      "Columns: QUEUE is waiting/capacity; P50_US and P99_US are the server's request latency\n"
      "(arrival to reply) over its last window; MAX_CELLS the largest grid it accepts.\n"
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
