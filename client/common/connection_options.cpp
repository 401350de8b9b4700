#include "common/connection_options.hpp"

#include <CLI/CLI.hpp>

namespace rstar::cli {

void add_connection_options(CLI::App& app, ConnectionOptions& options, bool planning) {
  const std::string group = "Service";
  if (planning) {
    app.add_flag("--local", options.local,
                 "Plan in this process instead of asking the rstar servers over DDS")
        ->group(group);
  }
  // As rstar-server reads them, so that one environment configures both.
  app.add_option("--domain", options.domain,
                 "DDS domain id (default: RSTAR_DOMAIN, else CYCLONEDDS_URI's, else 0)")
      ->envname("RSTAR_DOMAIN")
      ->check(CLI::Range(0, 232))
      ->group(group);
  app.add_option("--partition", options.partitions,
                 "DDS partition; repeat for several (default: RSTAR_PARTITIONS, comma-separated, "
                 "else the default partition)")
      ->envname("RSTAR_PARTITIONS")
      ->delimiter(',')
      ->group(group);
  app.add_option("--security", options.security,
                 "DDS Security: a directory with identity_ca.pem, cert.pem, key.pem, "
                 "permissions_ca.pem, governance.p7s and permissions.p7s (see "
                 "docker/security/make-dev-pki.sh); plugins from RSTAR_SECURITY_PLUGINS, else "
                 "Debian's (default: RSTAR_SECURITY_DIR, else no security)")
      ->envname("RSTAR_SECURITY_DIR")
      ->group(group);
  if (!planning) return;
  app.add_option("--server-wait-ms", options.server_wait_ms,
                 "How long to wait for a server before giving up (exit code 3)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{3'600'000}))
      ->capture_default_str()
      ->group(group);
  app.add_option("--reply-wait-ms", options.reply_wait_ms,
                 "How long to wait for each reply (exit code 3 after); 0 = --timeout-ms + 10 s, "
                 "or 70 s without --timeout-ms")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{24LL * 3'600'000}))
      ->capture_default_str()
      ->group(group);
}

}  // namespace rstar::cli
