#pragma once
// The client of the planning service: sends plan requests over DDS to whichever rstar servers
// share its domain and partitions, and routes each reply to the call that is waiting for it.
// Plain C++: no DDS type, no wire type (a Participant is an opaque handle).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "rstar/client/request.hpp"
#include "rstar/core/grid.hpp"

namespace rstar::client {

/// For a program that sends or receives grids inline: sets glibc's malloc up, process-wide, to
/// serve blocks of up to 32 MiB from its heaps and keep what is freed, so that the buffers of
/// each inline grid (hundreds of kB, several times per request) reuse memory already mapped
/// rather than, as glibc's defaults can fall into, being handed back and faulted in again per
/// request. Call once at the start of main, before other threads; rstar-client and rstar-server
/// do (what it gains: tests/README.md, "The service"). The price: freed memory stays with the
/// process, up to its peak use. Does nothing with RSTAR_MALLOC_TUNING=off or when the environment
/// sets glibc's thresholds itself; throws std::invalid_argument for another RSTAR_MALLOC_TUNING
/// value than on / off. Returns what it did.
std::string tune_allocator_for_large_grids();

/// The domain that CYCLONEDDS_URI configures (domain 0 unless it says otherwise).
inline constexpr std::uint32_t kConfigDomain = 0xFFFF'FFFFu;

/// Entry to a DDS domain, shared by the clients given it (one participant per process is the DDS
/// norm; each Client otherwise makes its own). Copies share the same participant; it goes away
/// with the last copy and the last client using it. Cyclone reads CYCLONEDDS_URI when the first
/// participant of a domain is created.
class Participant {
 public:
  /// Throws std::runtime_error when DDS cannot join the domain. With a security_dir (see
  /// ClientOptions::security_dir) the participant uses DDS Security; a refused identity or
  /// document throws std::runtime_error saying which directory and what to check.
  explicit Participant(std::uint32_t domain = kConfigDomain,
                       const std::filesystem::path& security_dir = {});
  /// The domain id actually joined.
  std::uint32_t domain() const;

