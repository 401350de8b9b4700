// Garbage at volume on the request topic, against the rstar-server binary over real Cyclone DDS on
// loopback (domain 175): a raw writer sends tens of thousands of samples that are not valid
// PlanRequests (random bytes, samples whose headers claim more bytes than they hold, wrong
// encapsulations, invalid enum values, huge sequence lengths, occupancy values out of range) with
// dds_writecdr, while a polite client plans one request at a time. The server must stay up,
// answer every polite request ok, answer every garbage sample that reaches it with a refusal
// (MALFORMED for the occupancy values), and still answer a valid request afterwards. Its RSS growth
// per garbage sample is printed per kind; the total is held under a bound far below what a
// per-sample leak of the refused samples would cost (tests/README.md, "What the suites show").
//
// RSTAR_GARBAGE_SAMPLES sets the flood's size (default 28,000: 4,000 of each kind, after a
// warm-up of 400 of each).
//
// Cyclone refuses to make a serdata from bytes that do not deserialise, so each garbage sample is
// made from a valid sample of the same size, whose bytes are then overwritten in place (through
// ddsi_serdata_to_ser_ref, which lends the serdata's own buffer) before dds_writecdr sends them.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "c_convert.hpp"
#include "child_process.hpp"
#include "rstar/wire/endpoints.hpp"
#include "server_test_util.hpp"
#include "typed.hpp"

namespace rstar::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using rstar::test::ChildProcess;
using rstar::test::rss_kb;
using test::kPatience;
using test::TestClient;
using wire::StatusCode;
namespace dds = wire::dds;

constexpr std::uint32_t kDomain = 175;

std::size_t garbage_size() {
  if (const char* v = std::getenv("RSTAR_GARBAGE_SAMPLES")) return std::stoul(v);
  return 28'000;
}

bool alive(ChildProcess& process) {
  return !process.poll();
}

/// The XCDR2 bytes (header included) a writer sends for the request.
std::string serialise(const wire::PlanRequestMsg& msg) {
  rstar_PlanRequest c{};
  wire::to_c(msg, c);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 2);
  const bool ok =
      dds_stream_write(&os, reinterpret_cast<const char*>(&c),
                       dds::TopicTraits<rstar_PlanRequest>::descriptor()->m_ops) != nullptr;
  std::string bytes = {'\x00', '\x09', '\x00', '\x00'};
  bytes.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  EXPECT_TRUE(ok);
  return bytes;
}

/// A valid request whose grid has `cells` occupancy values (and a 1-wide grid of that height).
/// The request id of the carriers whose encapsulation is changed and nothing else: read as XCDR1
/// the same bytes may still be a valid request, which the server then plans (ok). Every other
/// carrier has id 1.
constexpr std::uint64_t kReEncapsulatedId = 7'777;

/// `client`: the carrier's client id; the garbage writer's own GUID, so that what the server
/// refuses is the garbage and not (STATUS_FORBIDDEN) a client id that is not its sender's.
wire::PlanRequestMsg carrier_request(std::uint32_t cells, std::uint64_t request_id = 1,
                                     const wire::Guid& client = {}) {
  core::Query q;
  q.start = {0, 0};
  q.goal = {0, 0};
  wire::OccupancyGridMsg grid;
  grid.width = 1;
  grid.height = static_cast<std::int32_t>(std::max<std::uint32_t>(cells, 1));
  grid.data.assign(cells, 0);
  wire::PlanRequestMsg msg = wire::to_request(q, grid, request_id);
  msg.client_id = client;
  return msg;
}

/// The first offset (≥ 8, past the headers) where two serialisations differ.
std::size_t first_difference(const std::string& a, const std::string& b) {
  for (std::size_t i = 8; i < std::min(a.size(), b.size()); ++i) {
    if (a[i] != b[i]) return i & ~std::size_t{3};
  }
  return std::string::npos;
}

enum class Garbage {
  random_bytes,
  truncated,
  wrong_encapsulation,
  bad_enum,
  huge_length,
  large_random,  // random members in samples of 64-160 kB: sent in fragments
  bad_cells,     // occupancy values outside -1..100: well-formed CDR that only rstar can refuse
  kinds
};
constexpr const char* kGarbageNames[] = {"random bytes",          "truncated",
                                         "wrong encapsulation",   "invalid enum",
                                         "huge sequence length",  "large random (fragmented)",
                                         "occupancy out of range"};

