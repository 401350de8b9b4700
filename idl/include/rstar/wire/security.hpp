#pragma once
// DDS Security for rstar's participants: Cyclone's authentication, access control and
// cryptography plugins, configured from a directory with a fixed layout (the one
// docker/security/make-dev-pki.sh writes per identity; server/README.md, "Secure mode"):
//
//   identity_ca.pem     the CA that signs the identity certificates of every participant
//   cert.pem, key.pem   this participant's identity certificate (X.509) and its private key
//   permissions_ca.pem  the CA that signs governance and permissions documents
//   governance.p7s      the domain's governance document, S/MIME-signed by the permissions CA
//   permissions.p7s     this identity's permissions document, S/MIME-signed likewise
//
// Plain C++ here; the Cyclone property names stay in security.cpp.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "rstar/wire/dds.hpp"

namespace rstar::wire {

/// Where Debian's libddsc0debian installs the plugins (not on the default library path).
inline constexpr const char* kDefaultSecurityPlugins = "/usr/lib/x86_64-linux-gnu/libddsc0debian";
/// Overrides kDefaultSecurityPlugins when set and not empty.
inline constexpr const char* kSecurityPluginsEnv = "RSTAR_SECURITY_PLUGINS";

/// The file names of the layout above.
namespace security_file {
inline constexpr const char* kIdentityCa = "identity_ca.pem";
inline constexpr const char* kCertificate = "cert.pem";
inline constexpr const char* kPrivateKey = "key.pem";
inline constexpr const char* kPermissionsCa = "permissions_ca.pem";
inline constexpr const char* kGovernance = "governance.p7s";
inline constexpr const char* kPermissions = "permissions.p7s";
}  // namespace security_file

/// A participant's security settings.
struct Security {
  /// The directory with the layout above; empty = no security.
  std::filesystem::path dir;
  /// The plugins' directory; empty = RSTAR_SECURITY_PLUGINS, else kDefaultSecurityPlugins.
  std::filesystem::path plugins;

  bool enabled() const { return !dir.empty(); }
};

/// DDS Security refused a participant or an endpoint (a document that does not verify, an
/// identity the CA did not sign, a topic the permissions do not grant), or its files are missing.
/// what() says which file or directory and what to check.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The plugins' directory `security` resolves to.
std::filesystem::path security_plugins_dir(const Security& security);

/// The participant QoS that enables DDS Security with these settings: the six documents as
/// file: URIs and the three plugins by full path. Throws SecurityError naming the first missing
/// or unreadable file (documents and plugins). Not enabled: an empty QoS.
dds::Qos security_qos(const Security& security);

/// A participant on `domain`, secured when `security` is enabled. Throws SecurityError when DDS
/// Security refuses it (its files are checked first), dds::Error for other DDS failures.
dds::Participant make_participant(std::uint32_t domain, const Security& security);

}  // namespace rstar::wire
