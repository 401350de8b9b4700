// DDS Security end to end: an in-process rstar::server secured with the server identity of a
// development PKI made at test time by docker/security/make-dev-pki.sh, and the rstar-client
// binary as the participants that try to use it. Domains 90..96, one per test (the governance
// documents accept domains 0..230 only), a partition unique to each test.
//
// Each participant identity is a process of its own: the server's here, each client's in its
// rstar-client, so every exchange goes through discovery, the authentication handshake and
// access control on the wire, as between hosts.

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rstar/client/client.hpp"
#include "rstar/server/server.hpp"
#include "rstar/wire/dds.hpp"
#include "rstar/wire/endpoints.hpp"
#include "rstar/wire/security.hpp"
#include "security_test_util.hpp"

namespace rstar::test {
namespace {

/// The first of this suite's domains (90..96, one per test, each test setting domain_ first): the
/// governance documents of make-dev-pki.sh accept domains 0..230.
constexpr std::uint32_t kDomain = 90;
/// How long a client that should find no server waits for one.
constexpr const char* kShortServerWaitMs = "3000";
/// How long a client that should find the server may wait for it.
constexpr const char* kLongServerWaitMs = "30000";

/// A 32 x 6 map with a wall that leaves one gap, so the path is not a straight line.
constexpr const char* kMap =
    "type octile\nheight 6\nwidth 32\nmap\n"
    "................................\n"
    "................................\n"
    "@@@@@@@@@@@@@@@@@@@@@@@@@@@@@.@@\n"
    "................................\n"
    "................................\n"
    "................................\n";

class Secure : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(make_pki(pki_, scratch()));
    map_ = scratch() / "wall.map";
    write_text(map_, kMap);
  }

  const fs::path& scratch() const { return dir_.path(); }
  fs::path identity(const std::string& name) const { return pki_ / name; }

  /// An in-process server on this test's partition, secured with `security` (none if empty).
  std::unique_ptr<server::Server> start_server(const fs::path& security) {
    server::ServerOptions o;
    o.domain = domain_;
    o.partitions = {partition_};
    o.workers = 1;
    o.server_id = "secure-" + std::to_string(::getpid());
    o.security_dir = security;
    auto s = std::make_unique<server::Server>(o);
    s->start();
    return s;
  }

  /// rstar-client plan on this test's domain and partition, JSON output, and `extra`.
  Ran plan(const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {RSTAR_CLIENT_BINARY, "plan", "--map",  map_.string(),
                                     "--start",           "0,0",  "--goal", "31,5",
                                     "--format",          "json"};
    if (std::find(extra.begin(), extra.end(), "--local") == extra.end()) {
      argv.insert(argv.end(), {"--domain", std::to_string(domain_), "--partition", partition_});
    }
    // A client that should find the server may need long for the handshake under a sanitizer.
    if (std::find(extra.begin(), extra.end(), "--server-wait-ms") == extra.end()) {
      argv.insert(argv.end(), {"--server-wait-ms", kLongServerWaitMs});
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv, scratch());
  }

  static std::uint64_t received(const server::Server& s) { return s.counters().received; }

  TempDir dir_;
  fs::path pki_ = dir_.path() / "pki";
  fs::path map_;
  std::string partition_ = unique_partition();
  /// This test's own domain: each test sets it first.
  std::uint32_t domain_{kDomain};
};

