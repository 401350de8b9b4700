#pragma once
// What a load run measured, and its records file. LoadSummary is built from LoadSamples one by one,
// during the run (`rstar-client load`) or from a records file (`rstar-client report`): the same
// code on the same integer microseconds, so the report of a records file is the run's own summary.
// No Protobuf type appears here: the records are converted in load_report.cpp.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "load/histogram.hpp"
#include "load/load_engine.hpp"

namespace rstar::cli {

/// How a run was set up, as its summary states it and its records file's header keeps it.
struct LoadSettings {
  LoadMode mode = LoadMode::closed;
  std::uint64_t concurrency = 0;
  double rate = 0;
  double duration_s = 0;
  std::uint64_t requests = 0;
  double warmup_s = 0;
  std::uint64_t reply_wait_ms = 0;
  std::string workload;
  bool map_ref = false;
  std::string planner;  ///< "rstar tail_safe, costs 10,14, seed 1"

  std::map<std::string, std::string> to_attributes() const;
  /// Throws InputError for attributes that are not a load run's.
  static LoadSettings from_attributes(const std::map<std::string, std::string>& attributes);
  /// As the records file will give them back (numbers printed and parsed once).
  LoadSettings round_tripped() const { return from_attributes(to_attributes()); }
};

class LoadSummary {
 public:
  void add(const LoadSample& sample);

  /// Measured requests.
  std::uint64_t requests() const { return requests_; }
  /// Requests a server answered (any status).
  std::uint64_t replies() const { return replies_; }
  /// Sent, but no reply by the deadline.
  std::uint64_t lost() const { return lost_; }
  /// Never sent: no server was matched by the deadline.
  std::uint64_t no_server() const { return no_server_; }
  /// Sent, but the server went away and no other live server could take it (server_lost).
  std::uint64_t server_lost() const { return server_lost_; }
  /// Replies from the first server a request was sent to, and after a failover to another:
  /// with lost and server_lost they add up to every request sent.
  std::uint64_t first_server() const { return first_server_; }
  std::uint64_t after_failover() const { return after_failover_; }
  /// ok, but the path failed core::check_path.
  std::uint64_t invalid_paths() const { return invalid_paths_; }
  /// Everything but ok and no_path (lost and no_server included).
  std::uint64_t errors() const { return errors_; }
  const std::map<std::string, std::uint64_t>& statuses() const { return statuses_; }
  /// Replies per answering server.
  const std::map<std::string, std::uint64_t>& servers() const { return servers_; }

  /// Over the replies, in µs: scheduled to reply (open loop: from the Poisson arrival, so a late
  /// send counts), the server's planning time, its queue wait, the rest of send to reply
  /// (transport, (de)serialisation, the server's intake), and scheduled to sent.
  const Histogram& end_to_end() const { return end_to_end_; }
  const Histogram& planning() const { return planning_; }
  const Histogram& queue_wait() const { return queue_wait_; }
  const Histogram& transport() const { return transport_; }
  const Histogram& send_lag() const { return send_lag_; }

  /// From the start of measurement to the last reply, µs.
  std::int64_t last_reply_us() const { return last_reply_us_; }
  /// Replies per second over that span; 0 without replies.
  double throughput() const;

 private:
  std::uint64_t requests_ = 0;
  std::uint64_t replies_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t no_server_ = 0;
  std::uint64_t server_lost_ = 0;
  std::uint64_t first_server_ = 0;
  std::uint64_t after_failover_ = 0;
  std::uint64_t invalid_paths_ = 0;
  std::uint64_t errors_ = 0;
  std::map<std::string, std::uint64_t> statuses_;
  std::map<std::string, std::uint64_t> servers_;
  Histogram end_to_end_;
  Histogram planning_;
  Histogram queue_wait_;
  Histogram transport_;
  Histogram send_lag_;
  std::int64_t last_reply_us_ = 0;
};

void write_summary_text(std::ostream& out, const LoadSettings& settings,
                        const LoadSummary& summary);
/// One JSON object (pretty-printed, newline-terminated).
void write_summary_json(std::ostream& out, const LoadSettings& settings,
                        const LoadSummary& summary);

/// The exit code a run with this summary ends with (common/context.hpp), and why, for a person:
/// lost or unsent requests kExitUnavailable, an internal error or an invalid path kExitInternal, a
/// refusal (busy, ...) kExitRejected, another planning outcome than ok kExitNotOk; else kExitOk
/// with an empty reason.
struct LoadVerdict {
  int code = 0;
  std::string reason;
};
LoadVerdict verdict(const LoadSummary& summary, const LoadSettings& settings);

/// Writes a load records file: a header of kind "load" with the settings as attributes, then one
/// record per sample, each flushed. Not thread-safe (the engine serialises its observer's calls).
class LoadRecordWriter {
 public:
  /// Throws InputError when the file cannot be created.
  LoadRecordWriter(const std::filesystem::path& file, const LoadSettings& settings,
                   const std::string& tool_version, const std::string& description);
  ~LoadRecordWriter();
  LoadRecordWriter(const LoadRecordWriter&) = delete;
  LoadRecordWriter& operator=(const LoadRecordWriter&) = delete;
  /// Throws std::runtime_error when the record cannot be written whole.
  void write(const LoadSample& sample);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A load records file read back, up to the first damage.
struct LoadRecords {
  LoadSettings settings;
  std::string description;
  std::string tool_version;
  std::vector<LoadSample> samples;
  /// Empty when the file is whole; otherwise what is wrong and where it stopped.
  std::string problem;
};
/// Throws InputError for a file that cannot be read, is no records file, or is not a load run's.
LoadRecords read_load_records(const std::filesystem::path& file);

/// One row per sample, a header first.
void write_samples_csv(std::ostream& out, const std::vector<LoadSample>& samples);
/// One JSON object per line per sample (JSON Lines).
void write_samples_jsonl(std::ostream& out, const std::vector<LoadSample>& samples);

}  // namespace rstar::cli
