// Conversions: C sample <-> message round trips, message -> core exactness, and hostile samples
// that must give the right status code and message and never crash. No DDS traffic here.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>

#include "c_convert.hpp"
#include "rstar/core/rng.hpp"
#include "rstar/wire/convert.hpp"
#include "wire_test_util.hpp"

namespace rstar::wire {
namespace {

using test::full_reply;
using test::full_request;
using ::testing::HasSubstr;

// Enums and booleans from the wire may hold any bit pattern; tests plant them byte-wise, as the
// wire would, so that the test itself stays free of undefined behaviour.
template <class E>
void plant(E& field, std::int32_t raw) {
  static_assert(sizeof(E) == sizeof raw);
  std::memcpy(&field, &raw, sizeof raw);
}
void plant_bool(bool& field, unsigned char raw) {
  std::memcpy(&field, &raw, 1);
}

// ---- C <-> message ------------------------------------------------------------------------------

TEST(ConvertC, PlanRequestInlineRoundTripsAndBorrowsTheGrid) {
  const PlanRequestMsg msg = full_request(37);
  rstar_PlanRequest c{};
  to_c(msg, c);
  const auto& grid = std::get<OccupancyGridMsg>(msg.grid);
  EXPECT_EQ(c.grid._d, rstar_GRID_INLINE);
  // The C sample points into the message's vector: nothing copied before serialisation.
  EXPECT_EQ(c.grid._u.grid.data._buffer, grid.data.data());
  EXPECT_FALSE(c.grid._u.grid.data._release);
  EXPECT_EQ(c.algorithm, rstar_ALGORITHM_WASTAR);
  EXPECT_EQ(c.variant, rstar_VARIANT_PAPER);
  EXPECT_TRUE(c.corner_cutting);

  PlanRequestMsg back;
  const Validation v = from_c(c, back);
  EXPECT_TRUE(v.ok()) << v.message;
  EXPECT_EQ(back, msg);
}

TEST(ConvertC, PlanRequestByReferenceRoundTrips) {
  PlanRequestMsg msg = full_request(3);
  msg.grid = MapRefMsg{std::string(kMaxIdLength, 'm'), 7};
  msg.algorithm = core::Algorithm::astar;
  msg.variant = core::RStarVariant::tail_safe;
  msg.diagonal = core::DiagonalRule::no_corner_cutting;
  msg.costs = {true, 0, 0};
  rstar_PlanRequest c{};
  to_c(msg, c);
  EXPECT_EQ(c.grid._d, rstar_GRID_REFERENCE);
  PlanRequestMsg back;
  EXPECT_TRUE(from_c(c, back).ok());
  EXPECT_EQ(back, msg);
}

TEST(ConvertC, PlanReplyRoundTripsEveryField) {
  const PlanReplyMsg msg = full_reply(Guid{9, 8, 7}, 77, 1000);
  rstar_PlanReply c{};
  to_c(msg, c);
  EXPECT_EQ(c.status, rstar_STATUS_TIMEOUT);
  EXPECT_EQ(c.telemetry.delta, 12);
  EXPECT_EQ(c.telemetry.radius, 13);
  PlanReplyMsg back;
  EXPECT_TRUE(from_c(c, back).ok());
  test::expect_same_reply(back, msg);
}

TEST(ConvertC, ReplyWithoutRStarParametersKeepsTheDefaultRStarWeight) {
  PlanReplyMsg msg = full_reply(Guid{}, 1, 0);
  msg.telemetry.rstar = {};
  msg.telemetry.weight = 1;
  rstar_PlanReply c{};
  to_c(msg, c);
  PlanReplyMsg back;
  EXPECT_TRUE(from_c(c, back).ok());
  EXPECT_EQ(back.telemetry.weight, 1);
  EXPECT_EQ(back.telemetry.rstar.weight, core::ResolvedRStarParams{}.weight);
}

TEST(ConvertC, MapStatusAndCancelRoundTrip) {
  MapMsg map{"warehouse/level-2", 3, test::random_grid(20, 10, 5)};
  rstar_Map cm{};
  to_c(map, cm);
  MapMsg map_back;
  EXPECT_TRUE(from_c(cm, map_back).ok());
  EXPECT_EQ(map_back, map);

  ServerStatusMsg st{
      "srv-1",   "host.example",       4321, "0.1.0", 4, 2, 64, 3, 1000, 7, 150, 9000, 16'777'216,
      1'048'576, "rstar.server.srv-1", 2,    5,       1, 6, 8};
  rstar_ServerStatus cs{};
  to_c(st, cs);
  ServerStatusMsg st_back;
  EXPECT_TRUE(from_c(cs, st_back).ok());
  EXPECT_EQ(st_back, st);

  CancelMsg cancel{Guid{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}, 99};
  rstar_Cancel cc{};
  to_c(cancel, cc);
  CancelMsg cancel_back;
  EXPECT_TRUE(from_c(cc, cancel_back).ok());
  EXPECT_EQ(cancel_back, cancel);
}

TEST(ConvertC, OverTheBoundsThrowsOrCuts) {
  MapMsg map{std::string(kMaxIdLength + 1, 'x'), 1, {}};
  rstar_Map cm{};
  EXPECT_THROW(to_c(map, cm), std::length_error);

  PlanReplyMsg reply;
  reply.path.resize(kMaxPathCells + 1);
  rstar_PlanReply cr{};
  EXPECT_THROW(to_c(reply, cr), std::length_error);

  // A message is for a person: cut, at a UTF-8 character boundary, rather than refused.
  reply.path.clear();
  reply.message = std::string(kMaxMessageLength - 1, 'a') + "\xC3\xA9" + "tail";  // é straddles
  to_c(reply, cr);
  EXPECT_EQ(std::strlen(cr.message), kMaxMessageLength - 1);
  ServerStatusMsg st;
  st.server_id = std::string(kMaxNameLength + 1, 's');
  rstar_ServerStatus cs{};
  EXPECT_THROW(to_c(st, cs), std::length_error);
}

// ---- Hostile C samples ----------------------------------------------------------------------

/// A valid C request and the message whose buffers it borrows.
struct CRequest {
  PlanRequestMsg msg = full_request(5);
  rstar_PlanRequest c{};
  CRequest() { to_c(msg, c); }
  CRequest(const CRequest&) = delete;
};

TEST(HostileC, UnknownAlgorithmIsInvalidParamsAndKeepsTheIds) {
  CRequest r;
  const PlanRequestMsg& msg = r.msg;
  rstar_PlanRequest& c = r.c;
  plant(c.algorithm, 7);
  PlanRequestMsg out;
  const Validation v = from_c(c, out);
  EXPECT_EQ(v.code, StatusCode::invalid_params);
  EXPECT_THAT(v.message, HasSubstr("algorithm 7"));
  EXPECT_EQ(out.client_id, msg.client_id);
  EXPECT_EQ(out.request_id, msg.request_id);
}

TEST(HostileC, UnknownVariantIsInvalidParams) {
  CRequest r;
  rstar_PlanRequest& c = r.c;
  plant(c.variant, -1);
  PlanRequestMsg out;
  const Validation v = from_c(c, out);
  EXPECT_EQ(v.code, StatusCode::invalid_params);
  EXPECT_THAT(v.message, HasSubstr("variant -1"));
}

TEST(HostileC, UnknownGridKindIsMalformed) {
  CRequest r;
  rstar_PlanRequest& c = r.c;
  plant(c.grid._d, 2);
  PlanRequestMsg out;
  const Validation v = from_c(c, out);
  EXPECT_EQ(v.code, StatusCode::malformed);
  EXPECT_THAT(v.message, HasSubstr("grid kind 2"));
}

TEST(HostileC, SequenceLengthWithoutBufferIsMalformed) {
  CRequest r;
  rstar_PlanRequest& c = r.c;
  c.grid._u.grid.data._buffer = nullptr;
  c.grid._u.grid.data._length = 25;
  PlanRequestMsg out;
  const Validation v = from_c(c, out);
  EXPECT_EQ(v.code, StatusCode::malformed);
  EXPECT_THAT(v.message, HasSubstr("claims 25 values but carries none"));
}

TEST(HostileC, SequenceOverTheBoundIsTooLarge) {
  CRequest r;
  rstar_PlanRequest& c = r.c;
  c.grid._u.grid.data._length = kMaxOccupancyCells + 1;  // the buffer is never read
  PlanRequestMsg out;
  const Validation v = from_c(c, out);
  EXPECT_EQ(v.code, StatusCode::grid_too_large);
  EXPECT_THAT(v.message, HasSubstr("16777217"));
}

TEST(HostileC, BooleansOtherThanZeroOrOneReadAsTrue) {
  CRequest r;
  rstar_PlanRequest& c = r.c;
  plant_bool(c.corner_cutting, 7);
  plant_bool(c.costs.octile, 0x80);
  PlanRequestMsg out;
  EXPECT_TRUE(from_c(c, out).ok());
  EXPECT_EQ(out.diagonal, core::DiagonalRule::corner_cutting);
  EXPECT_TRUE(out.costs.octile);
}

TEST(HostileC, UnterminatedStringsStopAtTheirArray) {
  rstar_ServerStatus c{};
  std::memset(&c, 'z', sizeof c);  // no NUL anywhere
  ServerStatusMsg out;
  EXPECT_TRUE(from_c(c, out).ok());
  EXPECT_EQ(out.server_id, std::string(kMaxNameLength + 1, 'z'));
  EXPECT_EQ(out.host, std::string(kMaxHostLength + 1, 'z'));
}

TEST(HostileC, ReplyWithUnknownStatusOrMissingPath) {
  rstar_PlanReply c{};
  plant(c.status, 14);
  PlanReplyMsg out;
  Validation v = from_c(c, out);
  EXPECT_EQ(v.code, StatusCode::malformed);
  EXPECT_THAT(v.message, HasSubstr("status 14"));
  EXPECT_EQ(out.status, StatusCode::internal);

  plant(c.status, rstar_STATUS_OK);
  c.path._length = 3;
  c.path._buffer = nullptr;
  v = from_c(c, out);
  EXPECT_EQ(v.code, StatusCode::malformed);
  EXPECT_THAT(v.message, HasSubstr("claims 3 cells"));
}

// Thousands of requests, each field sane most of the time and hostile some of the time (random
// bits in enums, booleans, sizes, values, parameters): conversion and the checks behind it answer
// every one with a code and a message, and never crash (ASan / UBSan watch). Some get through to
// a job, so every layer is reached.
TEST(HostileC, RandomRequestsNeverCrash) {
  core::Rng rng(2024);
  auto sometimes = [&](std::uint32_t one_in) { return rng.below(one_in) == 0; };
  auto any_i32 = [&] { return static_cast<std::int32_t>(static_cast<std::uint32_t>(rng.next())); };
  std::vector<std::int8_t> buffer(64 * 64);
  std::map<StatusCode, int> outcomes;
  for (int round = 0; round < 5000; ++round) {
    rstar_PlanRequest c{};
    plant(c.grid._d, sometimes(10) ? static_cast<std::int32_t>(rng.below(3)) : rstar_GRID_INLINE);
    rstar_OccupancyGrid& g = c.grid._u.grid;
    g.width = sometimes(10) ? any_i32() : static_cast<std::int32_t>(1 + rng.below(64));
    g.height = sometimes(10) ? any_i32() : static_cast<std::int32_t>(1 + rng.below(64));
    const std::uint64_t cells =
        g.width > 0 && g.height > 0 ? static_cast<std::uint64_t>(g.width) * g.height : 0;
    g.data._length = sometimes(10) || cells > buffer.size() ? rng.below(4097)
                                                            : static_cast<std::uint32_t>(cells);
    g.data._buffer = buffer.data();  // the deserialiser guarantees a buffer this long
    const bool bad_values = sometimes(10);
    for (auto& v : buffer) {
      v = bad_values && sometimes(500) ? static_cast<std::int8_t>(rng.next())
                                       : static_cast<std::int8_t>(sometimes(5) ? 100 : 0);
    }
    g.occupied_threshold = sometimes(10) ? static_cast<std::int8_t>(rng.next()) : std::int8_t{0};
    plant_bool(g.unknown_is_free, static_cast<unsigned char>(rng.next()));
    const auto cell = [&] {
      return sometimes(10) ? rstar_Cell{any_i32(), any_i32()}
                           : rstar_Cell{static_cast<std::int32_t>(rng.below(64)),
                                        static_cast<std::int32_t>(rng.below(64))};
    };
    c.start = cell();
    c.goal = cell();
    plant(c.algorithm, sometimes(10) ? any_i32() : static_cast<std::int32_t>(rng.below(3)));
    plant(c.variant, sometimes(10) ? any_i32() : static_cast<std::int32_t>(rng.below(2)));
    const double weights[] = {0,
                              1,
                              2.5,
                              0.5,
                              -1,
                              1e308,
                              std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::infinity()};
    c.weight = sometimes(3) ? weights[rng.below(8)] : 0;
    c.k = sometimes(10) ? any_i32() : 0;
    c.delta = sometimes(10) ? weights[rng.below(8)] * 100 : 0;
    c.m = sometimes(10) ? static_cast<std::int64_t>(rng.next()) : 0;
    c.seed = rng.next();
    plant_bool(c.costs.octile, sometimes(4) ? static_cast<unsigned char>(rng.next()) : 0);
    c.costs.straight = sometimes(10) ? any_i32() : 0;
    c.costs.diagonal = sometimes(10) ? any_i32() : 0;
    plant_bool(c.corner_cutting, static_cast<unsigned char>(rng.next()));

    PlanRequestMsg msg;
    Validation v = from_c(c, msg);
    if (v.ok()) {
      const auto job = to_job(msg);
      v = job ? Validation{} : job.problem();
    }
    EXPECT_TRUE(v.ok() || !v.message.empty()) << to_string(v.code);
    ++outcomes[v.code];
  }
  // Every layer was reached: some requests became jobs, and each kind of refusal occurred.
  for (const StatusCode code :
       {StatusCode::ok, StatusCode::malformed, StatusCode::grid_too_large,
        StatusCode::invalid_params, StatusCode::start_invalid, StatusCode::goal_invalid}) {
    EXPECT_GT(outcomes[code], 0) << to_string(code);
  }
}

// ---- Message -> core --------------------------------------------------------------------------

TEST(ConvertCore, GridIsExactWithThresholdAndUnknowns) {
  OccupancyGridMsg g;
  g.width = 4;
  g.height = 2;
  g.data = {0,  64, 65, 100,  //
            -1, 30, 31, 99};
  auto grid = to_grid(g);
  ASSERT_TRUE(grid) << grid.problem().message;
  EXPECT_EQ(grid->width(), 4);
  EXPECT_EQ(grid->height(), 2);
  // Default threshold 65, unknown blocked.
  const bool expect_default[2][4] = {{false, false, true, true}, {true, false, false, true}};
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x)
      EXPECT_EQ(grid->is_blocked({x, y}), expect_default[y][x]) << x << "," << y;
  }
  g.occupied_threshold = 31;
  g.unknown_is_free = true;
  grid = to_grid(g);
  ASSERT_TRUE(grid);
  const bool expect_31[2][4] = {{false, true, true, true}, {false, false, true, true}};
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x)
      EXPECT_EQ(grid->is_blocked({x, y}), expect_31[y][x]) << x << "," << y;
  }
}

