#include "rstar/wire/security.hpp"

#include <dds/dds.h>
#include <dds/security/dds_security_api_defs.h>

#include <cstdlib>
#include <fstream>
#include <system_error>

namespace rstar::wire {
namespace {

namespace fs = std::filesystem;

/// The file, absolute, after checking that it can be read; `hint` ends the error message.
fs::path readable(const fs::path& file, const char* what, const std::string& hint = "") {
  std::error_code ec;
  const fs::path absolute = fs::absolute(file, ec);
  const fs::path& shown = ec ? file : absolute;
  if (!fs::is_regular_file(shown, ec)) {
    throw SecurityError("DDS Security: " + std::string(what) + " " + shown.string() +
                        " does not exist (or is not a file)" + hint);
  }
  if (!std::ifstream(shown, std::ios::binary)) {
    throw SecurityError("DDS Security: " + std::string(what) + " " + shown.string() +
                        " cannot be read" + hint);
  }
  return shown;
}

std::string file_uri(const fs::path& path) {
  return "file:" + path.string();
}

}  // namespace

fs::path security_plugins_dir(const Security& security) {
  if (!security.plugins.empty()) return security.plugins;
  const char* env = std::getenv(kSecurityPluginsEnv);
  if (env != nullptr && *env != '\0') return env;
  return kDefaultSecurityPlugins;
}

dds::Qos security_qos(const Security& security) {
  dds::Qos qos;
  if (!security.enabled()) return qos;
  const fs::path& dir = security.dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw SecurityError("DDS Security: the security directory " + dir.string() +
                        " does not exist (make one with docker/security/make-dev-pki.sh)");
  }
  namespace f = security_file;
  const auto doc = [&](const char* name, const char* what) {
    return file_uri(readable(dir / name, what));
  };
  qos.property(DDS_SEC_PROP_AUTH_IDENTITY_CA, doc(f::kIdentityCa, "the identity CA certificate"))
      .property(DDS_SEC_PROP_AUTH_IDENTITY_CERT, doc(f::kCertificate, "the identity certificate"))
      .property(DDS_SEC_PROP_AUTH_PRIV_KEY, doc(f::kPrivateKey, "the private key"))
      .property(DDS_SEC_PROP_ACCESS_PERMISSIONS_CA,
                doc(f::kPermissionsCa, "the permissions CA certificate"))
      .property(DDS_SEC_PROP_ACCESS_GOVERNANCE, doc(f::kGovernance, "the signed governance"))
      .property(DDS_SEC_PROP_ACCESS_PERMISSIONS, doc(f::kPermissions, "the signed permissions"));

  const fs::path plugins = security_plugins_dir(security);
  const auto plugin = [&](const char* name) {
    return readable(plugins / name, "the plugin",
                    std::string("; set ") + kSecurityPluginsEnv + " to the folder that has it")
        .string();
  };
  qos.property(DDS_SEC_PROP_AUTH_LIBRARY_PATH, plugin("libdds_security_auth.so"))
      .property(DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication")
      .property(DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication")
      .property(DDS_SEC_PROP_ACCESS_LIBRARY_PATH, plugin("libdds_security_ac.so"))
      .property(DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control")
      .property(DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control")
      .property(DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, plugin("libdds_security_crypto.so"))
      .property(DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto")
      .property(DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto");
  return qos;
}

dds::Participant make_participant(std::uint32_t domain, const Security& security) {
  if (!security.enabled()) return dds::Participant(domain);
  const dds::Qos qos = security_qos(security);
  try {
    return dds::Participant(domain, qos);
  } catch (const dds::Error& e) {
    throw SecurityError(
        "DDS Security refused the participant with the documents in " + security.dir.string() +
        " (" + e.what() +
        "). Check that cert.pem was signed by identity_ca.pem and matches key.pem, that "
        "governance.p7s and permissions.p7s were signed by permissions_ca.pem and not changed "
        "since, that the permissions' subject_name is the certificate's subject and that their "
        "validity covers today; Cyclone's log says which check failed");
  }
}

}  // namespace rstar::wire
