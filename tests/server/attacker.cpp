// An outside participant attacking rstar-server, for the trust tests (test_trust.cpp): written
// against idl/rstar.idl's generated C types and Cyclone's C API alone, as any program on the
// domain could be. Only the participant comes from rstar::wire, so that it can join a secure
// domain with an identity of its own (DDS Security's properties); no other rstar code.
//
//   attacker MODE --domain D --partition P [--security DIR] [--count N] [--seconds S] [--map-id ID]
//
// Modes (each prints `key=value` lines on stdout, exit 0 when it could run):
//   impersonate  finds another participant's request writer in DDS discovery (the DCPSPublication
//                built-in topic), writes N requests with that writer's GUID as client_id and ids
//                1..N on an open grid of its own, and one honest request with its own id; counts
//                the replies addressed to itself by status.
//   cancel       the same victim; writes cancels with its client_id for ids 1..N, over and over
//                for S seconds; counts the replies addressed to itself.
//   maps         publishes an open grid under map id ID (version 99) and N maps of its own ids,
//                then stays (alive, its maps registered) for S seconds.

#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "rstar.h"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/security.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct Args {
  std::string mode;
  std::uint32_t domain = 0;
  std::string partition;
  std::string security;
  int count = 20;
  int seconds = 3;
  std::string map_id = "robot-map";
};

[[noreturn]] void fail(const std::string& why) {
  std::cerr << "attacker: " << why << "\n";
  std::exit(2);
}

dds_entity_t checked(dds_entity_t e, const char* what) {
  if (e < 0) fail(std::string(what) + ": " + dds_strretcode(e));
  return e;
}

std::string hex(const std::uint8_t* b, std::size_t n) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += kDigits[b[i] >> 4];
    s += kDigits[b[i] & 15];
  }
  return s;
}

/// Whether an endpoint's QoS names this partition.
bool in_partition_named(const dds_qos_t* qos, const std::string& partition) {
  uint32_t n = 0;
  char** names = nullptr;
  if (!dds_qget_partition(qos, &n, &names)) return false;
  bool found = false;
  for (uint32_t i = 0; i < n; ++i) {
    found = found || partition == names[i];
    dds_free(names[i]);
  }
  dds_free(names);
  return found;
}

/// The GUID of another participant's request writer on `partition`, from DDS discovery: the
/// client library's own writer there, whose GUID is its client id (its writers on the servers'
/// own partitions have GUIDs of their own).
bool find_victim(dds_entity_t participant, const std::string& partition,
                 std::uint8_t (&victim)[16]) {
  dds_guid_t own;
  if (dds_get_guid(participant, &own) != DDS_RETCODE_OK) fail("dds_get_guid");
  const dds_entity_t reader =
      checked(dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
              "DCPSPublication reader");
  const auto deadline = Clock::now() + 60s;
  while (Clock::now() < deadline) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    bool found = false;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (std::strcmp(ep->topic_name, "rstar/plan_request") != 0) continue;
      if (std::memcmp(ep->key.v, own.v, 12) == 0) continue;  // our own writer
      if (!in_partition_named(ep->qos, partition)) continue;
      std::memcpy(victim, ep->key.v, 16);
      found = true;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    if (found) return true;
    std::this_thread::sleep_for(10ms);  // the poll interval of the wait
  }
  return false;
}

dds_qos_t* reliable_keep_all() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

dds_entity_t in_partition(dds_entity_t participant, const std::string& partition, bool publisher) {
  dds_qos_t* q = dds_create_qos();
  const char* names[] = {partition.c_str()};
  dds_qset_partition(q, 1, names);
  const dds_entity_t e = publisher ? dds_create_publisher(participant, q, nullptr)
                                   : dds_create_subscriber(participant, q, nullptr);
  dds_delete_qos(q);
  return checked(e, "publisher / subscriber");
}

void wait_matched(dds_entity_t writer) {
  const auto deadline = Clock::now() + 60s;
  dds_publication_matched_status_t st{};
  while (Clock::now() < deadline) {
    if (dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK && st.current_count > 0)
      return;
    std::this_thread::sleep_for(10ms);  // the poll interval of the wait
  }
  fail("no server matched the writer");
}