TEST(ConvertCore, GridRoundTripsThroughOccupancy) {
  core::Grid grid(13, 7);
  core::Rng rng(3);
  for (int y = 0; y < 7; ++y) {
    for (int x = 0; x < 13; ++x)
      grid.set_blocked({x, y}, rng.below(3) == 0);
  }
  const OccupancyGridMsg msg = to_occupancy(grid);
  EXPECT_EQ(msg.data.size(), 13u * 7u);
  auto back = to_grid(msg);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, grid);
}

TEST(ConvertCore, HostileGrids) {
  struct Case {
    const char* name;
    std::int32_t w, h;
    std::size_t n;
    StatusCode code;
    const char* says;
  };
  const Case cases[] = {
      {"length mismatch", 3, 2, 5, StatusCode::malformed,
       "occupancy has 5 values but width x height = 3 x 2 = 6"},
      {"w*h overflows 32 bits", 65536, 65536, 0, StatusCode::grid_too_large, "at most 32768"},
      {"w*h overflows int32 within sides", 32768, 32768, 0, StatusCode::grid_too_large,
       "= 1073741824 cells; this server accepts at most 16777216"},
      {"over the wire bound", 4097, 4096, 0, StatusCode::grid_too_large, "16781312 cells"},
      {"negative width", -5, 10, 0, StatusCode::malformed, "-5 x 10"},
      {"zero height", 10, 0, 0, StatusCode::malformed, "at least 1"},
      {"minimum int", std::numeric_limits<std::int32_t>::min(), 1, 0, StatusCode::malformed,
       "-2147483648 x 1"},
  };
  for (const Case& c : cases) {
    OccupancyGridMsg g;
    g.width = c.w;
    g.height = c.h;
    g.data.assign(c.n, 0);
    const auto grid = to_grid(g);
    ASSERT_FALSE(grid) << c.name;
    EXPECT_EQ(grid.problem().code, c.code) << c.name;
    EXPECT_THAT(grid.problem().message, HasSubstr(c.says)) << c.name;
  }
}

