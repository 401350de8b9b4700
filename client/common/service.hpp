#pragma once
// The commands' DDS path: a client on the domain and partitions the options name, the wait for a
// server, and the mapping of service outcomes to messages and exit codes. The printing is the
// local path's (report.hpp), so both print the same thing.

#include <chrono>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "common/connection_options.hpp"
#include "common/planner_options.hpp"
#include "rstar/client/client.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::cli {

/// The client library's options for these: domain, partitions, security.
client::ClientOptions client_options(const ConnectionOptions& options);

/// The client these options make. Throws InputError when --security is given and DDS Security
/// refuses it (missing or altered documents, an identity the CAs do not know, permissions that do
/// not grant the client's endpoints); prints why to `err` and returns nullptr when DDS could not
/// be set up otherwise.
std::unique_ptr<client::Client> make_client(const ConnectionOptions& options, std::ostream& err);

/// A client connected to at least one server, or nullptr after printing why not to `err` (DDS
/// could not be set up, or no server matched within --server-wait-ms). Throws as make_client.
std::unique_ptr<client::Client> connect(const ConnectionOptions& options, std::ostream& err);

/// "domain 7, default partition" / "domain 7, partitions 'a', 'b'".
std::string where_text(const ConnectionOptions& options, std::uint32_t domain);

/// How long to wait for one reply (see ConnectionOptions::reply_wait_ms).
std::chrono::milliseconds reply_wait(const ConnectionOptions& options,
                                     const PlannerOptions& planner);

/// Throws InputError for a planner option the wire does not carry (--max-expansions).
void check_remote_planner_options(const PlannerOptions& planner);

/// The request the local path would plan, for the service.
client::Request make_request(const core::Query& query, const client::GridSource& grid,
                             const PlannerOptions& planner);

/// The planning outcome of a result, as the local path has it; nullopt when the service did not
/// plan (busy, unknown map, no server, ...).
std::optional<core::PlanResult> to_plan_result(client::Result result);

/// Exit code for a result the service did not plan: kExitUnavailable for no_server and lost,
/// kExitInternal for internal, kExitRejected otherwise.
int exit_code_for(client::Status status);

/// "the server answered busy: <message>" and the like, without a trailing newline.
std::string failure_text(const client::Result& result);

}  // namespace rstar::cli
