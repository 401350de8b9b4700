// Request validation with structured input: the fuzzer's bytes fill a rstar_PlanRequest C sample
// field by field, enums and booleans with any bit pattern (as a hostile or careless peer could
// leave them), the occupancy with a length that matches width × height, or not, or a length
// without a buffer. The sample then goes through from_c and to_job as in the server, and a small
// accepted grid is planned (request_check.hpp lists the invariants). The server's limits come
// from the input too.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"
#include "request_check.hpp"

namespace {

using rstar::fuzz::ByteReader;

/// Writes the raw bytes of an int32 over an enum or the first byte over a bool, so the sample can
/// hold values no well-behaved C code would store.
template <class E>
void set_raw_enum(E& e, std::int32_t v) {
  static_assert(sizeof(E) == sizeof(v));
  std::memcpy(&e, &v, sizeof v);
}
void set_raw_bool(bool& b, std::uint8_t v) {
  std::memcpy(&b, &v, 1);
}

/// A byte as an occupancy value: mostly the meaningful ones, any int8 when the top bit is set.
std::int8_t occupancy_value(std::uint8_t b) {
  if ((b & 0x80) != 0) return static_cast<std::int8_t>(b << 1);
  switch (b % 4) {
    case 0:
      return 0;
    case 1:
      return 100;
    case 2:
      return -1;
    default:
      return static_cast<std::int8_t>(b % 101);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  rstar::wire::Limits limits;
  if (in.flag()) limits.max_cells = in.number<std::uint32_t>();

  rstar_PlanRequest s{};
  for (auto& b : s.client_id)
    b = in.byte();
  s.request_id = in.number<std::uint64_t>();
  // Compared as read: loading an enum with a value outside its enumerators is undefined.
  const auto kind = in.number<std::int32_t>();
  set_raw_enum(s.grid._d, kind);
  std::vector<std::int8_t> cells;
  if (kind == rstar_GRID_REFERENCE) {
    // "stored" resolves; anything else is unknown. Sometimes no terminator at all.
    const std::uint8_t n = in.byte();
    std::size_t len = 0;
    if (n == 0xff) {
      std::memset(s.grid._u.map_ref.map_id, 's', sizeof s.grid._u.map_ref.map_id);
    } else if (n < 0x80) {
      std::memcpy(s.grid._u.map_ref.map_id, "stored", 7);
    } else {
      len = n % sizeof s.grid._u.map_ref.map_id;
      for (std::size_t i = 0; i < len; ++i)
        s.grid._u.map_ref.map_id[i] = static_cast<char>(in.byte());
    }
    s.grid._u.map_ref.version = in.number<std::uint32_t>();
  } else {
    rstar_OccupancyGrid& g = s.grid._u.grid;
    g.width = in.number<std::int32_t>();
    g.height = in.number<std::int32_t>();
    g.resolution = in.raw<float>();
    g.origin = {in.raw<double>(), in.raw<double>(), in.raw<double>()};
    g.occupied_threshold = static_cast<std::int8_t>(in.number<std::uint8_t>());
    set_raw_bool(g.unknown_is_free, in.byte());
    const std::uint8_t mode = in.byte();
    std::uint32_t length = 0;
    if (mode % 3 == 0 && g.width > 0 && g.height > 0 &&
        static_cast<std::int64_t>(g.width) * g.height <= 65'536) {
      length = static_cast<std::uint32_t>(g.width * g.height);  // as the contract asks
    } else {
      length = in.number<std::uint16_t>();
    }
    if (mode % 3 == 2) {
      g.data = {length, length, nullptr, false};  // a length without a buffer
    } else {
      cells.resize(length);
      for (std::int8_t& v : cells)
        v = occupancy_value(in.byte());
      g.data = {length, length, cells.data(), false};
    }
  }
  s.start = {in.number<std::int32_t>(), in.number<std::int32_t>()};
  s.goal = {in.number<std::int32_t>(), in.number<std::int32_t>()};
  set_raw_enum(s.algorithm, in.number<std::int32_t>());
  s.weight = in.flag() ? in.raw<double>() : in.byte() / 16.0;
  s.k = in.number<std::int32_t>();
  s.delta = in.flag() ? in.raw<double>() : in.byte();
  s.m = in.number<std::int64_t>();
  set_raw_enum(s.variant, in.number<std::int32_t>());
  s.seed = in.number<std::uint64_t>();
  set_raw_bool(s.costs.octile, in.byte());
  s.costs.straight = in.number<std::int32_t>();
  s.costs.diagonal = in.number<std::int32_t>();
  set_raw_bool(s.corner_cutting, in.byte());
  s.timeout_ms = in.number<std::uint32_t>();

  rstar::fuzz::check_sample(s, limits);
  return 0;
}