TEST(ConvertCore, OutOfRangeOccupancyNamesTheCell) {
  OccupancyGridMsg g;
  g.width = 3;
  g.height = 2;
  g.data = {0, 0, 0, 0, 0, 101};
  auto grid = to_grid(g);
  ASSERT_FALSE(grid);
  EXPECT_EQ(grid.problem().code, StatusCode::malformed);
  EXPECT_THAT(grid.problem().message, HasSubstr("value 101 at cell (2,1)"));
  g.data = {0, -2, 0, 0, 0, 0};
  grid = to_grid(g);
  ASSERT_FALSE(grid);
  EXPECT_THAT(grid.problem().message, HasSubstr("value -2 at cell (1,0)"));
  g.data = {0, 0, 0, 0, 0, -128};
  EXPECT_EQ(to_grid(g).problem().code, StatusCode::malformed);
}

TEST(ConvertCore, ThresholdAndServerLimits) {
  OccupancyGridMsg g;
  g.width = 10;
  g.height = 10;
  g.data.assign(100, 0);
  g.occupied_threshold = -5;
  EXPECT_EQ(to_grid(g).problem().code, StatusCode::invalid_params);
  EXPECT_THAT(to_grid(g).problem().message, HasSubstr("occupied_threshold -5"));
  g.occupied_threshold = 101;
  EXPECT_EQ(to_grid(g).problem().code, StatusCode::invalid_params);
  g.occupied_threshold = 100;
  EXPECT_TRUE(to_grid(g));
  Limits small;
  small.max_cells = 99;
  const auto too_big = to_grid(g, small);
  EXPECT_EQ(too_big.problem().code, StatusCode::grid_too_large);
  EXPECT_THAT(too_big.problem().message, HasSubstr("at most 99"));
}

