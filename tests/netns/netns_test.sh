#!/usr/bin/env bash
# Multi-host LDRN network test in Linux network namespaces (label slow).
#
#   netns_test.sh [BIN_DIR]        (BIN_DIR default <repo>/build/bin; run from anywhere)
#
# Topology, all created by this script and removed on exit (trap EXIT):
#   ldrn-hub-PID : bridge br0, one veth per host (hub-side ends srv, st1, st2, rov)
#   ldrn-srv-PID : ldrn0 10.77.0.1/24   ldrn_server (HTTP on its own 127.0.0.1)
#   ldrn-st1-PID : ldrn0 10.77.0.11/24  ldrn_station base1 (replays base.obs)
#   ldrn-st2-PID : ldrn0 10.77.0.12/24  ldrn_station base2 (replays base.obs)
#   ldrn-rov-PID : ldrn0 10.77.0.21/24  ldrn_rover live --station base2 (replays rover.obs)
# Nothing is added to the root namespace. Each process runs with a Cyclone DDS configuration
# pinned to its namespace's ldrn0 (no multicast; unicast peers = the four addresses).
# Steps: both stations archived by the server; cut st1's link (hub-side veth down): base1 goes
# silent at the server while base2 keeps growing; restore the link: base1 resumes without any
# restart; the rover produces fixed solutions; the archive (sqlite3) holds epochs of both.
# Exit 0 pass, 1 failure (message on stderr), 77 skip (not root / no `ip netns`).
set -uo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
BIN="${1:-$REPO/build/bin}"
DATA="$REPO/tests/data/matrtklib_static"
SPEED=3            # replay speed: 180 s of data -> 60 s
TAG="$$"
HUB="ldrn-hub-$TAG"
declare -A NS=([srv]="ldrn-srv-$TAG" [st1]="ldrn-st1-$TAG" [st2]="ldrn-st2-$TAG" [rov]="ldrn-rov-$TAG")
declare -A ADDR=([srv]=10.77.0.1 [st1]=10.77.0.11 [st2]=10.77.0.12 [rov]=10.77.0.21)
HOSTS=(srv st1 st2 rov)
declare -A PID=()
CREATED_NS=()
RUNDIR=""
T0_US=${EPOCHREALTIME/./}

log() { local us=$(( ${EPOCHREALTIME/./} - T0_US )); printf 'netns_test [%3d.%01ds]: %s\n' $((us / 1000000)) $((us / 100000 % 10)) "$*"; }
skip() { echo "netns_test: SKIP: $*"; exit 77; }

cleanup() {
  local rc=$?
  trap - EXIT
  local name pid
  for name in "${!PID[@]}"; do
    pid="${PID[$name]}"
    kill -0 "$pid" 2>/dev/null && kill -TERM "$pid" 2>/dev/null
  done
  for name in "${!PID[@]}"; do
    pid="${PID[$name]}"
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "netns_test: $name ($pid) did not stop: SIGKILL" >&2
      kill -KILL "$pid" 2>/dev/null
    fi
  done
  local ns
  for ns in "${CREATED_NS[@]}"; do ip netns del "$ns" 2>/dev/null; done
  if [[ -n "$RUNDIR" && -d "$RUNDIR" ]]; then
    if [[ $rc -eq 0 ]]; then rm -rf "$RUNDIR"; else echo "netns_test: logs kept in $RUNDIR" >&2; fi
  fi
  exit "$rc"
}