TEST_F(Secure, AnAuthorisedClientPlansOverASecureServerAsItWouldLocally) {
  domain_ = kDomain + 0;
  const auto server = start_server(identity("server"));
  const Ran secure = plan({"--security", identity("client").string()});
  ASSERT_EQ(secure.exit_code, 0) << secure.err;
  const Ran local = plan({"--local"});
  ASSERT_EQ(local.exit_code, 0) << local.err;

  const auto over_dds = nlohmann::json::parse(secure.out);
  const auto in_process = nlohmann::json::parse(local.out);
  EXPECT_EQ(over_dds["status"], "ok");
  EXPECT_EQ(over_dds["path"], in_process["path"]);
  EXPECT_EQ(over_dds["cost"], in_process["cost"]);
  EXPECT_EQ(over_dds["expansions"], in_process["expansions"]);
  EXPECT_EQ(received(*server), 1u);
  EXPECT_EQ(server->counters().ok, 1u);

  // status, too, sees the server through the secure domain.
  const Ran status = run({RSTAR_CLIENT_BINARY, "status", "--domain", std::to_string(domain_),
                          "--partition", partition_, "--security", identity("client").string(),
                          "--format", "json", "--wait-ms", kLongServerWaitMs},
                         scratch());
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find(server->id()), std::string::npos) << status.out;

  // load, with maps published on rstar/map and requests naming them.
  const Ran load = run({RSTAR_CLIENT_BINARY,
                        "load",
                        "--domain",
                        std::to_string(domain_),
                        "--partition",
                        partition_,
                        "--security",
                        identity("client").string(),
                        "--server-wait-ms",
                        kLongServerWaitMs,
                        "--testbed",
                        "rect",
                        "--testbed-size",
                        "32",
                        "--testbed-count",
                        "2",
                        "--map-ref",
                        "-n",
                        "4",
                        "--quiet"},
                       scratch());
  ASSERT_EQ(load.exit_code, 0) << load.err;
  EXPECT_NE(load.out.find("ok 4 (100.0 %)"), std::string::npos) << load.out;
  EXPECT_GE(server->counters().ok, 5u);  // the plan, and load's (maps are withdrawn at its exit)
}

TEST_F(Secure, ParticipantsWithoutATrustedIdentityNeitherMatchNorReachTheServer) {
  domain_ = kDomain + 1;
  const fs::path other_pki = scratch() / "other-pki";
  ASSERT_TRUE(make_pki(other_pki, scratch()));
  const auto server = start_server(identity("server"));

  // An identity and permissions signed by another PKI's CAs: the handshake fails.
  const Ran foreign =
      plan({"--security", (other_pki / "client").string(), "--server-wait-ms", kShortServerWaitMs});
  EXPECT_EQ(foreign.exit_code, 3) << foreign.err;
  EXPECT_NE(foreign.err.find("no rstar server found"), std::string::npos) << foreign.err;

  // No security at all: the governance admits no unauthenticated participant.
  const Ran plain = plan({"--server-wait-ms", kShortServerWaitMs});
  EXPECT_EQ(plain.exit_code, 3) << plain.err;
  EXPECT_NE(plain.err.find("no rstar server found"), std::string::npos) << plain.err;
  EXPECT_EQ(received(*server), 0u);

  // The same server, domain and partition do serve a client of their own PKI.
  const Ran trusted = plan({"--security", identity("client").string()});
  EXPECT_EQ(trusted.exit_code, 0) << trusted.err;
  EXPECT_EQ(received(*server), 1u);
}

TEST_F(Secure, AClientNotPermittedToPublishRequestsCannotSendOne) {
  domain_ = kDomain + 2;
  const auto server = start_server(identity("server"));
  const Ran reader = plan({"--security", identity("reader").string()});
  EXPECT_EQ(reader.exit_code, 2) << reader.err;
  EXPECT_NE(reader.err.find("rstar/plan_request"), std::string::npos) << reader.err;
  EXPECT_NE(reader.err.find("Not Allowed By Security"), std::string::npos) << reader.err;
  EXPECT_EQ(received(*server), 0u);
}

// The reader identity's permissions grant subscribing to replies and status, nothing else.
TEST_F(Secure, PermissionsDecideWhichEndpointsAParticipantMayCreate) {
  domain_ = kDomain + 3;
  const auto participant = wire::make_participant(domain_, {identity("reader"), {}});
  wire::EndpointOptions where;
  where.partitions = {partition_};
  EXPECT_NO_THROW(wire::StatusReader(participant, where));
  EXPECT_NO_THROW(wire::ReplyReader(participant, where));
  const auto refused = [&](auto make) {
    try {
      make();
    } catch (const wire::dds::Error& e) {
      return e.code() == wire::dds::Error::kNotAllowedBySecurity;
    }
    return false;
  };
  EXPECT_TRUE(refused([&] { wire::RequestWriter(participant, where); }));
  EXPECT_TRUE(refused([&] { wire::MapWriter(participant, where); }));
  EXPECT_TRUE(refused([&] { wire::CancelWriter(participant, where); }));
  EXPECT_TRUE(refused([&] { wire::RequestReader(participant, where); }));
  EXPECT_TRUE(refused([&] { wire::StatusWriter(participant, where); }));
}