TEST(ConvertCore, QueryIsExact) {
  const PlanRequestMsg msg = full_request(5);
  const auto q = to_query(msg);
  ASSERT_TRUE(q) << q.problem().message;
  EXPECT_EQ(q->start, msg.start);
  EXPECT_EQ(q->goal, msg.goal);
  EXPECT_EQ(q->algorithm, core::Algorithm::wastar);
  EXPECT_EQ(q->costs, (core::CostModel{7, 9, 1}));
  EXPECT_EQ(q->diagonal, core::DiagonalRule::corner_cutting);
  EXPECT_EQ(q->weight, 2.5);
  EXPECT_EQ(q->rstar.k, 17);
  EXPECT_EQ(q->rstar.delta, 123.5);
  EXPECT_EQ(q->rstar.m, 4242);
  EXPECT_EQ(q->variant, core::RStarVariant::paper);
  EXPECT_EQ(q->seed, msg.seed);
  EXPECT_FALSE(q->record_states);
}

TEST(ConvertCore, CostSpecs) {
  PlanRequestMsg msg;
  EXPECT_EQ(to_query(msg)->costs, core::CostModel::paper());  // all zero
  msg.costs = {true, 5, 3};                                   // octile wins over the ints
  EXPECT_EQ(to_query(msg)->costs, core::CostModel::octile());
  msg.costs = {false, 1, 2};
  EXPECT_EQ(to_query(msg)->costs, (core::CostModel{1, 2, 1}));
  for (const CostSpecMsg bad :
       {CostSpecMsg{false, 0, 14}, CostSpecMsg{false, 10, 9}, CostSpecMsg{false, 10, 21},
        CostSpecMsg{false, -3, -3}, CostSpecMsg{false, 1'000'001, 1'000'001}}) {
    msg.costs = bad;
    const auto q = to_query(msg);
    ASSERT_FALSE(q) << bad.straight << "," << bad.diagonal;
    EXPECT_EQ(q.problem().code, StatusCode::invalid_params);
    EXPECT_THAT(q.problem().message, HasSubstr("need 1 <= straight <= diagonal"));
  }
}

