#!/usr/bin/env bash
# Makes the DDS Security PKI of an LDRN network with the openssl command (docs/security.md).
#
#   make-pki.sh OUT_DIR [--stations ID,ID,...] [--rovers ID,...] [--days N] [--revoke NODE]... [--bench]
#
# Writes into OUT_DIR (created; existing CA keys are reused, so stations can be added later by
# running it again with a longer --stations list):
#   identity_ca.{pem,key}       the identity CA (signs every node certificate)
#   permissions_ca.{pem,key}    the permissions CA (signs governance and permissions documents)
#   <node>.{pem,key}            a certificate + key per node: server, station_<ID>, rover_<ID>
#   governance.p7s              the governance document (governance.xml), S/MIME-signed
#   permissions_<node>.p7s      one permissions document per node (permissions_<node>.xml), signed
#   crl.pem                     the identity CA's certificate revocation list (ca_index.txt, ca.cnf:
#                               its openssl ca database; empty until a --revoke)
# Keys are P-256 (prime256v1), unencrypted (file mode 600). Certificates are valid --days days
# (default 3650). Subjects: "CN=<node>,O=LDRN" (RFC 2253 order, as the permissions grants name them).
#
# Rules (Cyclone 0.10 access control matches topic names and partitions; a station writes its own
# topics in the partition "station/<ID>", the server each station's assistance observations in
# "assist/<ID>", every other topic is in the default partition; proto/dds.hpp "partitions"):
#   server        publishes ldrn_v1_assist_*, ldrn_v2_assist_*, ldrn_v1_station_assignment,
#                 ldrn_v1_heartbeat, and ldrn_v2_assist_observation in "assist/*"; subscribes every
#                 ldrn_v1_* and ldrn_v2_* topic, in the default partition and in "station/*".
#   station_<ID>  publishes ldrn_v2_observation (ldrn_v1_observation: older stations),
#                 ldrn_v1_ephemeris, ldrn_v1_bits (observations, ephemerides, symbols),
#                 ldrn_v1_station_info in partition "station/<ID>" only, ldrn_v1_heartbeat in the
#                 default partition; subscribes ldrn_v1_heartbeat only.
#   rover_<ID>    publishes ldrn_v1_solution, ldrn_v1_station_request, ldrn_v1_heartbeat;
#                 subscribes ldrn_v1_assist_*, ldrn_v2_assist_*, ldrn_v1_station_assignment,
#                 ldrn_v1_heartbeat, and ldrn_v2_assist_observation in "assist/*" (any station's).
# (ldrn_v2: the observation topics with the receiver's tracking flags, proto/idl/ldrn_v2.idl;
# the v1 observation topics stay granted during the change.)
# A station publishes under its own id only: Cyclone refuses a writer in another station's
# partition (the grant names only its own), and the server rejects a station sample whose id is
# not that of its writer's partition (ldrn_server, reject reason wrong_partition).
#
# --bench: also the node "bench" for tests/dds/bench (ldrn_bench_latency --pki): it publishes the
# station topics in every station's partition ("station/*") and reads assistance, because Cyclone
# 0.10's access control plugin holds one permissions document per process (its first
# participant's: ACCESS_CONTROL_USE_ONE_PERMISSION) and the benchmark runs all its station
# participants in one process. A grant that can write as any station: never deploy it.
#
# Revocation: --revoke NODE (e.g. station_base2) marks NODE's certificate revoked in the identity
# CA's database (ca_index.txt) and every run writes crl.pem, the CRL signed by the identity CA,
# valid --days days (Cyclone: Security/Authentication/CRL, deploy/security/secure.xml). A node
# refuses the handshake of a peer whose certificate the CRL lists; copy crl.pem to every node.
# The revoked node's grant is no longer signed (permissions_NODE.* removed). To give the node a
# new certificate: delete NODE.pem and NODE.key and run again with NODE in the lists.
set -euo pipefail
usage() { sed -n '2,4p' "$0" >&2; exit 2; }
[[ $# -ge 1 ]] || usage
OUT="$1"; shift
STATIONS="base1,base2"; ROVERS="rover"; DAYS=3650; REVOKE=(); BENCH=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --stations) STATIONS="$2"; shift 2;;
    --rovers) ROVERS="$2"; shift 2;;
    --days) DAYS="$2"; shift 2;;
    --revoke) REVOKE+=("$2"); shift 2;;
    --bench) BENCH=1; shift;;
    *) echo "make-pki.sh: unknown option $1" >&2; usage;;
  esac