TEST_F(Secure, ATamperedPermissionsDocumentIsRefusedWithAClearMessage) {
  domain_ = kDomain + 4;
  const fs::path tampered = scratch() / "tampered-client";
  fs::copy(identity("client"), tampered);
  tamper(tampered / wire::security_file::kPermissions);

  try {
    (void)wire::make_participant(domain_, {tampered, {}});
    ADD_FAILURE() << "a participant was created with a tampered permissions document";
  } catch (const wire::SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("refused the participant"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(tampered.string()), std::string::npos);
  }
  client::ClientOptions options;
  options.domain = domain_;
  options.security_dir = tampered;
  EXPECT_THROW(client::Client{options}, std::runtime_error);

  const Ran client = plan({"--security", tampered.string()});
  EXPECT_EQ(client.exit_code, 2) << client.err;
  EXPECT_NE(client.err.find("error: --security " + tampered.string() +
                            ": DDS Security refused the participant"),
            std::string::npos)
      << client.err;

  const fs::path tampered_server = scratch() / "tampered-server";
  fs::copy(identity("server"), tampered_server);
  tamper(tampered_server / wire::security_file::kPermissions);
  const Ran server = run({RSTAR_SERVER_BINARY, "--domain", std::to_string(domain_), "--partition",
                          partition_, "--security", tampered_server.string()},
                         scratch());
  EXPECT_EQ(server.exit_code, 1) << server.err;
  EXPECT_NE(server.err.find("rstar-server: DDS Security refused the participant"),
            std::string::npos)
      << server.err;
}

TEST_F(Secure, ATamperedGovernanceDocumentIsRefused) {
  domain_ = kDomain + 5;
  const fs::path tampered = scratch() / "tampered-governance";
  fs::copy(identity("client"), tampered);
  tamper(tampered / wire::security_file::kGovernance);
  EXPECT_THROW((void)wire::make_participant(domain_, {tampered, {}}), wire::SecurityError);
}

TEST_F(Secure, AMissingDocumentOrPluginIsNamed) {
  domain_ = kDomain + 6;
  const fs::path incomplete = scratch() / "incomplete";
  fs::copy(identity("client"), incomplete);
  fs::remove(incomplete / wire::security_file::kPrivateKey);
  try {
    (void)wire::make_participant(domain_, {incomplete, {}});
    ADD_FAILURE() << "no error for a missing key";
  } catch (const wire::SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find((incomplete / "key.pem").string()), std::string::npos)
        << e.what();
  }
  try {
    (void)wire::make_participant(domain_, {identity("client"), scratch() / "no-plugins"});
    ADD_FAILURE() << "no error for a missing plugin folder";
  } catch (const wire::SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("libdds_security_auth.so"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("RSTAR_SECURITY_PLUGINS"), std::string::npos);
  }
  // The binaries take both from the environment too.
  const Ran server = run({"/usr/bin/env", "RSTAR_SECURITY_DIR=" + incomplete.string(),
                          RSTAR_SERVER_BINARY, "--domain", std::to_string(domain_)},
                         scratch());
  EXPECT_EQ(server.exit_code, 1) << server.err;
  EXPECT_NE(server.err.find("key.pem does not exist"), std::string::npos) << server.err;
  const fs::path no_plugins = scratch() / "no-plugins";
  const Ran client = run(
      {"/usr/bin/env", "RSTAR_SECURITY_PLUGINS=" + no_plugins.string(), RSTAR_CLIENT_BINARY,
       "status", "--domain", std::to_string(domain_), "--security", identity("client").string()},
      scratch());
  EXPECT_EQ(client.exit_code, 2) << client.err;
  EXPECT_NE(client.err.find((no_plugins / "libdds_security_auth.so").string()), std::string::npos)
      << client.err;
}

}  // namespace
}  // namespace rstar::test
