// The records reader (rstar::records) on any bytes. Invariants: a refusal is a std::runtime_error
// naming the file; a file that reads has an rstar header of a known version; valid_bytes never
// exceeds the input and covers it all when the file is complete; the prefix of valid_bytes reads
// back complete with the same messages (that is where an appender continues); and what was read,
// written again the way RecordWriter writes it, reads back to the same messages.

#include <google/protobuf/util/delimited_message_util.h>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "rstar/records/records.hpp"

namespace {

using rstar::records::ReadResult;

/// Deterministic bytes of a message (map fields in key order), for comparisons.
std::string bytes_of(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  m.SerializeToCodedStream(&coded);
  coded.Trim();
  return out;
}

bool same(const ReadResult& a, const ReadResult& b) {
  if (bytes_of(a.header) != bytes_of(b.header) || a.records.size() != b.records.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    if (bytes_of(a.records[i]) != bytes_of(b.records[i])) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rstar::records;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  ReadResult result;
  try {
    result = parse_records(bytes, "fuzz.pb");
  } catch (const std::runtime_error& e) {
    const std::string_view what = e.what();
    RSTAR_FUZZ_REQUIRE(what.starts_with("records file fuzz.pb: "),
                       "error without the file: " + std::string(what));
    return 0;
  }
  RSTAR_FUZZ_REQUIRE(result.header.format() == kFormat, "a foreign header was accepted");
  RSTAR_FUZZ_REQUIRE(result.header.format_version() <= kFormatVersion,
                     "a newer format version was accepted");
  RSTAR_FUZZ_REQUIRE(result.valid_bytes <= size, "valid_bytes beyond the input");
  RSTAR_FUZZ_REQUIRE(result.complete == result.problem.empty(),
                     "complete and problem disagree: " + result.problem);
  RSTAR_FUZZ_REQUIRE(!result.complete || result.valid_bytes == size,
                     "complete, yet bytes after the last record");

  const ReadResult prefix = parse_records(bytes.substr(0, result.valid_bytes), "prefix.pb");
  RSTAR_FUZZ_REQUIRE(prefix.complete, "the valid prefix is not complete: " + prefix.problem);
  RSTAR_FUZZ_REQUIRE(prefix.valid_bytes == result.valid_bytes, "the valid prefix shrank");
  RSTAR_FUZZ_REQUIRE(same(prefix, result), "the valid prefix reads differently");

  std::ostringstream out;
  RSTAR_FUZZ_REQUIRE(google::protobuf::util::SerializeDelimitedToOstream(result.header, &out),
                     "the header does not serialise");
  for (const RunRecord& r : result.records) {
    RSTAR_FUZZ_REQUIRE(google::protobuf::util::SerializeDelimitedToOstream(r, &out),
                       "a record does not serialise");
  }
  const std::string written = out.str();
  const ReadResult again = parse_records(written, "written.pb");
  RSTAR_FUZZ_REQUIRE(again.complete && again.valid_bytes == written.size(),
                     "what was written does not read back whole: " + again.problem);
  RSTAR_FUZZ_REQUIRE(same(again, result), "what was written reads back differently");
  return 0;
}