/// An open 64 x 64 grid (no walls at all).
std::vector<std::int8_t> open_grid() {
  return std::vector<std::int8_t>(64 * 64, 0);
}

void fill_grid(rstar_OccupancyGrid& g, std::vector<std::int8_t>& cells) {
  g.width = 64;
  g.height = 64;
  g.resolution = 0.05f;
  g.data._length = static_cast<std::uint32_t>(cells.size());
  g.data._maximum = g.data._length;
  g.data._buffer = cells.data();
  g.data._release = false;
}

/// Replies addressed to `self` by status, taken until `want` of them or the deadline.
std::map<int, int> take_own_replies(dds_entity_t reader, const std::uint8_t (&self)[16], int want,
                                    std::chrono::seconds patience, int& others) {
  std::map<int, int> by_status;
  int got = 0;
  const auto deadline = Clock::now() + patience;
  while (got < want && Clock::now() < deadline) {
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    const dds_return_t n = dds_take(reader, samples, infos, 64, 64);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* r = static_cast<const rstar_PlanReply*>(samples[i]);
      if (std::memcmp(r->client_id, self, 16) == 0) {
        ++by_status[static_cast<int>(r->status)];
        ++got;
      } else {
        ++others;  // another participant's reply: without DDS Security anyone may read them
      }
    }
    if (n > 0) {
      dds_return_loan(reader, samples, n);
    } else {
      std::this_thread::sleep_for(5ms);  // the poll interval of the wait
    }
  }
  return by_status;
}

void print_statuses(const std::map<int, int>& by_status) {
  const int forbidden =
      by_status.contains(rstar_STATUS_FORBIDDEN) ? by_status.at(rstar_STATUS_FORBIDDEN) : 0;
  const int ok = by_status.contains(rstar_STATUS_OK) ? by_status.at(rstar_STATUS_OK) : 0;
  std::cout << "forbidden=" << forbidden << "\nok=" << ok << "\n";
  for (const auto& [status, n] : by_status)
    std::cout << "status_" << status << "=" << n << "\n";
}

int impersonate_or_cancel(const Args& a, dds_entity_t participant) {
  std::uint8_t victim[16];
  if (!find_victim(participant, a.partition, victim))
    fail("no other participant's request writer found");
  std::cout << "victim=" << hex(victim, 16) << std::endl;

  const dds_entity_t pub = in_partition(participant, a.partition, true);
  const dds_entity_t sub = in_partition(participant, a.partition, false);
  dds_qos_t* q = reliable_keep_all();
  const dds_entity_t request_topic =
      checked(dds_create_topic(participant, &rstar_PlanRequest_desc, "rstar/plan_request", nullptr,
                               nullptr),
              "request topic");
  const dds_entity_t reply_topic = checked(
      dds_create_topic(participant, &rstar_PlanReply_desc, "rstar/plan_reply", nullptr, nullptr),
      "reply topic");
  const dds_entity_t replies = checked(dds_create_reader(sub, reply_topic, q, nullptr), "replies");
  const dds_entity_t requests =
      checked(dds_create_writer(pub, request_topic, q, nullptr), "requests");
  dds_entity_t cancels = 0;
  if (a.mode == "cancel") {
    const dds_entity_t cancel_topic =
        checked(dds_create_topic(participant, &rstar_Cancel_desc, "rstar/cancel", nullptr, nullptr),
                "cancel topic");
    cancels = checked(dds_create_writer(pub, cancel_topic, q, nullptr), "cancels");
  }
  dds_delete_qos(q);
  dds_guid_t own;
  if (dds_get_guid(a.mode == "cancel" ? cancels : requests, &own) != DDS_RETCODE_OK)
    fail("dds_get_guid");
  std::uint8_t self[16];
  std::memcpy(self, own.v, 16);
  wait_matched(requests);
  // Volatile topics: a cancel written before the server's cancel reader matched reaches nobody
  // (with DDS Security each endpoint's match takes its own handshake of crypto tokens).
  if (cancels != 0) wait_matched(cancels);
  // The server's reply writer must have matched our reader, or its answers go nowhere.
  const auto deadline = Clock::now() + 60s;
  dds_subscription_matched_status_t sm{};
  while (Clock::now() < deadline &&
         (dds_get_subscription_matched_status(replies, &sm) != DDS_RETCODE_OK ||
          sm.current_count == 0))
    std::this_thread::sleep_for(10ms);  // the poll interval of the wait

  int want = 0;
  if (a.mode == "impersonate") {
    std::vector<std::int8_t> cells = open_grid();
    auto write_request = [&](const std::uint8_t* client, std::uint64_t id) {
      rstar_PlanRequest r{};
      std::memcpy(r.client_id, client, 16);
      r.request_id = id;
      r.grid._d = rstar_GRID_INLINE;
      fill_grid(r.grid._u.grid, cells);
      r.start = {0, 32};
      r.goal = {63, 32};
      r.algorithm = rstar_ALGORITHM_ASTAR;
      r.timeout_ms = 30000;
      if (dds_write(requests, &r) != DDS_RETCODE_OK) fail("dds_write request");
    };
    for (int id = 1; id <= a.count; ++id)
      write_request(victim, static_cast<std::uint64_t>(id));
    write_request(self, 1'000'000);  // an honest one: answered like anyone's
    want = a.count + 1;
  } else {
    // Cancels for ids 1..N, over and over, until the seconds are up.
    const auto until = Clock::now() + std::chrono::seconds(a.seconds);
    int rounds = 0;
    do {
      for (int id = 1; id <= a.count; ++id) {
        rstar_Cancel c{};
        std::memcpy(c.client_id, victim, 16);
        c.request_id = static_cast<std::uint64_t>(id);
        if (dds_write(cancels, &c) != DDS_RETCODE_OK) fail("dds_write cancel");
        ++want;
      }
      ++rounds;
      std::this_thread::sleep_for(20ms);  // the attack's pace, deciding nothing
    } while (Clock::now() < until);
    std::cout << "rounds=" << rounds << "\n";
  }
  std::cout << "sent=" << want << std::endl;
  int others = 0;
  print_statuses(take_own_replies(replies, self, want, 60s, others));
  std::cout << "replies_to_others=" << others << std::endl;
  return 0;
}

