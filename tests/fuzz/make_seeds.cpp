// Writes the generated part of the seed corpus: a few ordinary and a few hostile requests,
// serialised by Cyclone (XCDR2, as a writer of the @appendable PlanRequest sends them) for
// fuzz_plan_request_cdr and encoded field by field for fuzz_plan_request; and records files
// written by RecordWriter (whole, and cut inside the last record) for fuzz_records.
// Usage: fuzz_make_seeds <corpus folder>   (writes <folder>/fuzz_*/seed_*)

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "c_convert.hpp"
#include "rstar/records/records.hpp"
#include "rstar/wire/messages.hpp"

namespace {

namespace fs = std::filesystem;
using namespace rstar;

void write(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

/// The bytes a writer sends: the D_CDR2_LE encapsulation header, then the XCDR2 payload.
std::string serialise(const wire::PlanRequestMsg& msg) {
  rstar_PlanRequest sample{};
  wire::to_c(msg, sample);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 2);
  if (dds_stream_write(&os, reinterpret_cast<const char*>(&sample), rstar_PlanRequest_desc.m_ops) ==
      nullptr) {
    throw std::runtime_error("dds_stream_write refused a seed");
  }
  std::string out = {'\x00', '\x09', '\x00', '\x00'};
  out.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  return out;
}

/// The field-by-field encoding fuzz_plan_request reads (fuzz_support.hpp's ByteReader).
class Encoder {
 public:
  void byte(std::uint8_t b) { out_.push_back(static_cast<char>(b)); }
  template <class T>
  void raw(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }
  template <class T>
  void number(T v) {
    if constexpr (std::is_signed_v<T>) {
      if (v >= 0 && v < 0x80) return byte(static_cast<std::uint8_t>(v));
    } else {
      if (v < 0x80) return byte(static_cast<std::uint8_t>(v));
    }
    byte(0x80);
    raw(v);
  }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

std::string encode(const wire::PlanRequestMsg& msg) {
  Encoder e;
  e.byte(0);  // default limits
  for (const auto b : msg.client_id)
    e.byte(b);
  e.number<std::uint64_t>(msg.request_id);
  if (const auto* g = std::get_if<wire::OccupancyGridMsg>(&msg.grid)) {
    e.number<std::int32_t>(rstar_GRID_INLINE);
    e.number(g->width);
    e.number(g->height);
    e.raw(g->resolution);
    e.raw(g->origin_x);
    e.raw(g->origin_y);
    e.raw(g->origin_yaw);
    e.number<std::uint8_t>(static_cast<std::uint8_t>(g->occupied_threshold));
    e.byte(g->unknown_is_free ? 1 : 0);
    e.byte(0);  // length = width * height
    for (const std::int8_t v : g->data)
      // occupancy_value's inverse for 0, 100, -1; other (even) values through the top bit.
      e.byte(v == 0     ? 0
             : v == 100 ? 1
             : v == -1  ? 2
                        : static_cast<std::uint8_t>(0x80 | (static_cast<std::uint8_t>(v) >> 1)));
  } else {
    const auto& ref = std::get<wire::MapRefMsg>(msg.grid);
    e.number<std::int32_t>(rstar_GRID_REFERENCE);
    e.byte(0);  // "stored"
    e.number(ref.version);
  }
  e.number(msg.start.x);
  e.number(msg.start.y);
  e.number(msg.goal.x);
  e.number(msg.goal.y);
  e.number<std::int32_t>(static_cast<std::int32_t>(msg.algorithm == core::Algorithm::astar    ? 1
                                                   : msg.algorithm == core::Algorithm::wastar ? 2
                                                                                              : 0));
  e.byte(1);
  e.raw(msg.weight);
  e.number(msg.k);
  e.byte(1);
  e.raw(msg.delta);
  e.number(msg.m);
  e.number<std::int32_t>(msg.variant == core::RStarVariant::paper ? 1 : 0);
  e.number(msg.seed);
  e.byte(msg.costs.octile ? 1 : 0);
  e.number(msg.costs.straight);
  e.number(msg.costs.diagonal);
  e.byte(msg.diagonal == core::DiagonalRule::corner_cutting ? 1 : 0);
  e.number(msg.timeout_ms);
  return e.bytes();
}

wire::OccupancyGridMsg grid(std::int32_t w, std::int32_t h, const std::string& cells) {
  wire::OccupancyGridMsg g;
  g.width = w;
  g.height = h;
  g.resolution = 0.05F;
  for (const char c : cells)
    g.data.push_back(c == '@' ? 100 : c == '?' ? -1 : c == '5' ? 50 : 0);
  return g;
}

std::vector<std::pair<std::string, wire::PlanRequestMsg>> seeds() {
  std::vector<std::pair<std::string, wire::PlanRequestMsg>> out;
  wire::PlanRequestMsg base;
  base.client_id = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  base.request_id = 7;
  base.grid = grid(6, 5,
                   "......"
                   ".@@@@."
                   ".@..?."
                   ".@.@@."
                   "...5..");
  base.start = {0, 0};
  base.goal = {2, 2};
  base.seed = 3;

  out.emplace_back("rstar_inline", base);
  auto astar = base;
  astar.algorithm = core::Algorithm::astar;
  astar.costs.octile = true;
  astar.diagonal = core::DiagonalRule::corner_cutting;
  out.emplace_back("astar_octile", astar);
  auto wastar = base;
  wastar.algorithm = core::Algorithm::wastar;
  wastar.weight = 2.5;
  wastar.costs = {false, 3, 4};
  wastar.grid = grid(3, 1, "...");
  wastar.goal = {2, 0};
  out.emplace_back("wastar_costs", wastar);
  auto params = base;
  params.k = 3;
  params.delta = 25;
  params.m = 4;
  params.variant = core::RStarVariant::paper;
  params.timeout_ms = 100;
  out.emplace_back("rstar_params", params);
  auto ref = base;
  ref.grid = wire::MapRefMsg{"stored", 1};
  ref.goal = {7, 0};
  out.emplace_back("reference", ref);
  auto unknown = base;
  unknown.grid = wire::MapRefMsg{"elsewhere", 0};
  out.emplace_back("reference_unknown", unknown);
  auto bad_size = base;
  std::get<wire::OccupancyGridMsg>(bad_size.grid).height = 4;
  out.emplace_back("size_mismatch", bad_size);
  auto out_of_bounds = base;
  out_of_bounds.goal = {6, 5};
  out.emplace_back("goal_outside", out_of_bounds);
  auto unknown_free = base;
  std::get<wire::OccupancyGridMsg>(unknown_free.grid).unknown_is_free = true;
  std::get<wire::OccupancyGridMsg>(unknown_free.grid).occupied_threshold = 40;
  unknown_free.goal = {4, 2};
  out.emplace_back("unknown_free", unknown_free);
  return out;
}

void write_records(const fs::path& folder) {
  auto header = records::make_header("experiment", "0.1.0", "fuzz seed");
  header.set_created_unix_us(1'700'000'000'000'000);  // fixed, so seeds do not change
  (*header.mutable_attributes())["plan"] = "0123abcd";
  const fs::path whole = folder / "seed_two_records.pb";
  auto writer = records::RecordWriter::create(whole, header);
  records::RunRecord r;
  r.mutable_request()->set_map_id("rect/12");
  r.mutable_request()->set_algorithm("rstar");
  r.mutable_request()->set_goal_x(500);
  r.set_status("ok");
  r.mutable_telemetry()->set_cells(1234);
  r.mutable_telemetry()->set_cost(5021.5);
  r.set_queue_wait_us(17);
  r.mutable_experiment()->set_key("w=3/rect/12");
  writer.write(r);
  r.set_status("timeout");
  r.set_message("deadline reached");
  r.clear_queue_wait_us();
  writer.write(r);
  records::RecordWriter::create(folder / "seed_header_only.pb", header);
  // A writer killed inside its last record.
  const auto size = fs::file_size(whole);
  fs::copy_file(whole, folder / "seed_torn.pb", fs::copy_options::overwrite_existing);
  fs::resize_file(folder / "seed_torn.pb", size - 5);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds <corpus folder>\n");
    return 2;
  }
  const fs::path root = argv[1];
  fs::create_directories(root / "fuzz_plan_request_cdr");
  fs::create_directories(root / "fuzz_plan_request");
  fs::create_directories(root / "fuzz_records");
  write_records(root / "fuzz_records");
  for (const auto& [name, msg] : seeds()) {
    write(root / "fuzz_plan_request_cdr" / ("seed_" + name + ".cdr"), serialise(msg));
    write(root / "fuzz_plan_request" / ("seed_" + name + ".bin"), encode(msg));
  }
  std::printf("wrote %zu seeds for each request target\n", seeds().size());
  return 0;
}
