#include "common/service.hpp"

#include <exception>

#include "common/context.hpp"

namespace rstar::cli {
namespace {

/// The servers cut longer timeouts to their --max-timeout-ms, 60 s by default.
constexpr std::chrono::milliseconds kServerMaxTimeout{60'000};
/// Beyond the planning timeout: queueing, transport and discovery.
constexpr std::chrono::milliseconds kReplyMargin{10'000};

}  // namespace

std::string where_text(const ConnectionOptions& options, std::uint32_t domain) {
  std::string text = "domain " + std::to_string(domain) + ", ";
  if (options.partitions.empty()) return text + "default partition";
  text += options.partitions.size() == 1 ? "partition" : "partitions";
  for (std::size_t i = 0; i < options.partitions.size(); ++i)
    text += (i == 0 ? " '" : ", '") + options.partitions[i] + "'";
  return text;
}

client::ClientOptions client_options(const ConnectionOptions& options) {
  client::ClientOptions o;
  o.domain = options.domain.value_or(client::kConfigDomain);
  o.partitions = options.partitions;
  o.security_dir = options.security;
  return o;
}

std::unique_ptr<client::Client> make_client(const ConnectionOptions& options, std::ostream& err) {
  try {
    return std::make_unique<client::Client>(client_options(options));
  } catch (const std::exception& e) {
    if (!options.security.empty())
      throw InputError("--security " + options.security + ": " + e.what());
    err << "error: DDS could not be set up (check CYCLONEDDS_URI and --domain): " << e.what()
        << '\n';
    return nullptr;
  }
}

std::unique_ptr<client::Client> connect(const ConnectionOptions& options, std::ostream& err) {
  std::unique_ptr<client::Client> c = make_client(options, err);
  if (!c) return nullptr;
  if (!c->wait_for_server(std::chrono::milliseconds(options.server_wait_ms))) {
    err << "error: no rstar server found within " << options.server_wait_ms << " ms on "
        << where_text(options, c->domain())
        << ". Start rstar-server with the same --domain / --partition / CYCLONEDDS_URI, wait "
           "longer with --server-wait-ms, or plan in this process with --local.\n";
    return nullptr;
  }
  return c;
}

std::chrono::milliseconds reply_wait(const ConnectionOptions& options,
                                     const PlannerOptions& planner) {
  if (options.reply_wait_ms > 0) return std::chrono::milliseconds(options.reply_wait_ms);
  const auto planning =
      planner.timeout_ms > 0 ? std::chrono::milliseconds(planner.timeout_ms) : kServerMaxTimeout;
  return planning + kReplyMargin;
}

void check_remote_planner_options(const PlannerOptions& planner) {
  if (planner.max_expansions > 0) {
    throw InputError(
        "--max-expansions is not carried by the service's requests; use --timeout-ms, or plan "
        "in this process with --local");
  }
}

client::Request make_request(const core::Query& query, const client::GridSource& grid,
                             const PlannerOptions& planner) {
  client::Request r;
  r.query = query;
  r.query.record_states = false;  // not carried
  r.grid = grid;
  r.planning_timeout = std::chrono::milliseconds(planner.timeout_ms);
  return r;
}

std::optional<core::PlanResult> to_plan_result(client::Result result) {
  const std::optional<core::Status> status = client::to_core(result.status);
  if (!status) return std::nullopt;
  core::PlanResult r;
  r.status = *status;
  r.message = std::move(result.message);
  r.path = std::move(result.path);
  r.telemetry = result.telemetry;
  return r;
}

int exit_code_for(client::Status status) {
  switch (status) {
    case client::Status::no_server:
    case client::Status::lost:
    case client::Status::server_lost:
      return kExitUnavailable;
    case client::Status::internal:
      return kExitInternal;
    default:
      return kExitRejected;
  }
}

std::string failure_text(const client::Result& result) {
  std::string text;
  switch (result.status) {
    case client::Status::no_server:
      text = "no server";
      break;
    case client::Status::lost:
      text = "no reply";
      break;
    case client::Status::server_lost:
      text = "server lost";
      break;
    default:
      text = "the server" + (result.server_id.empty() ? "" : " '" + result.server_id + "'") +
             " answered " + std::string(client::to_string(result.status));
  }
  if (!result.message.empty()) text += ": " + result.message;
  return text;
}

}  // namespace rstar::cli
