#!/usr/bin/env bash
# make-dev-pki.sh OUTDIR: a development PKI for rstar's secure mode (DDS Security), made with
# openssl only. NOT for production: the CA keys sit unencrypted beside the documents they sign.
#
# OUTDIR/
#   ca/          identity_ca.{pem,key}, permissions_ca.{pem,key}, governance.xml and the
#                unsigned permissions XML of every identity (to read, edit and re-sign)
#   server/      what `rstar-server --security OUTDIR/server` reads:
#   client/        identity_ca.pem     the CA that signed every identity certificate
#   reader/        cert.pem, key.pem   this participant's identity certificate and private key
#                  permissions_ca.pem  the CA that signed governance and permissions
#                  governance.p7s      the domain's governance, signed (S/MIME, as Cyclone wants)
#                  permissions.p7s     this identity's permissions, signed
#
#   server: subscribes to requests, maps and cancels; publishes replies and status.
#   client: publishes requests, maps and cancels; subscribes to replies and status.
#   reader: subscribes to replies and status only; may publish nothing (the tests' client without
#           permission to send requests: rstar-client refuses to start with it).
#
# Two CAs (identity and permissions), P-256 keys, validity 2020..2120 for the certificates and the
# documents, serial numbers 1..5 in a fixed order. Running it twice gives two PKIs that
# do not trust each other (fresh keys). OUTDIR must not exist or be empty.
set -euo pipefail

if [ $# -ne 1 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
  echo "usage: $0 OUTDIR   (makes OUTDIR/{ca,server,client,reader})" >&2
  exit 2
fi
out=$1
if [ -e "$out" ] && [ -n "$(ls -A "$out")" ]; then
  echo "$0: $out exists and is not empty" >&2
  exit 2
fi
command -v openssl >/dev/null || { echo "$0: openssl is not installed" >&2; exit 2; }

mkdir -p "$out/ca"
out=$(cd "$out" && pwd)
ca=$out/ca
org="O=rstar development PKI"
# Certificates and documents are valid 2020..2120, so hosts whose clocks disagree still agree.
not_before=2020-01-01T00:00:00
not_after=2120-01-01T00:00:00

umask 077
quiet() { "$@" >/dev/null 2>&1 || { echo "$0: failed: $*" >&2; "$@"; exit 1; }; }

new_key() { quiet openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1"; }

# `openssl ca` (unlike `x509 -req` in OpenSSL 3.0) sets a start date in the past. Its database
# lives in ca/db; serial numbers count from 1 in the order below.
mkdir -p "$ca/db/new"
: >"$ca/db/index.txt"
echo 01 >"$ca/db/serial"
cat >"$ca/db/openssl.cnf" <<EOF
[ ca ]
default_ca = dev
[ dev ]
database = $ca/db/index.txt
new_certs_dir = $ca/db/new
serial = $ca/db/serial
default_md = sha256
policy = any_name
preserve = yes
unique_subject = no
copy_extensions = none
[ any_name ]
organizationName = optional
commonName = supplied
[ ca_cert ]
basicConstraints = critical,CA:TRUE
keyUsage = critical,keyCertSign,cRLSign,digitalSignature
[ identity_cert ]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature
EOF
issue() {  # issue CSR OUT EXTENSIONS [ca args...]: a certificate valid 2020..2120
  local csr=$1 cert=$2 ext=$3
  shift 3
  quiet openssl ca -batch -notext -config "$ca/db/openssl.cnf" -in "$csr" -out "$cert" \
    -startdate 20200101000000Z -enddate 21200101000000Z -extensions "$ext" "$@"
  rm -f "$csr"
}

# A self-signed CA: new_ca NAME "CN=..."
new_ca() {
  new_key "$ca/$1.key"
  quiet openssl req -new -key "$ca/$1.key" -out "$ca/$1.csr" -subj "/$org/CN=$2"
  issue "$ca/$1.csr" "$ca/$1.pem" ca_cert -selfsign -keyfile "$ca/$1.key"
}

new_ca identity_ca "rstar dev identity CA"
new_ca permissions_ca "rstar dev permissions CA"

sign() {  # sign IN.xml OUT.p7s: S/MIME with the permissions CA, in text mode as Cyclone expects
  quiet openssl smime -sign -in "$1" -text -out "$2" \
    -signer "$ca/permissions_ca.pem" -inkey "$ca/permissions_ca.key"
}

# Every rstar topic (idl/src/endpoints.cpp) is protected: join, read and write access control,
# discovery and liveliness protected, payload and submessages encrypted, and every RTPS message
# signed (so nobody can inject into the builtin topics either).
cat >"$ca/governance.xml" <<'EOF'
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>230</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>rstar/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$ca/governance.xml" "$ca/governance.p7s"

topics_xml() {  # topics_xml TOPIC...: the <topics> element of a rule
  echo "          <topics>"
  for t in "$@"; do echo "            <topic>$t</topic>"; done
  echo "          </topics>"
  echo "          <partitions><partition>*</partition></partitions>"
}

# identity NAME "PUBLISH TOPICS" "SUBSCRIBE TOPICS"
identity() {
  local name=$1 publish=$2 subscribe=$3 dir=$out/$1
  mkdir -p "$dir"
  new_key "$dir/key.pem"
  quiet openssl req -new -key "$dir/key.pem" -out "$ca/$name.csr" -subj "/$org/CN=rstar $name"
  issue "$ca/$name.csr" "$dir/cert.pem" identity_cert \
    -cert "$ca/identity_ca.pem" -keyfile "$ca/identity_ca.key"
  local subject
  subject=$(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  {
    cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="rstar_$name">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>230</max></id_range>
        </domains>
EOF
    if [ -n "$publish" ]; then
      echo "        <publish>"
      # shellcheck disable=SC2086
      topics_xml $publish
      echo "        </publish>"
    fi
    if [ -n "$subscribe" ]; then
      echo "        <subscribe>"
      # shellcheck disable=SC2086
      topics_xml $subscribe
      echo "        </subscribe>"
    fi
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$ca/permissions-$name.xml"
  sign "$ca/permissions-$name.xml" "$dir/permissions.p7s"
  cp "$ca/identity_ca.pem" "$dir/identity_ca.pem"
  cp "$ca/permissions_ca.pem" "$dir/permissions_ca.pem"
  cp "$ca/governance.p7s" "$dir/governance.p7s"
  chmod 0644 "$dir"/*.pem "$dir"/*.p7s
  chmod 0600 "$dir/key.pem"
  chmod 0755 "$dir"
}

identity server "rstar/plan_reply rstar/server_status" \
  "rstar/plan_request rstar/map rstar/cancel"
identity client "rstar/plan_request rstar/map rstar/cancel" \
  "rstar/plan_reply rstar/server_status"
identity reader "" "rstar/plan_reply rstar/server_status"

chmod 0755 "$out" "$ca"
chmod 0644 "$ca"/*.pem "$ca"/*.xml "$ca"/*.p7s
echo "make-dev-pki: wrote $out/{server,client,reader} (CA keys in $out/ca)"
