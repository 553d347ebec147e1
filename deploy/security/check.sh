#!/usr/bin/env bash
# DDS Security end to end (issue 9, Show 3; ctest dds_security_test runs it): a PKI from deploy/security/make-pki.sh in a temp dir, a
# secured server + station base1 + rover (deploy/network/network.sh start --secure, the bundled
# RINEX at 8x, ~25 s), and beside them five rogue stations replaying the same data:
#   base2  run with base1's valid certificate and grant (a station publishing as another one):
#          its writers are in partition station/base2, which base1's grant does not allow,
#   base3  run without any certificate (plain loopback configuration),
#   base4  run with a complete PKI of its own (another identity and permissions CA, a station grant),
#   base5  run with the rover's valid certificate (no publish permission on station topics),
#   base6  a station of the network whose certificate was revoked (make-pki.sh --revoke
#          station_base6) after it copied its files: it runs with that stale copy (its certificate,
#          its signed grant, the CRL of before), the network's nodes with the new CRL.
# Checks: (a) the rover received assistance (RTK fixes from base1; the server archived base1);
# (b) nothing of base2..base6 reached the archive; base2 and base5 were refused by access control,
# base6 by the server's handshake ("certificate revoked" in its log).
# With security off the rogues are archived: the test fails then (checked by hand once).
# (That a station writing in its own partition cannot put another station's id in its samples is
# checked by the server; tests/dds/impersonation_test.cpp, secured and plain.)
#   check.sh [--out DIR] [--bin DIR]
# --out: keep PKIs, logs and the archive in DIR (default: a temp dir, removed); --bin: the programs
# (default $LDRN_BIN or <repo>/build/bin). Exit status 0 when every check holds. Last line:
#   security: unauthenticated_refused=yes|no rogue_ca_refused=yes|no rover_publish_refused=yes|no impersonation_refused=yes|no revoked_refused=yes|no
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="${LDRN_BIN:-$REPO/build/bin}"; OUT=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2;;
    --bin) BIN="$2"; shift 2;;
    *) echo "check.sh: unknown option $1" >&2; exit 2;;
  esac
done
BIN="$(cd "$BIN" && pwd)"
if [[ -n "$OUT" ]]; then rm -rf "$OUT/net" "$OUT/pki" "$OUT/rogue_pki" "$OUT/stale_pki"; mkdir -p "$OUT"; TMP="$(cd "$OUT" && pwd)"; KEEP=1
else TMP="$(mktemp -d /tmp/ldrn-security-check.XXXXXX)"; fi
RUN="$TMP/net"; PKI="$TMP/pki"
FAILED=0
fail() { echo "check.sh: FAIL: $*" >&2; FAILED=1; }
abort() {
  echo "check.sh: $*" >&2
  echo "security: unauthenticated_refused=no rogue_ca_refused=no rover_publish_refused=no impersonation_refused=no revoked_refused=no"
  exit 1
}

# A DDS domain of our own: the lease of proto/tests/domain_lease.hpp (flock on /tmp/ldrn-dds-domain-N.lock,
# 50..99); descriptor 9 is inherited by every program started here.
DOMAIN=""
for d in $(seq 50 99); do
  lock="/tmp/ldrn-dds-domain-$d.lock"
  [[ -e "$lock" ]] || : > "$lock" 2>/dev/null || continue
  exec 9<"$lock"
  if flock -n 9; then DOMAIN=$d; break; fi
  exec 9<&-
done
[[ -n "$DOMAIN" ]] || abort "every DDS test domain 50..99 is in use"

ROGUES=()
cleanup() {
  local p
  for p in "${ROGUES[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  LDRN_BIN="$BIN" "$REPO/deploy/network/network.sh" stop -r "$RUN" >/dev/null 2>&1 || true
  for p in "${ROGUES[@]}"; do
    for _ in $(seq 30); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  [[ "${KEEP:-0}" == 1 ]] || rm -rf "$TMP"
}
trap cleanup EXIT

"$REPO/deploy/security/make-pki.sh" "$PKI" --stations base1,base6 --rovers rover > "$TMP/pki.log"
cp -a "$PKI" "$TMP/stale_pki"  # base6's files as they were before its revocation
"$REPO/deploy/security/make-pki.sh" "$PKI" --stations base1,base6 --rovers rover --revoke station_base6 >> "$TMP/pki.log"
"$REPO/deploy/security/make-pki.sh" "$TMP/rogue_pki" --stations base4 --rovers rover >> "$TMP/pki.log"
mkdir -p "$RUN"
LDRN_BIN="$BIN" "$REPO/deploy/network/network.sh" start --secure --pki "$PKI" -n 1 -s 8 -d "$DOMAIN" -r "$RUN" > "$TMP/start.log" \
  || abort "network.sh start --secure failed: $(tail -n 3 "$TMP/start.log")"

LOOP="file://$REPO/deploy/dds/loopback.xml"
D="$REPO/tests/data/matrtklib_static"
for id in base2 base3 base4 base5 base6; do
  sed "s/^id = \"base1\"/id = \"$id\"/" "$RUN/base1.toml" > "$TMP/$id.toml"
