// A second client process for test_flood: writes requests that each name a map nobody published
// (every one is refused at intake, so each is a reply the server writes at once) for a given time,
// retrying a write that DDS pushes back on, while a thread takes its replies; then waits for the
// replies still owed. It is a process of its own because Cyclone receives for every participant
// of a process on one thread: a client in the test's process would be held up with the one the
// test stalls.
//
//   flood_peer DOMAIN PARTITION SECONDS PATIENCE_SECONDS
//
// Prints "flooding" once 300 requests are written, then "written N answered M duplicated D wrong
// W first_unanswered F shed_reported S" (F: the lowest request id not answered, 0 for none; S: the
// largest shed a server status gave while it flooded) and exits 0 when every
// request written was answered once with unknown_map, at least 300 were written, and no reply
// went PATIENCE_SECONDS without the next one after the last write (nor 4 × PATIENCE_SECONDS in
// all), else 1 (2: bad usage or no server).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "raw_client.hpp"
#include "rstar/core/planner.hpp"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace wire = rstar::wire;

/// Requests written when "flooding" is printed.
constexpr std::size_t kFlooding = 300;

int run(std::uint32_t domain, const std::string& partition, std::chrono::duration<double> flood,
        std::chrono::duration<double> patience) {
  rstar::server::test::RawClient client(domain, partition);
  if (!client.connect(30s)) {
    std::fprintf(stderr, "flood_peer: no server on domain %u partition %s\n", domain,
                 partition.c_str());
    return 2;
  }

  rstar::server::test::ReplyTaker taker(client, wire::StatusCode::unknown_map);

  const wire::PlanRequestMsg unknown =
      wire::to_request(rstar::core::Query{}, wire::MapRefMsg{"no-such-map", 0}, 0);
  std::size_t written = 0;
  std::uint64_t shed_reported = 0;  // the most the server's status said while this flooded
  const auto stop_writing = Clock::now() + flood;
  while (Clock::now() < stop_writing) {
    if (written % 64 == 0) shed_reported = std::max(shed_reported, client.most_shed_reported());
    wire::PlanRequestMsg msg = unknown;
    msg.request_id = written + 1;
    taker.expect(msg.request_id);
    try {
      client.requests().write(msg);
      if (++written == kFlooding) {
        std::printf("flooding\n");  // the test waits for this line
        std::fflush(stdout);
      }
    } catch (const wire::dds::Error& e) {
      if (e.code() != wire::dds::Error::kTimeout) throw;  // pushed back: the same id again
    }
  }
  std::printf("flooded\n");  // the test waits for this line before A takes again
  std::fflush(stdout);
  // Until every request is answered, or no reply has come for `patience` since the flood ended
  // (a server that shed some never answers them), or four times that in all.
  const auto flood_end = Clock::now();
  const auto give_up = flood_end + 4 * patience;
  while (taker.answered() < written && Clock::now() < give_up &&
         Clock::now() - std::max(flood_end, taker.last_reply()) < patience)
    std::this_thread::sleep_for(10ms);  // the poll interval of the wait
  // A quiet window for what must not come (a second copy of a reply): no condition marks the
  // absence of a duplicate, so the window only bounds how late one is still caught.
  std::this_thread::sleep_for(500ms);
  const rstar::server::test::ReplyTally tally = taker.finish();
  std::size_t first_unanswered = 0;  // 0: none
  for (std::size_t id = 1; id <= written && first_unanswered == 0; ++id)
    if (tally.seen[id] == 0) first_unanswered = id;
  std::printf(
      "written %zu answered %zu duplicated %zu wrong %zu first_unanswered %zu shed_reported %llu\n",
      written, tally.answered, tally.duplicated, tally.wrong, first_unanswered,
      static_cast<unsigned long long>(shed_reported));
  const bool all = tally.answered == written && tally.duplicated == 0 && tally.wrong == 0;
  return all && written >= kFlooding ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: flood_peer DOMAIN PARTITION SECONDS PATIENCE_SECONDS\n");
    return 2;
  }
  try {
    return run(static_cast<std::uint32_t>(std::stoul(argv[1])), argv[2],
               std::chrono::duration<double>(std::stod(argv[3])),
               std::chrono::duration<double>(std::stod(argv[4])));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flood_peer: %s\n", e.what());
    return 2;
  }
}