TEST(ConvertCore, NonFiniteOrNegativeParametersAreInvalid) {
  PlanRequestMsg msg;
  msg.weight = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(to_query(msg).problem().code, StatusCode::invalid_params);
  EXPECT_THAT(to_query(msg).problem().message, HasSubstr("weight nan"));
  msg.weight = 0;
  msg.delta = std::numeric_limits<double>::infinity();
  EXPECT_EQ(to_query(msg).problem().code, StatusCode::invalid_params);
  msg.delta = 0;
  msg.k = -1;
  EXPECT_EQ(to_query(msg).problem().code, StatusCode::invalid_params);
  msg.k = 0;
  msg.m = -1;
  EXPECT_EQ(to_query(msg).problem().code, StatusCode::invalid_params);
}

PlanRequestMsg small_inline_request() {
  PlanRequestMsg msg;
  OccupancyGridMsg g;
  g.width = 5;
  g.height = 3;
  g.data = {0,   0, 0, 0, 0,  //
            100, 0, 0, 0, 0,  //
            0,   0, 0, 0, 0};
  msg.grid = g;
  msg.start = {0, 0};
  msg.goal = {4, 2};
  msg.algorithm = core::Algorithm::astar;
  return msg;
}

TEST(ConvertCore, JobFromAnInlineRequest) {
  const auto job = to_job(small_inline_request());
  ASSERT_TRUE(job) << job.problem().message;
  EXPECT_EQ(job->grid->width(), 5);
  EXPECT_TRUE(job->grid->is_blocked({0, 1}));
  EXPECT_EQ(job->query.goal, (core::Cell{4, 2}));
}