done
rogue() {  # rogue ID PKI NODE: station ID replaying the bundled RINEX secured as NODE of PKI ("" = plain)
  local id="$1" pki="$2" node="$3"
  if [[ -n "$pki" ]]; then
    LDRN_PKI="$pki" LDRN_NODE="$node" CYCLONEDDS_URI="$LOOP,file://$REPO/deploy/security/secure.xml" \
      "$BIN/ldrn_station" --config "$TMP/$id.toml" --rinex "$D/base.obs" --nav "$D/base.nav" --speed 8 > "$TMP/$id.log" 2>&1 &
  else
    CYCLONEDDS_URI="$LOOP" "$BIN/ldrn_station" --config "$TMP/$id.toml" --rinex "$D/base.obs" --nav "$D/base.nav" --speed 8 \
      > "$TMP/$id.log" 2>&1 &
  fi
  ROGUES+=($!)
}
rogue base2 "$PKI" station_base1           # base1's certificate, publishing as base2
rogue base3 "" ""                          # no certificate at all
rogue base4 "$TMP/rogue_pki" station_base4  # certified, with a station grant, but by another CA
rogue base5 "$PKI" rover_rover             # a valid certificate of the same CA without a station grant
rogue base6 "$TMP/stale_pki" station_base6  # revoked, with its files of before the revocation

rover_pid="$(cat "$RUN/rover.pid")"
for _ in $(seq 600); do kill -0 "$rover_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$rover_pid" 2>/dev/null && abort "rover still running after 60 s"
rm -f "$RUN/rover.pid"
LDRN_BIN="$BIN" "$REPO/deploy/network/network.sh" stop -r "$RUN" > /dev/null

summary="$(tail -n 1 "$RUN/rover.log")"
echo "rover: $summary"
fixed="$(sed -nE 's/.* ([0-9]+) epochs: ([0-9]+) fixed.*/\2/p' <<< "$summary")"
[[ -n "$fixed" && "$fixed" -ge 100 ]] || fail "(a) the rover fixed ${fixed:-?} epochs (expected >= 100 of 180 with assistance)"

counts="$(python3 - "$RUN/archive.sqlite" <<'PY'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
n = dict(c.execute("select station, count(*) from epochs group by station").fetchall())
print(" ".join(f"{s}={n.get(s, 0)}" for s in ("base1", "base2", "base3", "base4", "base5", "base6")))
PY
)" || abort "cannot read $RUN/archive.sqlite"
echo "archived epochs: $counts"
[[ "$counts" =~ base1=([0-9]+) ]] && (( BASH_REMATCH[1] >= 100 )) || fail "(a) base1 archived: $counts"
unauth=yes; rogue=yes; rover=yes; imp=yes; revoked=yes
[[ "$counts" == *"base2=0"* ]] || { imp=no; fail "(b) samples of base2 (base1's certificate) were archived: $counts"; }
[[ "$counts" == *"base3=0"* ]] || { unauth=no; fail "(b) samples of base3 (no certificate) were archived: $counts"; }
[[ "$counts" == *"base4=0"* ]] || { rogue=no; fail "(b) samples of base4 (another CA) were archived: $counts"; }
[[ "$counts" == *"base5=0"* ]] || { rover=no; fail "(b) samples of base5 (rover certificate) were archived: $counts"; }
[[ "$counts" == *"base6=0"* ]] || { revoked=no; fail "(b) samples of base6 (revoked certificate) were archived: $counts"; }
# base2 and base5 must have been refused (not merely slow): their writer or topic creation fails
# under access control.
REFUSAL="Not Allowed By Security|denied|not permitted"
grep -qiE "$REFUSAL" "$TMP/base2.log" || { imp=no; fail "(b) base2 log shows no refusal: $(tail -n 3 "$TMP/base2.log")"; }
grep -qiE "$REFUSAL" "$TMP/base5.log" || { rover=no; fail "(b) base5 log shows no refusal: $(tail -n 3 "$TMP/base5.log")"; }
# base6 must have been refused for its revoked certificate (the server's handshake log).
grep -q "certificate revoked; subject: /O=LDRN/CN=station_base6" "$RUN/server.log" \
  || { revoked=no; fail "(b) the server's log shows no handshake refused for base6's revoked certificate"; }
echo "base2 (base1's certificate as base2): $(grep -iE "$REFUSAL" "$TMP/base2.log" | head -n 2 | tr '\n' ' ')"
echo "base3 (no certificate): $(tail -n 1 "$TMP/base3.log")"
echo "base4 (another CA): $(tail -n 1 "$TMP/base4.log")"
echo "base5 (rover certificate): $(grep -iE "$REFUSAL" "$TMP/base5.log" | head -n 2 | tr '\n' ' ')"
echo "base6 (revoked certificate): $(tail -n 1 "$TMP/base6.log"); server: $(grep -m 1 -o "certificate revoked; subject: [^(]*" "$RUN/server.log")"
[[ $FAILED == 0 ]] && echo "check.sh: PASS (domain $DOMAIN)"
echo "security: unauthenticated_refused=$unauth rogue_ca_refused=$rogue rover_publish_refused=$rover impersonation_refused=$imp revoked_refused=$revoked"
exit "$FAILED"
