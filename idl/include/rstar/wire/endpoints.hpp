#pragma once
// The typed endpoints the server and clients use: each writes or takes one topic's messages
// (messages.hpp) and converts at the boundary, once. Each endpoint owns its topic, its
// publisher or subscriber when it has partitions, and its writer or reader.
//
//   client:  RequestWriter, CancelWriter, ReplyReader (filtered to its own client id),
//            StatusReader, MapWriter (to share maps)
//   server:  RequestReader, CancelReader, ReplyWriter, MapReader, StatusWriter

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rstar/wire/dds.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::wire {

// ---- Topics and their QoS ---------------------------------------------------------------------

inline constexpr const char* kPlanRequestTopic = "rstar/plan_request";
inline constexpr const char* kPlanReplyTopic = "rstar/plan_reply";
inline constexpr const char* kCancelTopic = "rstar/cancel";
inline constexpr const char* kMapTopic = "rstar/map";
inline constexpr const char* kServerStatusTopic = "rstar/server_status";

/// The reader / writer QoS each endpoint uses unless EndpointOptions::qos replaces it.
namespace qos {
/// Reliable, keep-all, volatile, at most 32 samples held: when a server's reader is full the
/// client's write blocks, then throws dds::Error with kTimeout after 1 s (nothing is lost
/// silently, and the server never grows). Volatile: a request written before a server matched is
/// not delivered, so clients wait_for_readers first.
dds::Qos plan_request();
/// Reliable, keep-all, volatile, at most 32 samples held; writes block up to 1 s. A reply goes
/// only to readers matched when it is written, so a client creates its ReplyReader before its
/// RequestWriter and waits for both to match a server before its first request.
dds::Qos plan_reply();
/// Reliable, keep-all, volatile, at most 64 samples held.
dds::Qos cancel();
/// Reliable, transient-local, keep-last 1 per map id: a server that starts late receives the
/// newest version of every map still published; at most 64 maps held (a server's reader lifts
/// the instance limit and its MapStore holds 64 grids instead: rstar-server's server.cpp says why).
dds::Qos map();
/// Reliable, transient-local, keep-last 1 per server id, automatic liveliness with a 3 s lease:
/// a client that starts late sees every running server at once, and a server that dies goes
/// "not alive" within the lease (a killed server: about 2 s on loopback).
dds::Qos server_status();
/// The lease of server_status().
inline constexpr std::chrono::seconds kServerStatusLease{3};
}  // namespace qos

/// Where an endpoint lives and how it departs from its topic's defaults.
struct EndpointOptions {
  /// DDS partitions of the endpoint's publisher / subscriber; empty = the default partition.
  /// Endpoints only meet endpoints with a common partition: use one per fleet, or per test.
  std::vector<std::string> partitions;
  /// Replaces the endpoint's default reader or writer QoS (see namespace qos); policies it leaves
  /// unset come from the topic, which always has the default.
  std::optional<dds::Qos> qos;
  /// ReplyReader and CancelReader only: keep only samples with this client id; the others are
  /// dropped by DDS before they are stored or wake anyone.
  std::optional<Guid> client_id;
};

/// A sample as taken.
template <class Msg>
struct Received {
  Msg msg;
  /// ok, or why the sample could not become a valid Msg (an unknown algorithm, grid kind, ...);
  /// msg then holds at least the ids or the key, so the server can answer with
  /// to_reply(msg.client_id, msg.request_id, problem). Cyclone itself drops samples with such
  /// values on both sides, so this is a second line; the checks that matter for a request that
  /// arrived (sizes, values, parameters, start and goal) are to_job's.
  Validation problem;
  /// Map and ServerStatus: false when the instance went away (disposed, its writers left or
  /// lost liveliness); msg then holds at least the key (map_id / server_id). Always true for the
  /// keyless topics.
  bool alive = true;
  /// The writer's timestamp, ns since the Unix epoch.
  std::int64_t source_time_ns = 0;
  /// The instance handle of the writer that sent it (DDS's publication handle), as
  /// ReaderOf::matched_writers lists them.
  std::uint64_t publication = 0;
};

/// A writer a reader is matched with: its publication handle (Received::publication) and GUID,
/// whose first 12 bytes name its participant.
struct MatchedWriter {
  std::uint64_t publication = 0;
  Guid guid{};
};

/// Writes one topic's messages. Move-only; a moved-from endpoint may only be destroyed or assigned
/// to.
template <class Msg>
class WriterOf {
 public:
  explicit WriterOf(const dds::Participant& participant, const EndpointOptions& options = {});
  ~WriterOf();
  WriterOf(WriterOf&&) noexcept;
  WriterOf& operator=(WriterOf&&) noexcept;

  /// Converts and writes; large data is sent from the message's own buffers, not copied. For
  /// PlanRequestMsg an all-zero client_id is sent as this writer's GUID. Throws
  /// std::length_error for a message over the wire's bounds, dds::Error when DDS fails (code
  /// dds::Error::kTimeout when readers do not keep up: a client should treat it as busy).
  void write(const Msg& msg);
  /// Map and ServerStatus: the instance with msg's key is gone (readers see alive == false).
  void dispose(const Msg& key);
  /// Map and ServerStatus: this writer forgets the instance with msg's key (call after dispose),
  /// so that it stops counting against the topic's instance limits (64 maps) on either side.
  void unregister(const Msg& key);
  /// This writer's GUID: for the RequestWriter, the client id.
  Guid guid() const;
  /// Readers currently matched.
  std::uint32_t matched() const;
  /// Waits until at least `count` readers match; false on timeout.
  bool wait_for_readers(std::uint32_t count, std::chrono::nanoseconds timeout) const;
  /// Waits until every reader matched now has acknowledged every message written so far (all
  /// topics are reliable); false on timeout. Throws dds::Error when DDS fails otherwise.
  bool wait_for_acks(std::chrono::nanoseconds timeout) const;
  /// The GUIDs of the readers matched now (their first 12 bytes name their participant, as a
  /// client id's do).
  std::vector<Guid> matched_reader_guids() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Takes one topic's messages. Move-only, like WriterOf.
template <class Msg>
class ReaderOf {
 public:
  explicit ReaderOf(const dds::Participant& participant, const EndpointOptions& options = {});
  ~ReaderOf();
  ReaderOf(ReaderOf&&) noexcept;
  ReaderOf& operator=(ReaderOf&&) noexcept;

  /// Takes up to `max` samples and appends them to `out`; returns how many. 0 when there was
  /// nothing. Safe to call from any thread, as are all endpoint operations.
  std::size_t take(std::vector<Received<Msg>>& out, std::size_t max = 32);
  /// Holds while samples wait to be taken: attach it to a dds::WaitSet of the same participant.
  const dds::Entity& condition() const;
  /// Calls `on_data` from Cyclone's receive thread whenever samples arrive (it may take()), until
  /// clear_listener() or the reader's destruction; both wait for a call in progress to return.
  /// The callback holds up the delivery of every other sample to this participant while it runs:
  /// keep it short. An exception from it is swallowed. Replaces a listener set before.
  void set_listener(std::function<void()> on_data);
  /// Removes the data listener (a match listener stays).
  void clear_listener();
  /// Calls `on_matched` from Cyclone's discovery thread for every writer that matches this
  /// reader from now on, with its GUID asked for at once, while discovery lists it: a sample
  /// taken after its writer left (deleted right after writing) can still be told whose it is.
  /// Writers matched before the call are not reported (matched_writer_guids lists them). The
  /// same rules as set_listener's callback: short, no exception crosses; replaces one set
  /// before; nullptr removes it.
  void set_match_listener(std::function<void(const MatchedWriter&)> on_matched);
  /// Writers currently matched.
  std::uint32_t matched() const;
  /// The publication handles of the writers matched now: a writer that left (deleted, or its
  /// process gone and its lease expired) is no longer listed.
  std::vector<std::uint64_t> matched_writers() const;
  /// The writers matched now with their GUIDs (DDS discovery's word for who wrote a sample: a
  /// participant cannot choose the GUID another participant's writer has). One DDS call per
  /// writer: matched_writer_guid is the one to use per sample.
  std::vector<MatchedWriter> matched_writer_guids() const;
  /// The GUID of the matched writer with this publication handle; nullopt when it is not matched
  /// (it left). Like take(), it takes only this reader's own locks, which Cyclone does not hold
  /// while it runs a listener: safe from a listener and under a lock a listener waits for.
  std::optional<Guid> matched_writer_guid(std::uint64_t publication) const;
  bool wait_for_writers(std::uint32_t count, std::chrono::nanoseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

using RequestWriter = WriterOf<PlanRequestMsg>;
using RequestReader = ReaderOf<PlanRequestMsg>;
using ReplyWriter = WriterOf<PlanReplyMsg>;
using ReplyReader = ReaderOf<PlanReplyMsg>;
using CancelWriter = WriterOf<CancelMsg>;
using CancelReader = ReaderOf<CancelMsg>;
using MapWriter = WriterOf<MapMsg>;
using MapReader = ReaderOf<MapMsg>;
using StatusWriter = WriterOf<ServerStatusMsg>;
using StatusReader = ReaderOf<ServerStatusMsg>;

extern template class WriterOf<PlanRequestMsg>;
extern template class ReaderOf<PlanRequestMsg>;
extern template class WriterOf<PlanReplyMsg>;
extern template class ReaderOf<PlanReplyMsg>;
extern template class WriterOf<CancelMsg>;
extern template class ReaderOf<CancelMsg>;
extern template class WriterOf<MapMsg>;
extern template class ReaderOf<MapMsg>;
extern template class WriterOf<ServerStatusMsg>;
extern template class ReaderOf<ServerStatusMsg>;

}  // namespace rstar::wire