/// Where the fields that garbage breaks sit in a carrier's bytes.
struct Layout {
  std::size_t algorithm = 0;  // the Algorithm enum
  std::size_t kind = 0;       // the GridSource discriminator
  std::size_t length = 0;     // the occupancy sequence's length
};

Layout find_layout() {
  Layout l;
  wire::PlanRequestMsg a = carrier_request(16);
  wire::PlanRequestMsg b = a;
  b.algorithm = core::Algorithm::wastar;
  l.algorithm = first_difference(serialise(a), serialise(b));
  // The discriminator: an inline grid against a reference, both encoded; the first difference is
  // the discriminator itself (everything before it is the same).
  wire::PlanRequestMsg r = wire::to_request(core::Query{}, wire::MapRefMsg{"m", 0}, 1);
  wire::PlanRequestMsg i = wire::to_request(core::Query{}, wire::OccupancyGridMsg{}, 1);
  l.kind = first_difference(serialise(r), serialise(i));
  // The sequence length: grids with 16 and 17 cells and the same sides.
  wire::PlanRequestMsg c = carrier_request(16);
  wire::PlanRequestMsg d = c;
  std::get<wire::OccupancyGridMsg>(d.grid).data.push_back(0);
  const std::string sc = serialise(c), sd = serialise(d);
  for (std::size_t off = 8; off + 4 <= sc.size(); off += 4) {
    std::uint32_t vc = 0, vd = 0;
    std::memcpy(&vc, sc.data() + off, 4);
    std::memcpy(&vd, sd.data() + off, 4);
    if (vc == 16 && vd == 17) {
      l.length = off;
      break;
    }
  }
  return l;
}

/// The flood's raw writer on the request topic, and the sertype it needs to make serdata.
class RawRequestWriter {
 public:
  RawRequestWriter(const dds::Participant& participant, const std::string& partition)
      : topic_(participant, wire::kPlanRequestTopic, wire::qos::plan_request()),
        publisher_(participant, dds::Qos().partitions({partition})),
        writer_(publisher_, topic_, wire::qos::plan_request()) {
    // Cyclone 0.10 has no getter for a topic's sertype: a sample taken raw carries it. The probe
    // runs on a partition of its own so nothing of it reaches the server.
    const std::string probe = partition + "/probe";
    dds::Publisher pub(participant, dds::Qos().partitions({probe}));
    dds::Subscriber sub(participant, dds::Qos().partitions({probe}));
    dds::Writer<rstar_PlanRequest> w(pub, topic_, wire::qos::plan_request());
    dds::Reader<rstar_PlanRequest> r(sub, topic_, wire::qos::plan_request());
    EXPECT_TRUE(r.wait_for_writers(1, kPatience));
    const wire::PlanRequestMsg msg = carrier_request(4);
    rstar_PlanRequest c{};
    wire::to_c(msg, c);
    w.write(c);
    dds_sample_info_t info;
    for (auto until = Clock::now() + kPatience; type_ == nullptr && Clock::now() < until;) {
      ddsi_serdata* got = nullptr;
      if (dds_takecdr(r.handle(), &got, 1, &info, 0) == 1) {
        type_ = got;
      } else {
        std::this_thread::sleep_for(1ms);  // the poll interval of the wait
      }
    }
  }
  ~RawRequestWriter() {
    if (type_ != nullptr) ddsi_serdata_unref(type_);
  }
  RawRequestWriter(const RawRequestWriter&) = delete;
  RawRequestWriter& operator=(const RawRequestWriter&) = delete;

  bool ready() const { return type_ != nullptr; }
  const dds::Writer<rstar_PlanRequest>& writer() const { return writer_; }

  /// Sends `carrier`'s bytes after `mutate` has changed them in place (same size).
  template <class Mutate>
  bool send(const std::string& carrier, Mutate mutate) {
    std::string bytes = carrier;
    ddsrt_iovec_t iov{bytes.data(), static_cast<ddsrt_iov_len_t>(bytes.size())};
    ddsi_serdata* data = ddsi_serdata_from_ser_iov(type_->type, SDK_DATA, 1, &iov, bytes.size());
    if (data == nullptr) return false;
    const std::uint32_t size = ddsi_serdata_size(data);
    ddsrt_iovec_t ref{};
    ddsi_serdata* held = ddsi_serdata_to_ser_ref(data, 0, size, &ref);
    mutate(static_cast<unsigned char*>(ref.iov_base), static_cast<std::size_t>(ref.iov_len));
    ddsi_serdata_to_ser_unref(held, &ref);
    // dds_writecdr takes the reference; it may block while the server's reader is full, for
    // at most a patience in all.
    const auto until = Clock::now() + kPatience;
    dds_return_t rc = DDS_RETCODE_TIMEOUT;
    while (rc == DDS_RETCODE_TIMEOUT && Clock::now() < until) {
      ddsi_serdata_ref(data);
      rc = dds_writecdr(writer_.handle(), data);
      if (rc == DDS_RETCODE_TIMEOUT) ++timeouts_;
    }
    ddsi_serdata_unref(data);
    return rc == DDS_RETCODE_OK;
  }

