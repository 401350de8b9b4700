// The other process of the cross-process wire test: answers one PlanRequest over real loopback
// UDP, then exits when the test sends a Cancel. Usage: wire_echo_peer DOMAIN PARTITION.
// Exit code 0 when the request equalled test::full_request(501) and the reply went out.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "wire_samples.hpp"

namespace {

using namespace rstar::wire;
using namespace std::chrono_literals;

constexpr auto kPatience = 20s;

template <class Msg>
bool take_one(const dds::Participant& participant, ReaderOf<Msg>& reader,
              std::vector<Received<Msg>>& out) {
  dds::WaitSet waitset(participant);
  waitset.attach(reader.condition(), 1);
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (reader.take(out) == 0) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    waitset.wait(deadline - now);
  }
  return true;
}

int serve(std::uint32_t domain, const std::string& partition) {
  dds::Participant participant(domain);
  EndpointOptions options;
  options.partitions = {partition};
  RequestReader requests(participant, options);
  ReplyWriter replies(participant, options);
  CancelReader cancels(participant, options);

  std::vector<Received<PlanRequestMsg>> got;
  if (!take_one(participant, requests, got)) {
    std::fprintf(stderr, "echo peer: no request within the patience\n");
    return 2;
  }
  const Received<PlanRequestMsg>& request = got.front();
  PlanReplyMsg reply = test::full_reply(request.msg.client_id, request.msg.request_id, 1002);
  int code = 0;
  if (!request.problem.ok() || !(request.msg == test::full_request(501))) {
    reply.status = StatusCode::malformed;
    reply.message = "the request differs from full_request(501): " + request.problem.message;
    code = 3;
  }
  // Replies are volatile: write only once the requester's reader is matched on this side too.
  if (!replies.wait_for_readers(1, kPatience)) return 4;
  replies.write(reply);

  std::vector<Received<CancelMsg>> done;
  if (!take_one(participant, cancels, done)) return 5;
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DOMAIN PARTITION\n", argv[0]);
    return 64;
  }
  try {
    return serve(static_cast<std::uint32_t>(std::strtoul(argv[1], nullptr, 10)), argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "echo peer: %s\n", e.what());
    return 1;
  }
}