int maps(const Args& a, dds_entity_t participant) {
  const dds_entity_t pub = in_partition(participant, a.partition, true);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t topic = checked(
      dds_create_topic(participant, &rstar_Map_desc, "rstar/map", nullptr, nullptr), "map topic");
  const dds_entity_t writer = checked(dds_create_writer(pub, topic, q, nullptr), "map writer");
  dds_delete_qos(q);
  wait_matched(writer);
  std::vector<std::int8_t> cells = open_grid();
  auto publish = [&](const std::string& id, std::uint32_t version) {
    rstar_Map m{};
    std::snprintf(m.map_id, sizeof(m.map_id), "%s", id.c_str());
    m.version = version;
    fill_grid(m.grid, cells);
    if (dds_write(writer, &m) != DDS_RETCODE_OK) fail("dds_write map");
  };
  publish(a.map_id, 99);
  for (int i = 0; i < a.count; ++i)
    publish("junk-" + std::to_string(i), 1);
  if (dds_wait_for_acks(writer, DDS_SECS(60)) != DDS_RETCODE_OK) fail("maps not acknowledged");
  std::cout << "published=" << (a.count + 1) << std::endl;
  // Alive (its maps held) for as long as the test asked: the attack's length, deciding nothing.
  std::this_thread::sleep_for(std::chrono::seconds(a.seconds));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (argc < 2) fail("usage: attacker MODE --domain D --partition P [...]");
  a.mode = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--domain") {
      a.domain = static_cast<std::uint32_t>(std::stoul(v));
    } else if (k == "--partition") {
      a.partition = v;
    } else if (k == "--security") {
      a.security = v;
    } else if (k == "--count") {
      a.count = std::stoi(v);
    } else if (k == "--seconds") {
      a.seconds = std::stoi(v);
    } else if (k == "--map-id") {
      a.map_id = v;
    } else {
      fail("unknown option " + k);
    }
  }
  try {
    const auto participant = rstar::wire::make_participant(a.domain, {a.security, {}});
    if (a.mode == "impersonate" || a.mode == "cancel")
      return impersonate_or_cancel(a, participant.handle());
    if (a.mode == "maps") return maps(a, participant.handle());
    fail("unknown mode " + a.mode);
  } catch (const std::exception& e) {
    fail(e.what());
  }
}
