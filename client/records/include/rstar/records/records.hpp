#pragma once
// Records files: one FileHeader, then RunRecords, each length-delimited (see rstar_records.proto).
// The writer flushes every record, so a killed writer leaves a file that reads back up to its last
// whole record; the reader stops at the first damaged byte and says where.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "rstar/records/rstar_records.pb.h"

namespace rstar::records {

inline constexpr const char* kFormat = "rstar.records";
inline constexpr std::uint32_t kFormatVersion = 1;

/// A header with format, format_version, created time and the given kind filled in.
FileHeader make_header(const std::string& kind, const std::string& tool_version,
                       const std::string& description);

/// Appends records to a file; every write is flushed before it returns. Not thread-safe: callers
/// that write from several threads serialise the calls.
class RecordWriter {
 public:
  /// Creates (or truncates) `file` and writes the header. Throws std::runtime_error when the file
  /// cannot be written.
  static RecordWriter create(const std::filesystem::path& file, const FileHeader& header);
  /// Opens an existing records file for appending after its first `valid_bytes` bytes (as
  /// ReadResult reports them): a partial record left by a kill is cut off first.
  static RecordWriter append(const std::filesystem::path& file, std::uint64_t valid_bytes);

  /// Throws std::runtime_error when the record cannot be written whole.
  void write(const RunRecord& record);
  std::uint64_t records_written() const { return written_; }

 private:
  RecordWriter(std::filesystem::path file, std::ofstream out);
  std::filesystem::path file_;
  std::ofstream out_;
  std::uint64_t written_ = 0;
};

/// What a records file held, up to the first damage.
struct ReadResult {
  FileHeader header;
  std::vector<RunRecord> records;
  /// Bytes of whole messages from the start of the file: where an appender continues.
  std::uint64_t valid_bytes = 0;
  /// False when the file ends inside a record or a record does not parse.
  bool complete = true;
  /// Empty when complete, else e.g. "records file runs.pb: truncated after 12 records at byte
  /// 2048 (of 2101)".
  std::string problem;
};

/// Reads a whole records file. Throws std::runtime_error when the file cannot be opened, lacks a
/// readable header, is not a records file, or has a newer format_version than this reader; damage
/// after the header is reported in the result, not thrown.
ReadResult read_records(const std::filesystem::path& file);
/// The same for a records file already in memory; `source` names it in messages.
ReadResult parse_records(std::string_view bytes, const std::string& source);

}  // namespace rstar::records
