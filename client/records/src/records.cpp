#include "rstar/records/records.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>

#include <chrono>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace rstar::records {
namespace {

std::string quoted(const std::filesystem::path& file) {
  return "records file " + file.string();
}

}  // namespace

FileHeader make_header(const std::string& kind, const std::string& tool_version,
                       const std::string& description) {
  FileHeader header;
  header.set_format(kFormat);
  header.set_format_version(kFormatVersion);
  header.set_tool_version(tool_version);
  header.set_created_unix_us(std::chrono::duration_cast<std::chrono::microseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count());
  header.set_kind(kind);
  header.set_description(description);
  return header;
}

RecordWriter::RecordWriter(std::filesystem::path file, std::ofstream out)
    : file_(std::move(file)), out_(std::move(out)) {}

RecordWriter RecordWriter::create(const std::filesystem::path& file, const FileHeader& header) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot create " + quoted(file));
  if (!google::protobuf::util::SerializeDelimitedToOstream(header, &out) || !out.flush()) {
    throw std::runtime_error("cannot write the header of " + quoted(file));
  }
  return RecordWriter(file, std::move(out));
}

RecordWriter RecordWriter::append(const std::filesystem::path& file, std::uint64_t valid_bytes) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) throw std::runtime_error("cannot open " + quoted(file) + ": " + ec.message());
  if (valid_bytes > size) {
    throw std::runtime_error(quoted(file) + " is shorter than its " + std::to_string(valid_bytes) +
                             " valid bytes");
  }
  if (valid_bytes < size) {
    std::filesystem::resize_file(file, valid_bytes, ec);
    if (ec) throw std::runtime_error("cannot cut " + quoted(file) + ": " + ec.message());
  }
  std::ofstream out(file, std::ios::binary | std::ios::app);
  if (!out) throw std::runtime_error("cannot append to " + quoted(file));
  return RecordWriter(file, std::move(out));
}

void RecordWriter::write(const RunRecord& record) {
  // One buffered write, then a flush: the bytes reach the file together.
  if (!google::protobuf::util::SerializeDelimitedToOstream(record, &out_) || !out_.flush()) {
    throw std::runtime_error("cannot write to " + quoted(file_));
  }
  ++written_;
}

ReadResult read_records(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + quoted(file));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read " + quoted(file));
  return parse_records(bytes, file.string());
}

ReadResult parse_records(std::string_view bytes, const std::string& source) {
  const std::string name = "records file " + source;
  // Protobuf's streams count in int.
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::runtime_error(name + ": " + std::to_string(bytes.size()) +
                             " bytes; a records file may hold at most 2 GiB");
  }
  google::protobuf::io::ArrayInputStream array(bytes.data(), static_cast<int>(bytes.size()));
  google::protobuf::io::CodedInputStream coded(&array);
  ReadResult result;
  bool clean_eof = false;
  if (!google::protobuf::util::ParseDelimitedFromCodedStream(&result.header, &coded, &clean_eof)) {
    throw std::runtime_error(name + (bytes.empty() || clean_eof
                                         ? ": empty, no header"
                                         : ": the header is damaged or not a header"));
  }
  if (result.header.format() != kFormat) {
    throw std::runtime_error(name + ": not an rstar records file (format '" +
                             result.header.format() + "')");
  }
  if (result.header.format_version() > kFormatVersion) {
    throw std::runtime_error(name + ": format version " +
                             std::to_string(result.header.format_version()) +
                             " is newer than this reader's " + std::to_string(kFormatVersion));
  }
  result.valid_bytes = static_cast<std::uint64_t>(coded.CurrentPosition());
  for (;;) {
    RunRecord record;
    if (!google::protobuf::util::ParseDelimitedFromCodedStream(&record, &coded, &clean_eof)) {
      // clean_eof only says that no byte of a length was read: a malformed length (a varint of
      // more than five bytes) is refused without being consumed, and bytes are left over.
      if (!clean_eof || result.valid_bytes != bytes.size()) {
        result.complete = false;
        result.problem = name + ": truncated after " + std::to_string(result.records.size()) +
                         " records at byte " + std::to_string(result.valid_bytes) + " (of " +
                         std::to_string(bytes.size()) + ")";
      }
      break;
    }
    result.records.push_back(std::move(record));
    result.valid_bytes = static_cast<std::uint64_t>(coded.CurrentPosition());
  }
  return result;
}

}  // namespace rstar::records
