// Samples of an older, shorter version of a type: the topic types are @appendable, so a peer may
// send a sample whose DHEADER ends before members this version knows, and a reader must fill the
// missing members with their defaults. Here such samples (every cut of a full sample's members, on
// 4-byte boundaries) are written raw with dds_writecdr and taken with the endpoint that the server
// (requests, maps) or a client (replies) uses, on real Cyclone DDS over loopback.
//
// Found by fuzz_plan_request_cdr: Cyclone 0.10.2 abort()s in dds_stream_read when a missing member
// is itself @appendable (its default-filling does not know the DLC op), so one 8-byte sample from
// any peer took the server down. The nested types are @final since (see rstar.idl).

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "c_convert.hpp"
#include "rstar/wire/endpoints.hpp"
#include "typed.hpp"
#include "wire_test_util.hpp"

namespace rstar::wire {
namespace {

using test::kPatience;

constexpr std::uint32_t kDomain = 118;  // test_truncated uses 118..119, 115 and 116

/// The XCDR2 bytes a writer sends for the C sample: D_CDR2_LE header, DHEADER, members.
template <dds::TopicType C>
std::string serialise(const C& sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 2);
  const bool ok = dds_stream_write(&os, reinterpret_cast<const char*>(&sample),
                                   dds::TopicTraits<C>::descriptor()->m_ops) != nullptr;
  std::string bytes = {'\x00', '\x09', '\x00', '\x00'};
  bytes.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  EXPECT_TRUE(ok);
  return bytes;
}

/// The sample cut after `body` bytes of its members, its DHEADER saying so.
std::string cut(const std::string& full, std::uint32_t body) {
  std::string bytes = full.substr(0, 8 + body);
  std::memcpy(bytes.data() + 4, &body, 4);  // little-endian, as the header says
  return bytes;
}

/// Takes up to one sample, waiting at most kPatience for it.
template <class Msg>
std::vector<Received<Msg>> take_one(dds::WaitSet& waitset, ReaderOf<Msg>& reader) {
  std::vector<Received<Msg>> got;
  for (auto until = std::chrono::steady_clock::now() + kPatience;
       got.empty() && std::chrono::steady_clock::now() < until;) {
    waitset.wait(std::chrono::milliseconds(100));
    reader.take(got, 1);  // the abort was here, in dds_take's deserialisation
  }
  return got;
}

/// Writes `sample` and then every cut of it raw, and takes each with a ReaderOf<Msg>, handing
/// each taken cut to `check(body, msg)` (body: the bytes of members it kept, of `full_body`);
/// returns how many cuts Cyclone accepted (it refuses the others on receipt: they never reach a
/// reader).
template <class Msg, dds::TopicType C,
          class Check = void (*)(std::uint32_t, std::uint32_t, const Msg&)>
int take_every_cut(
    std::uint32_t domain, const char* topic_name, const dds::Qos& qos, const C& sample,
    Check check = [](std::uint32_t, std::uint32_t, const Msg&) {}) {
  const std::string partition = test::unique_partition();
  dds::Participant participant(domain);
  ReaderOf<Msg> reader(participant, test::in_partition(partition));
  dds::Publisher publisher(participant, dds::Qos().partitions({partition}));
  dds::Subscriber subscriber(participant, dds::Qos().partitions({partition}));
  dds::Topic<C> topic(participant, topic_name, qos);
  dds::Writer<C> writer(publisher, topic, qos);
  dds::Reader<C> raw_reader(subscriber, topic, qos);
  EXPECT_TRUE(reader.wait_for_writers(1, kPatience));
  EXPECT_TRUE(raw_reader.wait_for_writers(1, kPatience));
  dds::WaitSet waitset(participant);
  waitset.attach(reader.condition(), 1);
  dds::WaitSet raw_waitset(participant);
  raw_waitset.attach(raw_reader.condition(), 1);

  // The whole sample, typed, once: it arrives whole, and its serdata lends us the sertype (0.10
  // has no getter) to build the cut ones from bytes.
  writer.write(sample);
  EXPECT_EQ(take_one(waitset, reader).size(), 1U);
  ddsi_serdata* whole = nullptr;
  dds_sample_info_t info;
  for (auto until = std::chrono::steady_clock::now() + kPatience;
       whole == nullptr && std::chrono::steady_clock::now() < until;) {
    raw_waitset.wait(std::chrono::milliseconds(100));
    if (dds_takecdr(raw_reader.handle(), &whole, 1, &info, 0) != 1) whole = nullptr;
  }
  if (whole == nullptr) {
    ADD_FAILURE() << "the whole sample did not arrive";
    return 0;
  }
  const std::string full = serialise(sample);
  std::uint32_t full_body = 0;
  std::memcpy(&full_body, full.data() + 4, 4);
  int accepted = 0;
  for (std::uint32_t body = 0; body <= full_body; body += 4) {
    SCOPED_TRACE("members cut after " + std::to_string(body) + " of " + std::to_string(full_body) +
                 " bytes");
    std::string bytes = cut(full, body);
    ddsrt_iovec_t iov{bytes.data(), static_cast<ddsrt_iov_len_t>(bytes.size())};
    ddsi_serdata* data = ddsi_serdata_from_ser_iov(whole->type, SDK_DATA, 1, &iov, bytes.size());
    if (data == nullptr) continue;  // refused by Cyclone's deserialiser
    ++accepted;
    EXPECT_EQ(dds_writecdr(writer.handle(), data), DDS_RETCODE_OK);
    const auto got = take_one(waitset, reader);
    EXPECT_EQ(got.size(), 1U);
    if (!got.empty()) check(body, full_body, got.front().msg);
  }
  ddsi_serdata_unref(whole);
  return accepted;
}

TEST(TruncatedSamples, EveryCutOfAPlanRequestReachesTheServersReader) {
  const PlanRequestMsg msg = test::full_request(8);
  rstar_PlanRequest c{};
  to_c(msg, c);
  const int accepted = take_every_cut<PlanRequestMsg, rstar_PlanRequest>(kDomain, kPlanRequestTopic,
                                                                         qos::plan_request(), c);
  // At least every member boundary of the top level (client_id, request_id, grid, ...) is a cut
  // Cyclone accepts; the 8-byte sample that used to abort is among them.
  EXPECT_GE(accepted, 14);
}

TEST(TruncatedSamples, EveryCutOfAMapAndAReplyIsTaken) {
  MapMsg map;
  map.map_id = "lab";
  map.version = 3;
  map.grid = test::random_grid(4, 3, 7);
  rstar_Map cm{};
  to_c(map, cm);
  EXPECT_GE((take_every_cut<MapMsg, rstar_Map>(kDomain + 1, kMapTopic, qos::map(), cm)), 3);

  const PlanReplyMsg reply = test::full_reply(Guid{1, 2, 3}, 9, 3);
  rstar_PlanReply cr{};
  to_c(reply, cr);
  EXPECT_GE((take_every_cut<PlanReplyMsg, rstar_PlanReply>(kDomain + 1, kPlanReplyTopic,
                                                           qos::plan_reply(), cr)),
            5);
}

TEST(TruncatedSamples, AStatusFromAServerThatPredatesShedReadsItsCountersAsZero) {
  constexpr std::uint32_t kStatusDomain = 115;
  const ServerStatusMsg full{
      "srv-9",   "host.example",       77, "0.1.0", 2, 1,  64, 1,  500, 3,  120, 900, 16'777'216,
      1'048'576, "rstar.server.srv-9", 4,  6,       7, 11, 13, 17, 19,  23, 29};
  rstar_ServerStatus c{};
  to_c(full, c);
  int before_shed = 0, before_trust = 0;
  const int accepted = take_every_cut<ServerStatusMsg, rstar_ServerStatus>(
      kStatusDomain, kServerStatusTopic, qos::server_status(), c,
      [&](std::uint32_t body, std::uint32_t full_body, const ServerStatusMsg& got) {
        // The last six members are 8 bytes each: shed and reply_failures, then forbidden,
        // maps_refused, memory_in_use and memory_budget. A server of the version before shed
        // sends everything up to abandoned; one before the trust counters, up to reply_failures.
        ServerStatusMsg expected = full;
        expected.forbidden = 0;
        expected.maps_refused = 0;
        expected.memory_in_use = 0;
        expected.memory_budget = 0;
        if (body == full_body - 32) {
          ++before_trust;
          EXPECT_EQ(got, expected);
        } else if (body == full_body - 48) {
          ++before_shed;
          expected.shed = 0;
          expected.reply_failures = 0;
          EXPECT_EQ(got, expected);
        }
      });
  EXPECT_GE(accepted, 3);
  EXPECT_EQ(before_shed, 1) << "the cut a server without shed sends was not taken";
  EXPECT_EQ(before_trust, 1) << "the cut a server without the trust counters sends was not taken";
}

// An older client's PlanRequest ends after timeout_ms: the cut that keeps today's members and
// leaves out every robot member (issue 16) reads them as zero, i.e. as a plan between the cells,
// with today's members intact. (Cuts inside a robot member, on 4-byte boundaries within a double,
// are not what an older client sends; Cyclone fills such a half-member from what it has.)
TEST(TruncatedSamples, APlanRequestFromAClientThatPredatesRobotMembersReadsThemAsZero) {
  constexpr std::uint32_t kOldRequestDomain = 116;
  const PlanRequestMsg full = test::full_request(8);
  rstar_PlanRequest c{};
  to_c(full, c);
  int old_requests = 0;
  take_every_cut<PlanRequestMsg, rstar_PlanRequest>(
      kOldRequestDomain, kPlanRequestTopic, qos::plan_request(), c,
      [&](std::uint32_t, std::uint32_t, const PlanRequestMsg& got) {
        // Today's last member is there, the first robot member is not: an older client's sample.
        if (got.timeout_ms != full.timeout_ms || got.use_poses) return;
        ++old_requests;
        EXPECT_EQ(got.start_pose, core::Pose2D{});
        EXPECT_EQ(got.goal_pose, core::Pose2D{});
        EXPECT_EQ(got.robot_radius, 0);
        EXPECT_EQ(got.inflation_radius, 0);
        EXPECT_EQ(got.cost_scaling_factor, 0);
        EXPECT_FALSE(got.costmap);
        EXPECT_EQ(got.goal_tolerance, 0);
        EXPECT_FALSE(got.smooth);
        PlanRequestMsg today = full;  // every member an older client knows, as sent
        today.use_poses = false;
        today.start_pose = today.goal_pose = {};
        today.robot_radius = today.inflation_radius = today.cost_scaling_factor = 0;
        today.costmap = false;
        today.goal_tolerance = 0;
        today.smooth = false;
        EXPECT_EQ(got, today);
      });
  EXPECT_EQ(old_requests, 1);
}

}  // namespace
}  // namespace rstar::wire