TEST(ConvertCore, JobChecksStartAndGoalThroughCore) {
  PlanRequestMsg msg = small_inline_request();
  msg.start = {0, 1};  // blocked
  auto job = to_job(msg);
  ASSERT_FALSE(job);
  EXPECT_EQ(job.problem().code, StatusCode::start_invalid);
  EXPECT_FALSE(job.problem().message.empty());
  msg.start = {0, 0};
  msg.goal = {5, 2};  // outside
  job = to_job(msg);
  ASSERT_FALSE(job);
  EXPECT_EQ(job.problem().code, StatusCode::goal_invalid);
  msg.goal = {4, 2};
  msg.weight = 0.5;
  job = to_job(msg);
  ASSERT_FALSE(job);
  EXPECT_EQ(job.problem().code, StatusCode::invalid_params);
}

// A request whose cells the server chooses (a goal tolerance here) is not held to its cells at
// intake (a blocked goal may move), but its parameters are: a weight out of range never takes a
// queue slot.
TEST(ConvertCore, AJobWhoseEndpointsTheServerChoosesHasItsParametersCheckedAtOnce) {
  PlanRequestMsg msg = small_inline_request();
  std::get<OccupancyGridMsg>(msg.grid).resolution = 0.5F;
  msg.goal_tolerance = 1.0;
  msg.goal = {0, 1};  // blocked: the worker moves it within the tolerance
  auto job = to_job(msg);
  ASSERT_TRUE(job) << job.problem().message;
  EXPECT_TRUE(job->robot.chooses_endpoints());
  for (const double weight : {0.5, 1001.0}) {
    msg.weight = weight;
    job = to_job(msg);
    ASSERT_FALSE(job) << weight;
    EXPECT_EQ(job.problem().code, StatusCode::invalid_params);
    EXPECT_THAT(job.problem().message, HasSubstr("weight"));
  }
  msg.weight = 2;  // in range, but A* takes none: core::validate's rule, not to_query's
  ASSERT_TRUE(to_query(msg));
  job = to_job(msg);
  ASSERT_FALSE(job);
  EXPECT_EQ(job.problem().code, StatusCode::invalid_params);
  EXPECT_THAT(job.problem().message, HasSubstr("A* takes no weight"));
}

