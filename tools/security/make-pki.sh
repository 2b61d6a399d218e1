#!/usr/bin/env bash
# Makes everything the DDS Security profile needs, with openssl, into OUT_DIR:
#
#   identity CA, permissions CA           (ca/identity_ca.pem, ca/permissions_ca.pem)
#   identities signed by the identity CA  (<name>_cert.pem, private/<name>_key.pem)
#   governance.p7s                        (signed by the permissions CA)
#   permissions_<name>.p7s                (one per identity, signed by the permissions CA)
#   cyclonedds-<name>.xml                 (a complete Cyclone config: loopback + <Security>)
#   an intruder from another deployment   (rogue CA; its own governance and permissions, all
#                                          signed by the rogue CA: locally valid, foreign here)
#
#   tools/security/make-pki.sh OUT_DIR [--days N] [--clients "a b"] [--peers "ADDR..."]
#                              [--interface IF] [--plugin-dir DIR]
#
# Identities and what their permissions allow (topics: idl/tlqr.idl, docs/protocol.md):
#   server          publish tlqr/plan (default partition and tlqr/client/*), tlqr/replan_event,
#                   tlqr/server_status; subscribe tlqr/plan_request, tlqr/tracking,
#                   tlqr/plan (default and tlqr/client/*: the monitor and the plan store),
#                   tlqr/server_status (the other servers: scale-out)
#   client-<x>      publish tlqr/plan_request, tlqr/tracking; subscribe tlqr/plan only in the
#                   default partition and tlqr/client/<x>, tlqr/client/<x>/* (its own plans,
#                   under client id <x> or <x>/...: run the server with --client-partitions),
#                   tlqr/replan_event, tlqr/server_status
#   readonly        subscribe tlqr/plan (every partition), tlqr/replan_event (no request)
#   intruder        anything in its own (rogue) deployment
# Only the server may write plans. Everything else is denied (<default>DENY</default>).
#
# Private keys stay in OUT_DIR/private (mode 700); never commit them: make them at test time.
# The generated XML names the plugins by absolute path: Debian's libddsc keeps them in
# /usr/lib/<triplet>/libddsc0debian/, which is not on the loader's path.
set -euo pipefail

usage() { sed -n '2,27p' "$0"; }
[ $# -ge 1 ] || { usage >&2; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
out=$1; shift
days=30
clients="a b"
peers="127.0.0.1"
interface="lo"
plugin_dir="${TLQR_DDS_SECURITY_PLUGIN_DIR:-}"
while [ $# -gt 0 ]; do
  case "$1" in
    --days) days=$2; shift 2 ;;
    --clients) clients=$2; shift 2 ;;
    --peers) peers=$2; shift 2 ;;
    --interface) interface=$2; shift 2 ;;
    --plugin-dir) plugin_dir=$2; shift 2 ;;
    *) echo "make-pki: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
command -v openssl >/dev/null || { echo "make-pki: openssl is missing (apt-get install openssl, or tools/install-deps.sh --with-tests)" >&2; exit 1; }

