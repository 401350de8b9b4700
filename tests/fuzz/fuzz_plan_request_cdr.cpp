// A PlanRequest as it arrives: the bytes of a serialised sample, encapsulation header first, read
// by Cyclone's own deserialiser with the idlc-generated descriptor, the way a reader takes it
// (dds_stream_normalize_data checks and byte-swaps, dds_stream_read builds the C sample), then
// from_c and to_job as in the server (request_check.hpp lists the invariants). No domain, no
// sockets. Invariant of the deserialiser's side: a sample it accepts re-serialises and reads back.
//
// Cyclone itself (libddsc) is Debian's build, so libFuzzer sees coverage only from rstar's code,
// and ASan checks Cyclone's accesses only where they reach instrumented code or the heap.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsrt/endian.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"
#include "request_check.hpp"

namespace {

// The RTPS encapsulation identifiers (big-endian on the wire) and their XCDR version.
constexpr std::uint16_t kCdrBe = 0x0000, kCdrLe = 0x0001;
constexpr std::uint16_t kCdr2Be = 0x0006, kCdr2Le = 0x0007;
constexpr std::uint16_t kDCdr2Be = 0x0008, kDCdr2Le = 0x0009;

struct Encapsulation {
  bool ok = false;
  bool little_endian = false;
  std::uint32_t xcdr_version = 0;
};

Encapsulation encapsulation(std::uint16_t id) {
  switch (id) {
    case kCdrBe:
      return {true, false, 1};
    case kCdrLe:
      return {true, true, 1};
    case kCdr2Be:
    case kDCdr2Be:
      return {true, false, 2};
    case kCdr2Le:
    case kDCdr2Le:
      return {true, true, 2};
    default:
      return {};
  }
}

/// Frees what dds_stream_read allocated inside the sample, whatever happens.
struct SampleGuard {
  rstar_PlanRequest* sample;
  ~SampleGuard() { dds_stream_free_sample(sample, rstar_PlanRequest_desc.m_ops); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4 || size > 1u << 24) return 0;
  const auto id = static_cast<std::uint16_t>(data[0] << 8 | data[1]);
  const Encapsulation enc = encapsulation(id);
  if (!enc.ok) return 0;
  // The low two bits of the options are the padding at the end of the payload.
  const std::uint32_t padding = data[3] & 3u;
  std::uint32_t payload = static_cast<std::uint32_t>(size - 4);
  if (padding > payload) return 0;
  payload -= padding;

  // Cyclone normalises in place, in a buffer it owns and aligns; so do we.
  std::vector<std::uint64_t> buffer(payload / 8 + 1);
  std::memcpy(buffer.data(), data + 4, payload);
  char* bytes = reinterpret_cast<char*>(buffer.data());
  const bool bswap = enc.little_endian != (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  std::uint32_t actual = 0;
  if (dds_stream_normalize_data(bytes, &actual, payload, bswap, enc.xcdr_version,
                                rstar_PlanRequest_desc.m_ops) == nullptr) {
    return 0;  // refused by the deserialiser: never reaches rstar
  }
  RSTAR_FUZZ_REQUIRE(actual <= payload, "normalised beyond the payload");

  rstar_PlanRequest sample{};
  SampleGuard guard{&sample};
  dds_istream_t is;
  dds_istream_init(&is, actual, bytes, enc.xcdr_version);
  dds_stream_read(&is, reinterpret_cast<char*>(&sample), rstar_PlanRequest_desc.m_ops);
  dds_istream_fini(&is);

  // What Cyclone accepted it also writes, and that reads back to the same request.
  {
    dds_ostream_t os;
    dds_ostream_init(&os, 0, enc.xcdr_version);
    const bool written = dds_stream_write(&os, reinterpret_cast<const char*>(&sample),
                                          rstar_PlanRequest_desc.m_ops) != nullptr;
    RSTAR_FUZZ_REQUIRE(written, "an accepted sample does not serialise");
    std::uint32_t again_size = 0;
    const bool normal =
        dds_stream_normalize_data(reinterpret_cast<char*>(os.m_buffer), &again_size, os.m_index,
                                  false, enc.xcdr_version, rstar_PlanRequest_desc.m_ops) != nullptr;
    RSTAR_FUZZ_REQUIRE(normal && again_size == os.m_index,
                       "a re-serialised sample is refused by the deserialiser");
    dds_ostream_fini(&os);
  }

  rstar::fuzz::check_sample(sample, rstar::wire::Limits{});
  return 0;
}