 private:
  friend class Client;
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// How a Client is set up. Every member has a default initializer, so a designated initializer
/// may name any of them (`Client client({.domain = 7});`) without -Wmissing-field-initializers.
struct ClientOptions {
  /// The domain of the client's own participant (ignored when a Participant is given).
  std::uint32_t domain = kConfigDomain;
  /// DDS Security for the client's own participant (ignored when a Participant is given): a
  /// directory with identity_ca.pem, cert.pem, key.pem, permissions_ca.pem, governance.p7s and
  /// permissions.p7s (server/README.md, "Secure mode"); empty = no security. The plugins are looked
  /// for in RSTAR_SECURITY_PLUGINS, else Debian's libddsc0debian folder.
  std::filesystem::path security_dir{};
  /// DDS partitions of every endpoint; empty = the default partition. A client meets only the
  /// servers with a partition in common.
  std::vector<std::string> partitions{};
  /// How long plan / plan_async wait for a reply when the call does not say.
  std::chrono::milliseconds default_timeout{30'000};
  /// Send each request to one server chosen from the ServerStatus topic (see Client). False:
  /// always send on the common partitions, where every matched server receives it (right with
  /// exactly one server).
  bool choose_server = true;
};

/// One client of the service. Thread-safe: any number of threads may plan at once, and many
/// requests may be in flight; one dispatch thread takes the replies and completes each request
/// once, by its request id. A request whose deadline passes is completed with no_server (nothing
/// was sent: no server was matched in time) or lost (a cancel is sent to the servers), and
/// forgotten: a reply that comes later is dropped. Destroying the client completes every
/// outstanding request with cancelled (and cancels it on the servers).
///
/// Choosing a server: each request goes to one live server (its ServerStatus instance alive),
/// the least loaded by (queue depth + in flight + this client's requests outstanding there) /
/// workers, equals taken in turn, on that server's own partition (one writer per server, made
/// when its status appears and deleted when it goes). When that server goes away, every request
/// outstanding there is re-sent with the same ids to another live server if its deadline has
/// not passed, else it ends server_lost; the first reply wins and a later one is dropped (counted
/// by dropped_replies). Until a status is seen (or with choose_server off) a request goes on the
/// common partitions, where every matched server receives it: right with exactly one server; with
/// several matched and no status yet the client waits up to a second for one.
class Client {
 public:
  /// A client with its own participant on options.domain. Throws std::runtime_error when DDS
  /// cannot be set up, including when DDS Security refuses the participant or one of the
  /// client's endpoints (permissions that do not grant publishing requests, for one).
  explicit Client(ClientOptions options = {});
  /// A client on a participant shared with others.
  Client(Participant participant, ClientOptions options = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Plans and waits for the reply: at most `timeout` in all, server discovery included.
  /// Throws std::invalid_argument for a request the wire cannot express (a cost model other than
  /// octile or integers, an id not from new_request_id or already in flight); every other outcome
  /// is a Result.
  Result plan(const Request& request, std::chrono::milliseconds timeout);
  /// As above with ClientOptions::default_timeout.
  Result plan(const Request& request);

  /// Sends the request and returns at once; the future completes as plan would return. When no
  /// server is matched yet, the request is sent as soon as one is (or ends no_server at the
  /// deadline). May block up to about a second while a server's request queue is full, after
  /// which the future holds busy. Throws as plan does.
  std::future<Result> plan_async(Request request, std::chrono::milliseconds timeout);
  std::future<Result> plan_async(Request request);

  /// A fresh request id, for a Request whose caller wants to cancel it.
  std::uint64_t new_request_id();
  /// Asks the servers to stop the request; its reply then says cancelled (or the outcome, if it
  /// had finished). Does nothing for an id that is not in flight.
  void cancel(std::uint64_t request_id);

  /// Publishes a map the servers keep and requests can name by MapRef. Version ≥ 1, increasing
  /// with every change of the map. A server that starts later still receives the newest version
  /// of every map this client has published, as long as the client lives. Throws
  /// std::invalid_argument for an empty or over-long id, version 0, or a grid over the wire's
  /// bounds; std::runtime_error when DDS cannot take the map in time (a matched server that
  /// stopped taking data, or died within its lease, leaves some tens of kB of maps
  /// unacknowledged before writes time out).
  void publish_map(const std::string& id, std::uint32_t version, const core::Grid& grid);
  void publish_map(const std::string& id, std::uint32_t version, const OccupancyGrid& grid);
  /// The map goes away on the servers (requests naming it get unknown_map).
  void withdraw_map(const std::string& id);
  /// Waits until every server known (matched, or listed by its status) has a map reader matched
  /// and that reader has received every map this client has published (DDS acknowledged them): a
  /// request sent after it returns true finds those maps there, unless the server refused one (too
  /// large for its limits: the request then says so). A map and a request travel on different
  /// topics, which DDS does not order, so without this a request sent right after publish_map may
  /// reach a server first and end unknown_map. False when some server has not within the timeout
  /// (one that stopped, or died before its lease ran out, never does). True at once when no server
  /// is matched: call wait_for_server first. DDS (Cyclone) waits only for readers that have
  /// answered this writer once, which a server's map reader does within moments of matching: one
  /// that matched in those moments can be left out, and a request it answers unknown_map can be
  /// sent again.
  bool wait_for_maps(std::chrono::milliseconds timeout);

  /// Waits until a server is matched both ways (it can take our requests, we can take its
  /// replies); false when none is within the timeout. With choose_server, it then gives every
  /// matched server up to 1 s more (within the timeout) to be routed to (its status seen, a writer
  /// on its own partition matched), so that a burst sent next spreads over all of them.
  bool wait_for_server(std::chrono::milliseconds timeout);
  /// Servers matched both ways now.
  std::size_t matched_servers() const;
  /// The live servers, by id, as their latest status says. Waits up to `settle` until at least
  /// one is listed and every matched server is (statuses arrive shortly after matching).
  std::vector<ServerInfo> servers(std::chrono::milliseconds settle = std::chrono::milliseconds(0));

  /// Requests in flight: submitted and neither answered nor expired.
  std::size_t pending() const;
  /// Replies dropped because no request was waiting for them (late, or a second server's).
  std::uint64_t dropped_replies() const;
  /// Requests written again because a write timed out (to another server, or to the same one
  /// within the write patience).
  std::uint64_t rewritten_requests() const;
  /// The domain this client is on.
  std::uint32_t domain() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rstar::client
