// The RAII layer over the Cyclone C API, on real Cyclone DDS over loopback: entity lifetimes,
// errors, the QoS builder, waitsets and guard conditions, typed readers and writers with loans.

#include <dds/dds.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif
#include <string>
#include <thread>
#include <type_traits>

#include "c_convert.hpp"
#include "typed.hpp"
#include "wire_test_util.hpp"

namespace rstar::wire {
namespace {

using namespace std::chrono_literals;
using test::kPatience;
using ::testing::HasSubstr;

constexpr std::uint32_t kDomain = 100;  // test_dds uses 100..114

static_assert(!std::is_copy_constructible_v<dds::Entity>);
static_assert(!std::is_copy_assignable_v<dds::Participant>);
static_assert(std::is_nothrow_move_constructible_v<dds::Participant>);
static_assert(std::is_nothrow_move_assignable_v<dds::Entity>);

#if defined(__SANITIZE_ADDRESS__)
/// Allocations made while this lives are not reported as leaks.
struct IgnoreLeaksHere {
  IgnoreLeaksHere() { __lsan_disable(); }
  ~IgnoreLeaksHere() { __lsan_enable(); }
};
#else
struct IgnoreLeaksHere {};
#endif

/// A partitioned publisher and subscriber for raw typed endpoints, so parallel runs never meet.
struct Scope {
  explicit Scope(std::uint32_t domain)
      : participant(domain),
        publisher(participant, dds::Qos().partitions({test::unique_partition()})),
        subscriber(participant, dds::Qos().partitions({test::unique_partition()})) {}
  dds::Participant participant;
  dds::Publisher publisher;
  dds::Subscriber subscriber;
};

// ---- Lifetimes ------------------------------------------------------------------------------

TEST(DdsEntities, CreateAndDestroyCleanly) {
  dds::Handle participant_h = 0, topic_h = 0, writer_h = 0, reader_h = 0;
  {
    dds::Participant participant(kDomain);
    EXPECT_EQ(participant.domain_id(), kDomain);
    dds::Topic<rstar_Cancel> topic(participant, "rstar/test/lifetimes");
    dds::Publisher publisher(participant);
    dds::Subscriber subscriber(participant);
    dds::Writer<rstar_Cancel> writer(publisher, topic);
    dds::Reader<rstar_Cancel> reader(subscriber, topic);
    dds::WaitSet waitset(participant);
    dds::GuardCondition guard(participant);
    waitset.attach(guard, 1);
    waitset.attach(reader.condition(), 2);
    participant_h = participant.handle();
    topic_h = topic.handle();
    writer_h = writer.handle();
    reader_h = reader.handle();
    for (dds::Handle h : {participant_h, topic_h, writer_h, reader_h})
      EXPECT_GT(h, 0);
    EXPECT_GT(dds_get_parent(writer_h), 0);
    // Destroyed in reverse order at the end of scope; children go before their parents.
  }
  for (dds::Handle h : {participant_h, topic_h, writer_h, reader_h}) {
    EXPECT_LT(dds_get_parent(h), 0) << "entity " << h << " outlived its owner";
  }
}

TEST(DdsEntities, ParentDeletedFirstIsHarmless) {
  dds::Participant participant(kDomain + 1);
  dds::Topic<rstar_Cancel> topic(participant, "rstar/test/parent_first");
  dds::Writer<rstar_Cancel> writer(participant, topic);
  const dds::Handle writer_h = writer.handle();
  participant.reset();  // deletes topic and writer with it
  EXPECT_FALSE(participant);
  EXPECT_LT(dds_get_parent(writer_h), 0);
  // writer's and topic's destructors now call dds_delete on deleted handles: no error, no leak.
}

TEST(DdsEntities, MovesTransferOwnership) {
  dds::Participant a(kDomain + 2);
  const dds::Handle h = a.handle();
  dds::Participant b(std::move(a));
  EXPECT_FALSE(a);  // NOLINT(bugprone-use-after-move): moved-from is empty by contract
  EXPECT_EQ(b.handle(), h);
  dds::Participant c(kDomain + 2);
  const dds::Handle old_c = c.handle();
  c = std::move(b);
  EXPECT_EQ(c.handle(), h);
  EXPECT_LT(dds_get_parent(old_c), 0) << "move assignment must delete what it replaces";
  EXPECT_GT(dds_get_parent(h), 0) << "the moved-to participant must still exist";
}

// ---- Errors ---------------------------------------------------------------------------------

TEST(DdsErrors, InvalidTopicNameThrowsWithCodeAndText) {
  dds::Participant participant(kDomain + 3);
  try {
    dds::Topic<rstar_Cancel> topic(participant, "no spaces * allowed");
    FAIL() << "an invalid topic name was accepted";
  } catch (const dds::Error& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
    EXPECT_THAT(e.what(), HasSubstr("dds_create_topic 'no spaces * allowed'"));
    EXPECT_THAT(e.what(), HasSubstr(dds_strretcode(DDS_RETCODE_BAD_PARAMETER)));
  }
}

TEST(DdsErrors, MisusedEntitiesThrow) {
  dds::Participant participant(kDomain + 12);
  dds::Participant other(kDomain + 12);
  dds::WaitSet waitset(participant);
  dds::GuardCondition foreign(other);
  // A waitset waits only on its own participant's entities.
  EXPECT_THROW(waitset.attach(foreign, 1), dds::Error);
  dds::GuardCondition guard(participant);
  guard.reset();
  try {
    guard.trigger();
    FAIL() << "triggering a deleted guard condition succeeded";
  } catch (const dds::Error& e) {
    EXPECT_LT(e.code(), 0);
    EXPECT_THAT(e.what(), HasSubstr("dds_set_guardcondition"));
  }
  EXPECT_THROW(dds::check(DDS_RETCODE_TIMEOUT, "x"), dds::Error);
  EXPECT_EQ(dds::check(5, "x"), 5);
}

// ---- QoS ------------------------------------------------------------------------------------

TEST(DdsQos, BuilderSetsWhatItSays) {
  dds::Qos q;
  q.reliable(250ms)
      .keep_last(7)
      .resource_limits(100, 10, 7)
      .transient_local()
      .liveliness_manual_by_topic(2s);
  dds_reliability_kind_t rel;
  dds_duration_t blocking;
  ASSERT_TRUE(dds_qget_reliability(q.native(), &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(blocking, DDS_MSECS(250));
  dds_history_kind_t hist;
  int32_t depth;
  ASSERT_TRUE(dds_qget_history(q.native(), &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 7);
  int32_t max_samples, max_instances, max_per_instance;
  ASSERT_TRUE(
      dds_qget_resource_limits(q.native(), &max_samples, &max_instances, &max_per_instance));
  EXPECT_EQ(max_samples, 100);
  EXPECT_EQ(max_instances, 10);
  EXPECT_EQ(max_per_instance, 7);
  dds_durability_kind_t dur;
  ASSERT_TRUE(dds_qget_durability(q.native(), &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_liveliness_kind_t live;
  dds_duration_t lease;
  ASSERT_TRUE(dds_qget_liveliness(q.native(), &live, &lease));
  EXPECT_EQ(live, DDS_LIVELINESS_MANUAL_BY_TOPIC);
  EXPECT_EQ(lease, DDS_SECS(2));

  q.best_effort().keep_all().volatile_durability().liveliness_automatic(1s);
  ASSERT_TRUE(dds_qget_reliability(q.native(), &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_BEST_EFFORT);
  ASSERT_TRUE(dds_qget_history(q.native(), &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_ALL);
  ASSERT_TRUE(dds_qget_durability(q.native(), &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_VOLATILE);
  ASSERT_TRUE(dds_qget_liveliness(q.native(), &live, &lease));
  EXPECT_EQ(live, DDS_LIVELINESS_AUTOMATIC);
  q.liveliness_manual_by_participant(3s);
  ASSERT_TRUE(dds_qget_liveliness(q.native(), &live, &lease));
  EXPECT_EQ(live, DDS_LIVELINESS_MANUAL_BY_PARTICIPANT);

  dds::Qos parts;
  parts.partitions({"a", "b/c"});
  uint32_t n = 0;
  char** names = nullptr;
  ASSERT_TRUE(dds_qget_partition(parts.native(), &n, &names));
  ASSERT_EQ(n, 2u);
  EXPECT_STREQ(names[0], "a");
  EXPECT_STREQ(names[1], "b/c");
  for (uint32_t i = 0; i < n; ++i)
    dds_free(names[i]);
  dds_free(names);
}

TEST(DdsQos, EntitiesGetTheQosTheyWereGiven) {
  dds::Participant participant(kDomain + 4);
  dds::Topic<rstar_Map> topic(participant, "rstar/test/qos");
  const dds::Qos asked =
      dds::Qos().reliable(2s).keep_last(3).transient_local().resource_limits(9, 3, 3);
  dds::Writer<rstar_Map> writer(participant, topic, asked);
  dds::Subscriber subscriber(participant, dds::Qos().partitions({"p1"}));

  dds_qos_t* got = dds_create_qos();
  ASSERT_EQ(dds_get_qos(writer.handle(), got), DDS_RETCODE_OK);
  dds_reliability_kind_t rel;
  dds_duration_t blocking;
  ASSERT_TRUE(dds_qget_reliability(got, &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(blocking, DDS_SECS(2));
  dds_history_kind_t hist;
  int32_t depth;
  ASSERT_TRUE(dds_qget_history(got, &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 3);
  dds_durability_kind_t dur;
  ASSERT_TRUE(dds_qget_durability(got, &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  int32_t ms, mi, mpi;
  ASSERT_TRUE(dds_qget_resource_limits(got, &ms, &mi, &mpi));
  EXPECT_EQ(ms, 9);

  ASSERT_EQ(dds_get_qos(subscriber.handle(), got), DDS_RETCODE_OK);
  uint32_t n = 0;
  char** names = nullptr;
  ASSERT_TRUE(dds_qget_partition(got, &n, &names));
  ASSERT_EQ(n, 1u);
  EXPECT_STREQ(names[0], "p1");
  dds_free(names[0]);
  dds_free(names);
  dds_delete_qos(got);
}

TEST(DdsQos, PoliciesLeftUnsetComeFromTheTopic) {
  dds::Participant participant(kDomain + 13);
  dds::Topic<rstar_Map> topic(participant, "rstar/test/qos_inherit",
                              dds::Qos().reliable(3s).transient_local());
  dds::Writer<rstar_Map> writer(participant, topic, dds::Qos().keep_last(5));
  dds_qos_t* got = dds_create_qos();
  ASSERT_EQ(dds_get_qos(writer.handle(), got), DDS_RETCODE_OK);
  dds_durability_kind_t dur;
  ASSERT_TRUE(dds_qget_durability(got, &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_reliability_kind_t rel;
  dds_duration_t blocking;
  ASSERT_TRUE(dds_qget_reliability(got, &rel, &blocking));
  EXPECT_EQ(blocking, DDS_SECS(3));
  dds_history_kind_t hist;
  int32_t depth;
  ASSERT_TRUE(dds_qget_history(got, &hist, &depth));
  EXPECT_EQ(depth, 5);
  dds_delete_qos(got);
}

TEST(DdsQos, CopiesAreIndependentAndMovesLeaveUsableQos) {
  dds::Qos a;
  a.keep_last(4);
  dds::Qos b(a);
  b.keep_last(9);
  dds_history_kind_t hist;
  int32_t depth;
  ASSERT_TRUE(dds_qget_history(a.native(), &hist, &depth));
  EXPECT_EQ(depth, 4);
  dds::Qos c(std::move(b));
  ASSERT_TRUE(dds_qget_history(c.native(), &hist, &depth));
  EXPECT_EQ(depth, 9);
  b.keep_last(2);  // NOLINT(bugprone-use-after-move): a moved-from Qos is empty and usable
  ASSERT_TRUE(dds_qget_history(b.native(), &hist, &depth));
  EXPECT_EQ(depth, 2);
  a = c;
  ASSERT_TRUE(dds_qget_history(a.native(), &hist, &depth));
  EXPECT_EQ(depth, 9);
}

// ---- WaitSet and GuardCondition ---------------------------------------------------------------

TEST(DdsWaitSet, TimesOutWithNothingTriggered) {
  dds::Participant participant(kDomain + 5);
  dds::WaitSet waitset(participant);
  dds::GuardCondition guard(participant);
  waitset.attach(guard, 7);
  EXPECT_TRUE(waitset.wait(10ms).empty());
}

TEST(DdsWaitSet, WakesOnAGuardConditionFromAnotherThread) {
  dds::Participant participant(kDomain + 14);
  dds::WaitSet waitset(participant);
  dds::GuardCondition guard(participant);
  dds::GuardCondition other(participant);
  waitset.attach(guard, 7);
  waitset.attach(other, 8);
  std::thread stopper([&] { guard.trigger(); });
  const auto woken = waitset.wait(kPatience);
  stopper.join();
  ASSERT_EQ(woken, std::vector<std::intptr_t>{7});
  EXPECT_TRUE(guard.triggered());
  guard.clear();
  EXPECT_FALSE(guard.triggered());
  waitset.detach(other);
  std::intptr_t buffer[4];
  EXPECT_EQ(waitset.wait(buffer, 1ms), 0u);
}

TEST(DdsWaitSet, WakesOnData) {
  Scope s(kDomain + 6);
  dds::Topic<rstar_Cancel> topic(s.participant, "rstar/test/wakes_on_data");
  dds::Writer<rstar_Cancel> writer(s.publisher, topic, dds::Qos().reliable());
  dds::Reader<rstar_Cancel> reader(s.subscriber, topic, dds::Qos().reliable());
  dds::WaitSet waitset(s.participant);
  dds::GuardCondition stop(s.participant);
  waitset.attach(reader.condition(), 1);
  waitset.attach(stop, 2);
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  EXPECT_TRUE(waitset.wait(1ms).empty());

  rstar_Cancel sample{};
  sample.request_id = 41;
  writer.write(sample);
  ASSERT_EQ(waitset.wait(kPatience), std::vector<std::intptr_t>{1});
  {
    const auto loan = reader.take();
    ASSERT_EQ(loan.size(), 1u);
    EXPECT_TRUE(loan.valid(0));
    EXPECT_EQ(loan[0].request_id, 41u);
  }
  // Taken: the read condition no longer holds.
  EXPECT_TRUE(waitset.wait(1ms).empty());
}

TEST(DdsTyped, WaitForMatchedTimesOutWithoutPeers) {
  dds::Participant participant(kDomain + 7);
  dds::Topic<rstar_Cancel> topic(participant, "rstar/test/lonely");
  dds::Writer<rstar_Cancel> writer(participant, topic);
  EXPECT_EQ(writer.matched(), 0u);
  EXPECT_FALSE(writer.wait_for_readers(1, 20ms));
}

// ---- Typed writers and readers ------------------------------------------------------------------

TEST(DdsTyped, PlanRequest501x501RoundTripsEveryField) {
  Scope s(kDomain + 8);
  dds::Topic<rstar_PlanRequest> topic(s.participant, kPlanRequestTopic, qos::plan_request());
  dds::Writer<rstar_PlanRequest> writer(s.publisher, topic, qos::plan_request());
  dds::Reader<rstar_PlanRequest> reader(s.subscriber, topic, qos::plan_request());
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));

  const PlanRequestMsg msg = test::full_request(501);
  rstar_PlanRequest sent{};
  to_c(msg, sent);
  writer.write(sent, 1'700'000'000'123'456'789);

  dds::WaitSet waitset(s.participant);
  waitset.attach(reader.condition(), 1);
  ASSERT_FALSE(waitset.wait(kPatience).empty());
  const auto loan = reader.take();
  ASSERT_EQ(loan.size(), 1u);
  ASSERT_TRUE(loan.valid(0));
  EXPECT_EQ(loan.info(0).source_timestamp, 1'700'000'000'123'456'789);
  const rstar_PlanRequest& got = loan[0];
  EXPECT_EQ(std::memcmp(got.client_id, sent.client_id, sizeof got.client_id), 0);
  EXPECT_EQ(got.request_id, sent.request_id);
  ASSERT_EQ(got.grid._d, rstar_GRID_INLINE);
  const rstar_OccupancyGrid& g = got.grid._u.grid;
  EXPECT_EQ(g.width, 501);
  EXPECT_EQ(g.height, 501);
  EXPECT_EQ(g.resolution, sent.grid._u.grid.resolution);
  EXPECT_EQ(g.origin.x, sent.grid._u.grid.origin.x);
  EXPECT_EQ(g.origin.y, sent.grid._u.grid.origin.y);
  EXPECT_EQ(g.origin.yaw, sent.grid._u.grid.origin.yaw);
  EXPECT_EQ(g.occupied_threshold, 70);
  EXPECT_TRUE(g.unknown_is_free);
  ASSERT_EQ(g.data._length, 501u * 501u);
  EXPECT_EQ(std::memcmp(g.data._buffer, sent.grid._u.grid.data._buffer, g.data._length), 0);
  EXPECT_EQ(got.start.x, sent.start.x);
  EXPECT_EQ(got.start.y, sent.start.y);
  EXPECT_EQ(got.goal.x, sent.goal.x);
  EXPECT_EQ(got.goal.y, sent.goal.y);
  EXPECT_EQ(got.algorithm, sent.algorithm);
  EXPECT_EQ(got.weight, sent.weight);
  EXPECT_EQ(got.k, sent.k);
  EXPECT_EQ(got.delta, sent.delta);
  EXPECT_EQ(got.m, sent.m);
  EXPECT_EQ(got.variant, sent.variant);
  EXPECT_EQ(got.seed, sent.seed);
  EXPECT_EQ(got.costs.octile, sent.costs.octile);
  EXPECT_EQ(got.costs.straight, sent.costs.straight);
  EXPECT_EQ(got.costs.diagonal, sent.costs.diagonal);
  EXPECT_EQ(got.corner_cutting, sent.corner_cutting);
  EXPECT_EQ(got.timeout_ms, sent.timeout_ms);
  // And the same through the conversion, as a whole.
  PlanRequestMsg back;
  ASSERT_TRUE(from_c(got, back).ok());
  EXPECT_EQ(back, msg);
}

// Cyclone validates samples when it serialises them (and again when it deserialises): an
// out-of-range enum, boolean or union discriminator never leaves a Cyclone writer. The checks in
// from_c are for samples that did not come through Cyclone's serialiser.
TEST(DdsTyped, CycloneRefusesToWriteOutOfRangeEnumsBooleansAndDiscriminators) {
  // Cyclone 0.10.2 leaks its serialisation buffer (about 4.5 kB) each time it refuses a sample;
  // LeakSanitizer looks away for these writes only.
  [[maybe_unused]] const IgnoreLeaksHere cyclone_leaks;
  dds::Participant participant(kDomain + 11);
  dds::Topic<rstar_PlanRequest> topic(participant, "rstar/test/out_of_range");
  dds::Writer<rstar_PlanRequest> writer(participant, topic);
  const std::int32_t seven = 7;
  const unsigned char seven_byte = 7;
  for (int field = 0; field < 3; ++field) {
    rstar_PlanRequest c{};
    if (field == 0) std::memcpy(&c.algorithm, &seven, sizeof seven);
    if (field == 1) std::memcpy(&c.corner_cutting, &seven_byte, 1);
    if (field == 2) std::memcpy(&c.grid._d, &seven, sizeof seven);
    try {
      writer.write(c);
      ADD_FAILURE() << "field " << field << ": an out-of-range value was written";
    } catch (const dds::Error& e) {
      EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER) << e.what();
    }
  }
}

TEST(DdsTyped, LoanedWriteDeliversAndFreesWhatFillAllocated) {
  Scope s(kDomain + 9);
  dds::Topic<rstar_PlanReply> topic(s.participant, kPlanReplyTopic, qos::plan_reply());
  dds::Writer<rstar_PlanReply> writer(s.publisher, topic, qos::plan_reply());
  dds::Reader<rstar_PlanReply> reader(s.subscriber, topic, qos::plan_reply());
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  // Cyclone 0.10 lends only fixed-size types over shared memory; PlanReply has a sequence, so
  // this takes the local-sample path. Either way the sample arrives.
  RecordProperty("loan_available", writer.loan_available() ? "yes" : "no");
  writer.write_loaned([](rstar_PlanReply& r) {
    r.request_id = 9;
    r.status = rstar_STATUS_NO_PATH;
    std::strcpy(r.server_id, "loaned");
    // An owned buffer: write_loaned must free it (ASan's leak check watches).
    r.path._buffer = static_cast<rstar_Cell*>(dds_alloc(3 * sizeof(rstar_Cell)));
    r.path._length = r.path._maximum = 3;
    r.path._release = true;
    for (int i = 0; i < 3; ++i)
      r.path._buffer[i] = {i, -i};
  });
  dds::WaitSet waitset(s.participant);
  waitset.attach(reader.condition(), 1);
  ASSERT_FALSE(waitset.wait(kPatience).empty());
  const auto loan = reader.take();
  ASSERT_EQ(loan.size(), 1u);
  EXPECT_EQ(loan[0].request_id, 9u);
  EXPECT_EQ(loan[0].status, rstar_STATUS_NO_PATH);
  EXPECT_STREQ(loan[0].server_id, "loaned");
  ASSERT_EQ(loan[0].path._length, 3u);
  EXPECT_EQ(loan[0].path._buffer[2].x, 2);
  EXPECT_EQ(loan[0].path._buffer[2].y, -2);
}

TEST(DdsTyped, KeyedDisposeReachesTheReader) {
  Scope s(kDomain + 10);
  dds::Topic<rstar_ServerStatus> topic(s.participant, kServerStatusTopic, qos::server_status());
  dds::Writer<rstar_ServerStatus> writer(s.publisher, topic, qos::server_status());
  dds::Reader<rstar_ServerStatus> reader(s.subscriber, topic, qos::server_status());
  ASSERT_TRUE(writer.wait_for_readers(1, kPatience));
  rstar_ServerStatus st{};
  std::strcpy(st.server_id, "s1");
  st.workers = 4;
  writer.write(st);
  writer.dispose(st);
  dds::WaitSet waitset(s.participant);
  waitset.attach(reader.condition(), 1);
  bool disposed = false;
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (!disposed && std::chrono::steady_clock::now() < deadline) {
    waitset.wait(kPatience);
    const auto loan = reader.take();
    for (std::size_t i = 0; i < loan.size(); ++i) {
      EXPECT_STREQ(loan[i].server_id, "s1");
      disposed |= loan.info(i).instance_state == DDS_IST_NOT_ALIVE_DISPOSED;
    }
  }
  EXPECT_TRUE(disposed);
}

}  // namespace
}  // namespace rstar::wire