done
for id in ${STATIONS//,/ } ${ROVERS//,/ }; do
  [[ "$id" =~ ^[A-Za-z0-9_.-]+$ ]] || { echo "make-pki.sh: id '$id': only letters, digits, _ . -" >&2; exit 2; }
done
for n in "${REVOKE[@]}"; do
  [[ "$n" =~ ^(server|station_[A-Za-z0-9_.-]+|rover_[A-Za-z0-9_.-]+)$ ]] \
    || { echo "make-pki.sh: --revoke '$n': a node name (server, station_<ID>, rover_<ID>)" >&2; exit 2; }
done
command -v openssl >/dev/null || { echo "make-pki.sh: openssl not found (Debian package openssl)" >&2; exit 2; }
mkdir -p "$OUT"; cd "$OUT"
umask 077

# Validity window of the permissions grants (ISO 8601, UTC).
NOT_BEFORE="$(date -u +%Y-%m-%dT%H:%M:%S)"
NOT_AFTER="$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)"

make_ca() {  # make_ca NAME CN
  [[ -s "$1.key" && -s "$1.pem" ]] && return 0
  openssl ecparam -name prime256v1 -genkey -noout -out "$1.key" 2>/dev/null
  openssl req -x509 -new -key "$1.key" -sha256 -days "$DAYS" -subj "/O=LDRN/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" -out "$1.pem"
}
make_node() {  # make_node NAME: key + certificate signed by the identity CA
  [[ -s "$1.key" && -s "$1.pem" ]] && return 0
  openssl ecparam -name prime256v1 -genkey -noout -out "$1.key" 2>/dev/null
  openssl req -new -key "$1.key" -sha256 -subj "/O=LDRN/CN=$1" -out "$1.csr"
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' > "$1.ext"
  openssl x509 -req -in "$1.csr" -CA identity_ca.pem -CAkey identity_ca.key -CAcreateserial -sha256 \
    -days "$DAYS" -extfile "$1.ext" -out "$1.pem" 2>/dev/null
  rm -f "$1.csr" "$1.ext"
}
sign() {  # sign FILE.xml -> FILE.p7s (S/MIME, clear text, by the permissions CA)
  openssl smime -sign -text -in "$1.xml" -signer permissions_ca.pem -inkey permissions_ca.key -out "$1.p7s"
}

make_ca identity_ca "LDRN identity CA"
make_ca permissions_ca "LDRN permissions CA"

cat > governance.xml <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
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
XML
sign governance

topics_xml() { local t; for t in "$@"; do printf '            <topic>%s</topic>\n' "$t"; done; }
# criteria "TOPICS" ["PARTITIONS"]: a <topics> list and, if given, a <partitions> list (the word
# @default stands for the default partition ""); no partitions = the default partition only.
criteria() {
  local p
  # shellcheck disable=SC2086
  printf '          <topics>\n%s\n          </topics>\n' "$(topics_xml $1)"
  if [[ -n "${2:-}" ]]; then
    printf '          <partitions>\n'
    for p in $2; do
      [[ "$p" == @default ]] && p=""
      printf '            <partition>%s</partition>\n' "$p"
    done
    printf '          </partitions>\n'
  fi
}
permissions() {  # permissions NODE PUBLISH_CRITERIA... -- SUBSCRIBE_CRITERIA... (each from criteria)
  local node="$1" pub="" sub="" side=pub c; shift
  for c in "$@"; do
    if [[ "$c" == -- ]]; then side=sub; continue; fi
    if [[ $side == pub ]]; then pub+="        <publish>"$'\n'"$c"$'\n'"        </publish>"$'\n'
    else sub+="        <subscribe>"$'\n'"$c"$'\n'"        </subscribe>"$'\n'; fi
  done
  cat > "permissions_$node.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${node}_grant">
      <subject_name>CN=$node,O=LDRN</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
${pub}${sub}      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "permissions_$node"
}

revoked() {  # revoked NODE: true when NODE was revoked (this run or before)
  local n
  for n in "${REVOKE[@]}"; do [[ "$n" == "$1" ]] && return 0; done
  [[ -s ca_index.txt ]] && grep -q "^R.*/CN=$1\$" ca_index.txt
}

# The identity CA's revocation database (openssl ca) and its CRL.
cat > ca.cnf <<CNF
[ ca ]
default_ca = identity_ca
[ identity_ca ]
database = ca_index.txt
crlnumber = ca_crlnumber
default_md = sha256
default_crl_days = $DAYS
unique_subject = no
CNF
[[ -e ca_index.txt ]] || : > ca_index.txt
[[ -s ca_crlnumber ]] || echo 1000 > ca_crlnumber
for n in "${REVOKE[@]}"; do
  [[ -s "$n.pem" ]] || { echo "make-pki.sh: --revoke $n: no certificate $n.pem" >&2; exit 2; }
  revoked_before=0
  serial="$(openssl x509 -in "$n.pem" -noout -serial | cut -d= -f2)"
  grep -q "^R[[:space:]].*[[:space:]]$serial[[:space:]]" ca_index.txt && revoked_before=1
  [[ $revoked_before == 1 ]] || openssl ca -config ca.cnf -keyfile identity_ca.key -cert identity_ca.pem -revoke "$n.pem" 2>/dev/null
  rm -f "permissions_$n.xml" "permissions_$n.p7s"
done
openssl ca -config ca.cnf -keyfile identity_ca.key -cert identity_ca.pem -gencrl -out crl.pem 2>/dev/null
rm -f ca_index.txt.old ca_index.txt.attr.old ca_crlnumber.old

STATION_TOPICS="ldrn_v2_observation ldrn_v1_observation ldrn_v1_ephemeris ldrn_v1_bits ldrn_v1_station_info"
ASSIST_READ="$(criteria "ldrn_v1_assist_* ldrn_v2_assist_* ldrn_v1_station_assignment ldrn_v1_heartbeat")"
ASSIST_STATIONS="$(criteria ldrn_v2_assist_observation "assist/*")"  # per-station assistance partitions
make_node server
revoked server || permissions server \
  "$(criteria "ldrn_v1_assist_* ldrn_v2_assist_* ldrn_v1_station_assignment ldrn_v1_heartbeat")" "$ASSIST_STATIONS" -- \
  "$(criteria "ldrn_v1_* ldrn_v2_*" "@default station/*")"
for id in ${STATIONS//,/ }; do
  make_node "station_$id"
  revoked "station_$id" && continue
  permissions "station_$id" "$(criteria "$STATION_TOPICS" "station/$id")" "$(criteria ldrn_v1_heartbeat)" -- \
    "$(criteria ldrn_v1_heartbeat)"
done
for id in ${ROVERS//,/ }; do
  make_node "rover_$id"
  revoked "rover_$id" && continue
  permissions "rover_$id" "$(criteria "ldrn_v1_solution ldrn_v1_station_request ldrn_v1_heartbeat")" -- \
    "$ASSIST_READ" "$ASSIST_STATIONS"
done
if [[ $BENCH == 1 ]]; then
  make_node bench
  revoked bench || permissions bench "$(criteria "$STATION_TOPICS" "station/*")" "$(criteria ldrn_v1_heartbeat)" -- \
    "$ASSIST_READ" "$ASSIST_STATIONS"
fi
rm -f identity_ca.srl
chmod 644 ./*.pem ./*.p7s ./*.xml
echo "make-pki.sh: PKI in $(pwd): server, stations ${STATIONS}, rovers ${ROVERS}$([[ $BENCH == 1 ]] && echo ", bench")${REVOKE[*]:+; revoked ${REVOKE[*]}}"