TEST(ConvertCore, JobByReferenceUsesTheLookup) {
  PlanRequestMsg msg = small_inline_request();
  const auto stored =
      std::make_shared<const core::Grid>(*to_grid(std::get<OccupancyGridMsg>(msg.grid)));
  msg.grid = MapRefMsg{"lab", 2};
  auto job = to_job(msg);  // no lookup: the server holds no maps
  ASSERT_FALSE(job);
  EXPECT_EQ(job.problem().code, StatusCode::unknown_map);
  EXPECT_THAT(job.problem().message, HasSubstr("no map 'lab' version 2"));

  const MapLookup lookup = [&](const MapRefMsg& ref) {
    return ref.map_id == "lab" ? stored : nullptr;
  };
  job = to_job(msg, {}, lookup);
  ASSERT_TRUE(job) << job.problem().message;
  EXPECT_EQ(job->grid, stored);  // shared, not copied
  msg.grid = MapRefMsg{"attic", 0};
  job = to_job(msg, {}, lookup);
  EXPECT_EQ(job.problem().code, StatusCode::unknown_map);
  EXPECT_THAT(job.problem().message, HasSubstr("no map 'attic' on this server"));
}

TEST(ConvertCore, ReplyFromAResult) {
  const PlanRequestMsg request = full_request(3);
  core::PlanResult result;
  result.status = core::Status::ok;
  result.path = {{0, 0}, {1, 1}, {2, 1}};
  result.telemetry.expansions = 12;
  result.telemetry.rstar.k = 4;
  PlanReplyMsg reply = to_reply(request, result);
  EXPECT_EQ(reply.client_id, request.client_id);
  EXPECT_EQ(reply.request_id, request.request_id);
  EXPECT_EQ(reply.status, StatusCode::ok);
  EXPECT_EQ(reply.path, result.path);
  EXPECT_EQ(reply.telemetry.expansions, 12u);

  Limits limits;
  limits.max_path_cells = 2;
  reply = to_reply(request, result, limits);
  EXPECT_EQ(reply.status, StatusCode::grid_too_large);
  EXPECT_TRUE(reply.path.empty());
  EXPECT_THAT(reply.message, HasSubstr("3 cells"));

  reply = to_reply(request.client_id, 5, Validation::fail(StatusCode::busy, "queue full (64)"));
  EXPECT_EQ(reply.status, StatusCode::busy);
  EXPECT_EQ(reply.request_id, 5u);
  EXPECT_EQ(reply.message, "queue full (64)");
}