fail() {
  echo "netns_test: FAIL: $*" >&2
  if [[ -n "$RUNDIR" ]]; then
    local f
    for f in "$RUNDIR"/*.log; do
      [[ -e "$f" ]] || continue
      echo "---- tail $(basename "$f")" >&2; tail -n 8 "$f" >&2
    done
  fi
  exit 1
}

# ---- preconditions ---------------------------------------------------------------------------
[[ "$(id -u)" -eq 0 ]] || skip "needs root (network namespaces)"
command -v ip >/dev/null || skip "iproute2 (ip) not installed"
for t in curl python3 sqlite3; do command -v "$t" >/dev/null || skip "$t not installed"; done
for b in ldrn_server ldrn_station ldrn_rover; do [[ -x "$BIN/$b" ]] || fail "$BIN/$b not built"; done
for f in base.obs base.nav rover.obs; do [[ -f "$DATA/$f" ]] || fail "$DATA/$f missing"; done
trap cleanup EXIT
ip netns add "$HUB" 2>/dev/null || skip "'ip netns add' is unavailable here"
CREATED_NS+=("$HUB")
RUNDIR="$(mktemp -d /tmp/ldrn-netns.XXXXXX)"

# ---- namespaces, bridge, veth links ----------------------------------------------------------
ip -n "$HUB" link set lo up || fail "hub lo up"
ip -n "$HUB" link add br0 type bridge || fail "bridge in $HUB"
ip -n "$HUB" link set br0 up || fail "br0 up"
PEERS=""
for h in "${HOSTS[@]}"; do PEERS+="<Peer address=\"${ADDR[$h]}\"/>"; done
for h in "${HOSTS[@]}"; do
  ns="${NS[$h]}"
  ip netns add "$ns" || fail "ip netns add $ns"
  CREATED_NS+=("$ns")
  ip -n "$HUB" link add "$h" type veth peer name ldrn0 netns "$ns" || fail "veth $h"
  ip -n "$HUB" link set "$h" master br0 || fail "$h master br0"
  ip -n "$HUB" link set "$h" up || fail "$h up"
  ip -n "$ns" link set lo up || fail "$ns lo up"
  ip -n "$ns" addr add "${ADDR[$h]}/24" dev ldrn0 || fail "$ns address"
  ip -n "$ns" link set ldrn0 up || fail "$ns ldrn0 up"
  cat > "$RUNDIR/dds_$h.xml" <<EOF
<?xml version="1.0" encoding="UTF-8" ?>
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface name="ldrn0"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>9</MaxAutoParticipantIndex>
      <Peers>$PEERS</Peers>
    </Discovery>
    <Internal><Watermarks><WhcHigh>8MiB</WhcHigh><WhcHighInit>8MiB</WhcHighInit></Watermarks></Internal>
  </Domain>
</CycloneDDS>
EOF
done
# Links are up (carrier on both ends) before anything starts.
for h in "${HOSTS[@]}"; do
  ok=0
  for _ in $(seq 20); do
    [[ "$(ip netns exec "${NS[$h]}" cat /sys/class/net/ldrn0/operstate 2>/dev/null)" == up ]] && { ok=1; break; }
    sleep 0.1
  done
  [[ $ok -eq 1 ]] || fail "${NS[$h]}: ldrn0 not up"
done
log "namespaces up: ${CREATED_NS[*]}"

# start NAME HOST CMD... : runs CMD inside HOST's namespace with its DDS configuration
start() {
  local name="$1" h="$2"; shift 2
  CYCLONEDDS_URI="file://$RUNDIR/dds_$h.xml" ip netns exec "${NS[$h]}" "$@" > "$RUNDIR/$name.log" 2>&1 &
  PID[$name]=$!
}

# ---- processes -------------------------------------------------------------------------------
printf '[server]\nid = "server"\n[dds]\ndomain_id = 0\n[archive]\npath = "%s/archive.sqlite"\n[http]\nport = 0\n' \
  "$RUNDIR" > "$RUNDIR/server.toml"
start server srv "$BIN/ldrn_server" --config "$RUNDIR/server.toml" --port-file "$RUNDIR/http_port"
for _ in $(seq 100); do [[ -s "$RUNDIR/http_port" ]] && break; sleep 0.1; done
[[ -s "$RUNDIR/http_port" ]] || fail "server wrote no HTTP port"
PORT="$(cat "$RUNDIR/http_port")"

SYNC="$(python3 -c 'import time; print(f"{time.time()+4:.3f}")')"
for i in 1 2; do
  printf '[station]\nid = "base%s"\n[dds]\ndomain_id = 0\n[publish]\nwait_subscribers = 1\nwait_timeout_s = 15\n' \
    "$i" > "$RUNDIR/base$i.toml"
  start "base$i" "st$i" "$BIN/ldrn_station" --config "$RUNDIR/base$i.toml" --rinex "$DATA/base.obs" \
    --nav "$DATA/base.nav" --speed "$SPEED" --sync-wall "$SYNC"
done
printf '[live]\nrover_id = "rover"\n[dds]\ndomain_id = 0\n' > "$RUNDIR/rover.toml"
start rover rov "$BIN/ldrn_rover" live --config "$RUNDIR/rover.toml" --rinex "$DATA/rover.obs" \
  --nav "$DATA/base.nav" --station base2 --speed "$SPEED" --sync-wall "$SYNC" --out "$RUNDIR/rover.pos"
log "server (http port $PORT), stations base1/base2 and rover started at ${SPEED}x"

# counts -> "E1 E2 L1 L2": per-station epochs and live flags from the server's /api/stations
counts() {
  ip netns exec "${NS[srv]}" curl -s -m 2 "http://127.0.0.1:$PORT/api/stations" 2>/dev/null | python3 -c '
import json, sys
try: st = {s["id"]: s for s in json.load(sys.stdin)}
except Exception: st = {}
g = lambda i, k, d: st.get(i, {}).get(k, d)
print(g("base1", "epochs", 0), g("base2", "epochs", 0), int(bool(g("base1", "live", False))), int(bool(g("base2", "live", False))))'
}
alive() { local n; for n in server base1 base2; do kill -0 "${PID[$n]}" 2>/dev/null || fail "$n exited early"; done; }

# ---- 1. both stations archived ---------------------------------------------------------------
ok=0
for _ in $(seq 100); do
  read -r e1 e2 l1 l2 < <(counts)
  if (( e1 >= 10 && e2 >= 10 )); then ok=1; break; fi
  alive; sleep 0.25
done
[[ $ok -eq 1 ]] || fail "server did not archive both stations (base1=$e1 base2=$e2 epochs)"
log "PASS both stations archived: base1=$e1 base2=$e2 epochs (live $l1/$l2)"

# ---- 2. cut st1's link -----------------------------------------------------------------------
ip -n "$HUB" link set st1 down || fail "cannot cut st1's link"
log "st1 link cut (hub-side veth down)"
sleep 2   # in-flight samples and the server's commit period drain
read -r c1 c2 _ _ < <(counts)
sleep 4
read -r d1 d2 l1 l2 < <(counts)
alive
(( d1 == c1 )) || fail "base1 still growing with its link cut ($c1 -> $d1)"
(( d2 >= c2 + 6 )) || fail "base2 stopped growing while base1 was cut ($c2 -> $d2)"
(( l1 == 0 )) || fail "server still reports base1 live with its link cut"
(( l2 == 1 )) || fail "server reports base2 not live"
log "PASS base1 silent during the cut ($c1 -> $d1, live=$l1), base2 continues ($c2 -> $d2, live=$l2)"

# ---- 3. restore ------------------------------------------------------------------------------
ip -n "$HUB" link set st1 up || fail "cannot restore st1's link"
log "st1 link restored"
ok=0
for _ in $(seq 80); do
  read -r e1 e2 l1 l2 < <(counts)
  if (( e1 >= d1 + 6 && l1 == 1 )); then ok=1; break; fi
  alive; sleep 0.25
done
[[ $ok -eq 1 ]] || fail "base1 did not resume after the link was restored (epochs $d1 -> $e1, live=$l1)"
log "PASS base1 resumed without restart: $d1 -> $e1 epochs (same PID ${PID[base1]}), base2=$e2"

# ---- 4. rover fixes --------------------------------------------------------------------------
rov_pid="${PID[rover]}"
for _ in $(seq 400); do kill -0 "$rov_pid" 2>/dev/null || break; sleep 0.25; done
kill -0 "$rov_pid" 2>/dev/null && fail "rover did not finish its replay in time"
wait "$rov_pid"; rrc=$?
unset 'PID[rover]'
[[ $rrc -eq 0 ]] || fail "rover exited with status $rrc"
[[ -s "$RUNDIR/rover.pos" ]] || fail "rover wrote no solution"
read -r nsol nfix < <(awk '!/^%/ && NF >= 6 { n++; if ($6 == 1) f++ } END { print n+0, f+0 }' "$RUNDIR/rover.pos")
(( nfix >= 20 )) || fail "rover got only $nfix fixed of $nsol solutions"
log "PASS rover: $nfix fixed of $nsol solutions ($(tail -n 1 "$RUNDIR/rover.log"))"

# ---- 5. archive on disk ----------------------------------------------------------------------
for n in base1 base2 server; do
  kill -TERM "${PID[$n]}" 2>/dev/null
  for _ in $(seq 50); do kill -0 "${PID[$n]}" 2>/dev/null || break; sleep 0.1; done
done
read -r a1 a2 < <(sqlite3 "$RUNDIR/archive.sqlite" \
  "SELECT (SELECT count(*) FROM epochs WHERE station='base1'), (SELECT count(*) FROM epochs WHERE station='base2');" \
  | tr '|' ' ')
(( ${a1:-0} >= e1 && ${a2:-0} >= e2 )) || fail "archive holds base1=${a1:-?} base2=${a2:-?} epochs (server reported $e1/$e2)"
log "PASS archive: base1=$a1 base2=$a2 epochs"
log "all checks passed"
exit 0