if [ -z "$plugin_dir" ]; then
  for d in /usr/lib/*/libddsc0debian /usr/lib/*-linux-gnu /usr/local/lib /usr/lib; do
    if [ -e "$d/libdds_security_auth.so" ]; then plugin_dir=$d; break; fi
  done
fi
for p in auth ac crypto; do
  [ -e "$plugin_dir/libdds_security_$p.so" ] || {
    echo "make-pki: libdds_security_$p.so not found (give --plugin-dir; Debian: cyclonedds-dev)" >&2
    exit 1
  }
done

mkdir -p "$out/ca" "$out/private"
chmod 700 "$out/private"
out=$(cd "$out" && pwd)
ssl() { openssl "$@" 2>>"$out/openssl.log"; }

# CA: self-signed EC P-256 certificate with CA:TRUE.
make_ca() {
  local name=$1 cn=$2
  ssl ecparam -name prime256v1 -genkey -noout -out "$out/private/${name}_key.pem"
  ssl req -x509 -new -key "$out/private/${name}_key.pem" -sha256 -days "$days" \
    -subj "/CN=$cn/O=tlqr" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" -out "$out/ca/${name}.pem"
}

# Identity NAME signed by CA (an identity CA name made by make_ca).
make_identity() {
  local name=$1 ca=$2
  ssl ecparam -name prime256v1 -genkey -noout -out "$out/private/${name}_key.pem"
  ssl req -new -key "$out/private/${name}_key.pem" -subj "/CN=tlqr-$name/O=tlqr" \
    -out "$out/private/${name}.csr"
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' \
    >"$out/private/${name}.ext"
  ssl x509 -req -in "$out/private/${name}.csr" -CA "$out/ca/${ca}.pem" \
    -CAkey "$out/private/${ca}_key.pem" -CAcreateserial -CAserial "$out/private/${ca}.srl" \
    -days "$days" -sha256 -extfile "$out/private/${name}.ext" -out "$out/${name}_cert.pem"
  rm -f "$out/private/${name}.csr" "$out/private/${name}.ext"
}

# S/MIME signature (what Cyclone's access-control plugin verifies).
sign() {
  local in=$1 outp=$2 ca=$3
  ssl smime -sign -in "$in" -text -out "$outp" -signer "$out/ca/${ca}.pem" \
    -inkey "$out/private/${ca}_key.pem"
}

domains='<domains><id_range><min>0</min><max>230</max></id_range></domains>'

governance() {
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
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
}

topics() {
  local t
  echo "<topics>"
  for t in "$@"; do echo "  <topic>$t</topic>"; done
  echo "</topics>"
}

# rule publish|subscribe "TOPICS" ["PARTITIONS"]: one criterion; PARTITIONS are names or
# patterns, "-" for the default partition "" (no PARTITIONS: the default partition only).
rule() {
  local kind=$1 p
  [ -n "$2" ] || return 0
  echo "<$kind>"
  # shellcheck disable=SC2086
  topics $2
  if [ -n "${3:-}" ]; then
    echo "<partitions>"
    for p in $3; do
      if [ "$p" = - ]; then echo "  <partition></partition>"; else echo "  <partition>$p</partition>"; fi
    done
    echo "</partitions>"
  fi
  echo "</$kind>"
}

# permissions NAME RULES (the criteria of its one allow rule, from rule())
permissions() {
  local name=$1 rules=$2 from to
  from=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
  to=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="tlqr_$name">
      <subject_name>CN=tlqr-$name,O=tlqr</subject_name>
      <validity><not_before>$from</not_before><not_after>$to</not_after></validity>
      <allow_rule>
        $domains
$rules
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

# cyclone_config NAME IDENTITY_CA PERMISSIONS_CA GOVERNANCE
cyclone_config() {
  local name=$1 id_ca=$2 perm_ca=$3 gov=$4 peer
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8" ?>
<!-- tlqr DDS Security profile for identity '$name' (tools/security/make-pki.sh) -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="$interface"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers>
EOF
    for peer in $peers; do echo "        <Peer Address=\"$peer\"/>"; done
    cat <<EOF
      </Peers>
    </Discovery>
    <Security>
      <Authentication>
        <Library path="$plugin_dir/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:$out/ca/$id_ca.pem</IdentityCA>
        <IdentityCertificate>file:$out/${name}_cert.pem</IdentityCertificate>
        <PrivateKey>file:$out/private/${name}_key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="$plugin_dir/libdds_security_ac.so" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:$out/ca/$perm_ca.pem</PermissionsCA>
        <Governance>file:$out/$gov</Governance>
        <Permissions>file:$out/permissions_${name}.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="$plugin_dir/libdds_security_crypto.so" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
EOF
  } >"$out/cyclonedds-$name.xml"
}

: >"$out/openssl.log"
make_ca identity_ca "tlqr identity CA"
make_ca permissions_ca "tlqr permissions CA"
make_ca rogue_ca "not tlqr CA"

governance >"$out/governance.xml"
sign "$out/governance.xml" "$out/governance.p7s" permissions_ca
cp "$out/governance.xml" "$out/rogue_governance.xml"
sign "$out/rogue_governance.xml" "$out/rogue_governance.p7s" rogue_ca

# Plans travel in per-client partitions when the server runs with --client-partitions
# (docs/protocol.md, Client partitions): the plans of client id "<x>" (or "<x>/<anything>")
# in partition tlqr/client/<x>..., which only identity client-<x> may read. "-" is the
# default partition (servers without client partitions; refusals of over-long client ids).
server_rules="$(rule publish "tlqr/plan" "- tlqr/client/*")
$(rule publish "tlqr/replan_event tlqr/server_status")
$(rule subscribe "tlqr/plan" "- tlqr/client/*")
$(rule subscribe "tlqr/plan_request tlqr/tracking tlqr/server_status")"
client_rules() {  # client_rules X
  rule publish "tlqr/plan_request tlqr/tracking"
  rule subscribe "tlqr/plan" "- tlqr/client/$1 tlqr/client/$1/*"
  rule subscribe "tlqr/replan_event tlqr/server_status"
}
readonly_rules="$(rule subscribe "tlqr/plan" "- tlqr/client/*")
$(rule subscribe "tlqr/replan_event")"
intruder_rules="$(rule publish "tlqr/plan_request tlqr/tracking tlqr/plan" "- tlqr/client/*")
$(rule subscribe "tlqr/plan" "- tlqr/client/*")
$(rule subscribe "tlqr/replan_event tlqr/server_status")"

emit() {  # emit NAME ID_CA PERM_CA GOVERNANCE "RULES"
  make_identity "$1" "$2"
  permissions "$1" "$5" >"$out/permissions_$1.xml"
  sign "$out/permissions_$1.xml" "$out/permissions_$1.p7s" "$3"
  cyclone_config "$1" "$2" "$3" "$4"
}

emit server identity_ca permissions_ca governance.p7s "$server_rules"
for c in $clients; do
  emit "client-$c" identity_ca permissions_ca governance.p7s "$(client_rules "$c")"
done
emit readonly identity_ca permissions_ca governance.p7s "$readonly_rules"
emit intruder rogue_ca rogue_ca rogue_governance.p7s "$intruder_rules"

chmod 600 "$out"/private/*
echo "make-pki: $out (identities: server $(for c in $clients; do printf 'client-%s ' "$c"; done)readonly intruder; plugins in $plugin_dir)"