TEST(ConvertCore, RequestFromAQueryRoundTrips) {
  core::Query q;
  q.start = {1, 2};
  q.goal = {3, 4};
  q.algorithm = core::Algorithm::rstar;
  q.costs = core::CostModel::octile();
  q.diagonal = core::DiagonalRule::corner_cutting;
  q.weight = 4;
  q.rstar = {9, 50.5, 300};
  q.variant = core::RStarVariant::paper;
  q.seed = 0;
  const PlanRequestMsg msg = to_request(q, MapRefMsg{"m", 0}, 11, 100);
  EXPECT_EQ(msg.request_id, 11u);
  EXPECT_EQ(msg.timeout_ms, 100u);
  const auto back = to_query(msg);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->start, q.start);
  EXPECT_EQ(back->goal, q.goal);
  EXPECT_EQ(back->algorithm, q.algorithm);
  EXPECT_EQ(back->costs, q.costs);
  EXPECT_EQ(back->diagonal, q.diagonal);
  EXPECT_EQ(back->weight, q.weight);
  EXPECT_EQ(back->rstar.k, q.rstar.k);
  EXPECT_EQ(back->rstar.delta, q.rstar.delta);
  EXPECT_EQ(back->rstar.m, q.rstar.m);
  EXPECT_EQ(back->variant, q.variant);
  EXPECT_EQ(back->seed, q.seed);

  q.costs = core::CostModel::paper();
  EXPECT_EQ(to_query(to_request(q, MapRefMsg{}, 1))->costs, core::CostModel::paper());
  q.costs = {10, 14, 10};
  EXPECT_THROW(to_request(q, MapRefMsg{}, 1), std::invalid_argument);
}

// ---- Status codes -----------------------------------------------------------------------------

TEST(Messages, StatusCodesMapOneToOneToCore) {
  for (int i = 0; i <= static_cast<int>(core::Status::invalid_params); ++i) {
    const auto s = static_cast<core::Status>(i);
    EXPECT_EQ(to_core(to_wire(s)), s);
    EXPECT_EQ(to_string(to_wire(s)), core::to_string(s));
  }
  for (const StatusCode c : {StatusCode::busy, StatusCode::shutting_down, StatusCode::unknown_map,
                             StatusCode::grid_too_large, StatusCode::malformed,
                             StatusCode::internal, StatusCode::forbidden}) {
    EXPECT_FALSE(to_core(c).has_value()) << to_string(c);
  }
  EXPECT_FALSE(is_retryable(StatusCode::forbidden));
  EXPECT_EQ(to_string(StatusCode::forbidden), "forbidden");
  EXPECT_TRUE(is_retryable(StatusCode::busy));
  EXPECT_TRUE(is_retryable(StatusCode::shutting_down));
  EXPECT_FALSE(is_retryable(StatusCode::malformed));
  EXPECT_FALSE(is_retryable(StatusCode::ok));
  EXPECT_EQ(to_string(StatusCode::grid_too_large), "grid_too_large");
  EXPECT_EQ(to_hex(Guid{0x01, 0xAB, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF}),
            "01ab" + std::string(26, '0') + "ff");
}

}  // namespace
}  // namespace rstar::wire