 private:
  dds::Topic<rstar_PlanRequest> topic_;
  dds::Publisher publisher_;
  dds::Writer<rstar_PlanRequest> writer_;
  ddsi_serdata* type_ = nullptr;
  std::size_t timeouts_ = 0;

 public:
  std::size_t timeouts() const { return timeouts_; }
};

TEST(Garbage, RawGarbageOnTheRequestTopicLeavesTheServerServing) {
  const std::string partition = test::unique_partition();
  rstar::test::children_keep_no_quarantine();  // its RSS judged under ASan too
  ChildProcess server(
      {.argv = {RSTAR_SERVER_BINARY, "--domain", std::to_string(kDomain), "--partition", partition,
                "--workers", "1", "--log-level", "error"}});
  ASSERT_GT(server.pid(), 0) << server.error();

  dds::Participant participant(kDomain);
  RawRequestWriter raw(participant, partition);
  ASSERT_TRUE(raw.ready()) << "no sertype from the probe sample";
  ASSERT_TRUE(raw.writer().wait_for_readers(1, kPatience));
  TestClient polite(kDomain, partition);
  ASSERT_TRUE(polite.connect());

  // Every reply in the partition that is not the polite client's answers a garbage sample (its
  // client id is whatever the sample's bytes say): counted by status on a thread of its own, so
  // the server's reply writer is never held back by a reader that does not take.
  wire::ReplyReader all_replies(participant, test::in_partition(partition));
  ASSERT_TRUE(all_replies.wait_for_writers(1, kPatience));
  std::atomic<bool> replies_done{false};
  std::atomic<std::uint64_t> garbage_answered{0};
  std::mutex by_status_mutex;
  std::map<StatusCode, std::uint64_t> garbage_by_status;
  std::uint64_t planned_ok_not_re_encapsulated = 0;
  std::thread reply_taker([&] {
    dds::WaitSet waitset(participant);
    waitset.attach(all_replies.condition(), 1);
    std::vector<wire::Received<wire::PlanReplyMsg>> got;
    while (!replies_done.load()) {
      got.clear();
      if (all_replies.take(got, 256) == 0) {
        waitset.wait(50ms);
        continue;
      }
      std::lock_guard lock(by_status_mutex);
      for (const auto& r : got) {
        if (r.msg.client_id == polite.id()) continue;
        ++garbage_by_status[r.msg.status];
        if (r.msg.status == StatusCode::ok && r.msg.request_id != kReEncapsulatedId)
          ++planned_ok_not_re_encapsulated;
        ++garbage_answered;
      }
    }
  });

  const Layout layout = find_layout();
  ASSERT_NE(layout.algorithm, std::string::npos);
  ASSERT_NE(layout.kind, std::string::npos);
  ASSERT_NE(layout.length, 0u);
  // Carriers of many sizes: valid requests with 0..2047 occupancy cells, from the raw writer.
  const wire::Guid sender = raw.writer().guid();
  std::vector<std::string> carriers;
  for (std::uint32_t cells = 0; cells < 2048; cells += 7)
    carriers.push_back(serialise(carrier_request(cells, 1, sender)));
  std::vector<std::string> re_encapsulated;
  for (std::uint32_t cells = 0; cells < 2048; cells += 7)
    re_encapsulated.push_back(serialise(carrier_request(cells, kReEncapsulatedId, sender)));
  // The enum fields follow the grid, so their offsets (find_layout's, from a 16-cell carrier) hold
  // only in carriers of that size: in a larger one put32 overwrote occupancy cells instead, and a
  // smaller one was left whole, and either could be planned ok.
  const std::vector<std::string> enum_carriers = {serialise(carrier_request(16, 1, sender))};
  std::vector<std::string> large_carriers;
  for (std::uint32_t cells = 64'000; cells < 160'000; cells += 9'999)
    large_carriers.push_back(serialise(carrier_request(cells, 1, sender)));

  // The polite client plans one request at a time for as long as the flood lasts.
  std::atomic<bool> done{false};
  std::atomic<int> polite_ok{0}, polite_bad{0};
  std::thread well_behaved([&] {
    for (std::uint64_t id = 1; !done.load(); ++id) {
      polite.send(test::quick_request(id));
      const auto reply = polite.reply_to(id);
      if (reply && reply->status == StatusCode::ok) {
        ++polite_ok;
      } else {
        ++polite_bad;
      }
    }
  });

  std::mt19937_64 random(175);
  auto fill_random = [&](unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      p[i] = static_cast<unsigned char>(random());
  };
  auto put32 = [](unsigned char* p, std::size_t n, std::size_t off, std::uint32_t v) {
    if (off + 4 <= n) std::memcpy(p + off, &v, 4);
  };
  const std::size_t total = garbage_size();
  const std::size_t per_kind = total / static_cast<std::size_t>(Garbage::kinds);
  long rss_kind_start[static_cast<int>(Garbage::kinds) + 1] = {};
  std::size_t sent = 0, not_made = 0;
  const auto t0 = Clock::now();
  // A warm-up of valid-but-refused work: a first pass of every kind before the figures, so pools
  // that grow once are not counted as per-sample growth.
  for (int pass = 0; pass < 2; ++pass) {
    for (int k = 0; k < static_cast<int>(Garbage::kinds); ++k) {
      if (pass == 1) rss_kind_start[k] = rss_kb(server.pid());
      const std::size_t count = pass == 0 ? per_kind / 10 : per_kind;
      for (std::size_t i = 0; i < count; ++i) {
        const auto& pool = static_cast<Garbage>(k) == Garbage::large_random ? large_carriers
                           : static_cast<Garbage>(k) == Garbage::wrong_encapsulation
                               ? re_encapsulated
                           : static_cast<Garbage>(k) == Garbage::bad_enum ||
                                   static_cast<Garbage>(k) == Garbage::bad_cells
                               ? enum_carriers
                               : carriers;
        const std::string& carrier = pool[random() % pool.size()];
        const bool ok = raw.send(carrier, [&](unsigned char* p, std::size_t n) {
          switch (static_cast<Garbage>(k)) {
            case Garbage::random_bytes:
            case Garbage::large_random:
              fill_random(p + 4, n - 4);  // a valid encapsulation header, random members
              break;
            case Garbage::truncated: {
              // The DHEADER and the occupancy length claim more than the sample holds, as if it
              // had been cut short after them.
              put32(p, n, 4, static_cast<std::uint32_t>(n - 8 + 4 + random() % 4096));
              put32(p, n, layout.length, static_cast<std::uint32_t>(n + random() % 65536));
              break;
            }
            case Garbage::wrong_encapsulation: {
              // Encapsulations Cyclone knows but this type does not use: XCDR1 big- and
              // little-endian, parameter-list CDR2 (0x0a) and plain CDR2 big-endian (0x06). An
              // identifier Cyclone does not know at all (0x1234, 0xffff) is left out: such a
              // sample stalls the raw writer itself (nothing acknowledges it, README, Limits).
              static constexpr unsigned char kIds[][2] = {
                  {0x00, 0x00}, {0x00, 0x01}, {0x00, 0x06}, {0x00, 0x0a}};
              const auto& id = kIds[random() % std::size(kIds)];
              p[0] = id[0];
              p[1] = id[1];
              break;
            }
            case Garbage::bad_enum:
              put32(p, n, random() % 2 ? layout.algorithm : layout.kind,
                    static_cast<std::uint32_t>(3 + random() % 0x7FFFFFFF));
              break;
            case Garbage::huge_length:
              put32(p, n, layout.length, 0x7FFFFFFFu - static_cast<std::uint32_t>(random() % 4096));
              break;
            case Garbage::bad_cells:
              // One of the 16 cells (they follow the sequence length) set to 101..127.
              p[layout.length + 4 + random() % 16] =
                  static_cast<unsigned char>(101 + random() % 27);
              break;
            case Garbage::kinds:
              break;
          }
        });
        if (ok) {
          ++sent;
        } else {
          ++not_made;
        }
      }
      ASSERT_TRUE(alive(server)) << "rstar-server died during " << kGarbageNames[k];
    }
  }
  // Every garbage sample reached the server (acknowledged by its reader), then its memory.
  EXPECT_EQ(dds_wait_for_acks(raw.writer().handle(), DDS_SECS(60)), DDS_RETCODE_OK);
  rss_kind_start[static_cast<int>(Garbage::kinds)] = rss_kb(server.pid());
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  done = true;
  well_behaved.join();

  // Garbage that reached the server is answered, each sample once (tests/README.md, the garbage
  // test's paragraph): the replies that are not the polite
  // client's add up to what the server refused at intake plus what it planned beyond the polite
  // client's requests (its status's counts), and none is ok or internal.
  const std::uint64_t polite_sent = static_cast<std::uint64_t>(polite_ok + polite_bad);
  std::uint64_t last_rejected = 0, last_served = 0, last_failures = 0, last_shed = 0;
  const auto settled = polite.await_status([&](const wire::ServerStatusMsg& s) {
    last_rejected = s.rejected;
    last_served = s.served;
    last_failures = s.reply_failures;
    last_shed = s.shed;
    return s.rejected > 0 && s.queue_depth == 0 && s.in_flight == 0 &&
           s.rejected + s.served - polite_sent == garbage_answered.load();
  });
  replies_done = true;
  reply_taker.join();
  {
    std::lock_guard lock(by_status_mutex);
    for (const auto& [status, count] : garbage_by_status)
      std::printf("garbage: answered %-16s %6llu\n", std::string(wire::to_string(status)).c_str(),
                  static_cast<unsigned long long>(count));
    EXPECT_TRUE(settled.has_value())
        << "garbage replies taken: " << garbage_answered.load()
        << "; the server's status: " << last_rejected << " rejected, " << last_served << " served ("
        << polite_sent << " of them the polite client's), " << last_failures << " reply failures, "
        << last_shed << " shed";
    // Only a carrier whose encapsulation alone changed may still be a valid request.
    EXPECT_EQ(planned_ok_not_re_encapsulated, 0u) << "a garbage sample was planned ok";
    EXPECT_EQ(garbage_by_status.count(StatusCode::internal), 0u) << "the server failed on one";
    EXPECT_GT(garbage_by_status[StatusCode::malformed], 0u) << "none was answered MALFORMED";
  }

  ASSERT_TRUE(alive(server)) << "rstar-server died";
  EXPECT_EQ(not_made, 0u);
  EXPECT_GT(polite_ok.load(), 0);
  EXPECT_EQ(polite_bad.load(), 0);

  // A valid request after the flood is still answered ok.
  polite.send(test::quick_request(1'000'000));
  const auto after = polite.reply_to(1'000'000);
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->status, StatusCode::ok);

  std::printf("garbage: %zu samples in %.1f s (%.0f/s); polite client %d ok, %d not ok\n", sent,
              seconds, static_cast<double>(sent) / seconds, polite_ok.load(), polite_bad.load());
  for (int k = 0; k < static_cast<int>(Garbage::kinds); ++k) {
    const long growth = rss_kind_start[k + 1] - rss_kind_start[k];
    std::printf("garbage: %-26s %5zu samples, server RSS %+6ld kB (%.2f kB per sample)\n",
                kGarbageNames[k], per_kind, growth,
                static_cast<double>(growth) / static_cast<double>(per_kind));
  }
  const long total_growth = rss_kind_start[static_cast<int>(Garbage::kinds)] - rss_kind_start[0];
  std::printf("garbage: server RSS %ld kB -> %ld kB (%+ld kB, %.2f kB per sample)\n",
              rss_kind_start[0], rss_kind_start[static_cast<int>(Garbage::kinds)], total_growth,
              static_cast<double>(total_growth) /
                  static_cast<double>(per_kind * static_cast<std::size_t>(Garbage::kinds)));
  // A leak of the size an earlier probe suggested (~4.5 kB per refused sample, 100+ MB here)
  // would show; the allocator's rounding and pools would not (8 MB; 16 MB under ASan, whose
  // allocator makes every chunk larger: rss_growth_bound_kb). Under TSan the process's memory is
  // mostly TSan's, so there the figures are printed but not judged; under ASan the server runs
  // without a quarantine (above) and is judged.
  if (rstar::test::rss_is_judged()) {
    EXPECT_LT(total_growth, rstar::test::rss_growth_bound_kb(8 * 1024L))
        << "rstar-server grew by " << total_growth << " kB";
  }
  EXPECT_EQ(server.stop().code, 0);
}

}  // namespace
}  // namespace rstar::server
