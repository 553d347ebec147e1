#!/usr/bin/env bash
# Starts an LDRN network on one machine -- N stations + server + rover -- and stops it by PID.
#
#   network.sh start [-n N] [-s SPEED] [-d DOMAIN] [-a AGE_MS] [-r RUNDIR] [--scenario DIR] [--station ID]
#                    [--rover-pcv FILE] [--ntrip-port P]
#   network.sh run   (same options: start, wait for the rover to finish, stop, print the summary)
#   network.sh stop  [-r RUNDIR]
#   network.sh status [-r RUNDIR]
#
# Data: the bundled real RINEX (tests/data/matrtklib_static: every station replays base.obs,
# ids base1..baseN, the header position), or a simulator scenario directory holding
# manifest.json (ldrn_sim run): one station per "station_obs" file (position and antenna from
# manifest "stations"), the "rover_obs" file, the "nav" file and the "nav_symbols" file (the
# stations publish its SBAS symbols as observed, the server votes them).
# Rover antenna (scenario mode): --rover-pcv FILE, a table calibrated from data relative to the
# station antenna (deploy/experiments/calibrate_pcv.sh), is the rover's rover_pcv_file and no
# station ANTEX is applied (the station pattern is inside the relative table). Without it the
# rover applies the stations' ANTEX entry and no rover PCV. The simulator's true table
# (rover_pcv.csv) is never handed to the rover.
# --ntrip-port P: the server also runs its NTRIP caster on 127.0.0.1:P (open mountpoints, one per
# station, plus NEAR; uploads accepted), e.g. for deploy/ntrip/interop.sh.
# Every process runs with CYCLONEDDS_URI=deploy/dds/loopback.xml (loopback only). Binaries come
# from $LDRN_BIN (default <repo>/build/bin). PIDs and logs live in RUNDIR (default /tmp/ldrn-network).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
BIN="${LDRN_BIN:-$REPO/build/bin}"
export CYCLONEDDS_URI="file://$REPO/deploy/dds/loopback.xml"

cmd="${1:-}"; shift || true
N=2; SPEED=1; DOMAIN=0; AGE=0; RUNDIR=/tmp/ldrn-network; SCEN=""; STATION=""; ROVER_PCV=""; NTRIP_PORT=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    -n) N="$2"; shift 2;;
    -s) SPEED="$2"; shift 2;;
    -d) DOMAIN="$2"; shift 2;;
    -a) AGE="$2"; shift 2;;
    -r) RUNDIR="$2"; shift 2;;
    --scenario) SCEN="$2"; shift 2;;
    --station) STATION="$2"; shift 2;;
    --rover-pcv) ROVER_PCV="$2"; shift 2;;
    --ntrip-port) NTRIP_PORT="$2"; shift 2;;
    *) echo "network.sh: unknown option $1" >&2; exit 2;;
  esac
done

die() { echo "network.sh: $*" >&2; exit 2; }

stop_all() {
  [[ -d "$RUNDIR" ]] || return 0
  local f pid
  for f in "$RUNDIR"/*.pid; do
    [[ -e "$f" ]] || continue
    pid="$(cat "$f")"
    if kill -0 "$pid" 2>/dev/null; then kill -TERM "$pid" 2>/dev/null || true; fi
  done
  for f in "$RUNDIR"/*.pid; do
    [[ -e "$f" ]] || continue
    pid="$(cat "$f")"
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then echo "network.sh: $(basename "$f" .pid) ($pid) did not stop: SIGKILL" >&2; kill -KILL "$pid" 2>/dev/null || true; fi
    rm -f "$f"
  done
}

rover_cmd() {
  if "$BIN/ldrn_rover" --help 2>/dev/null | grep -qE '^ +live( |$)'; then echo "$BIN/ldrn_rover live"; else echo "$BIN/ldrn_rover_live"; fi
}

start_all() {
  for b in ldrn_server ldrn_station; do [[ -x "$BIN/$b" ]] || die "$BIN/$b not built (set LDRN_BIN)"; done
  mkdir -p "$RUNDIR"
  ls "$RUNDIR"/*.pid >/dev/null 2>&1 && die "$RUNDIR has running processes: network.sh stop -r $RUNDIR first"
  # A fresh archive per run: replaying the same files into an old archive would be rejected
  # as duplicate epochs (and not republished).
  rm -f "$RUNDIR/http_port" "$RUNDIR"/archive.sqlite*
  local sync; sync="$(python3 -c 'import time; print(f"{time.time()+3:.3f}")')"
  # stations: id|obs|ecef (ecef "" = header)
  local -a ST=(); local ROVER_OBS NAV SYMBOLS=""
  if [[ -n "$SCEN" ]]; then
    [[ -f "$SCEN/manifest.json" ]] || die "$SCEN/manifest.json not found"
    mapfile -t ST < <(python3 - "$SCEN" <<'PY'
import json, sys, os
d = sys.argv[1]; m = json.load(open(os.path.join(d, "manifest.json")))
pos = {s["id"]: s for s in m.get("stations", [])}
for f in m["files"]:
    if f["kind"] == "station_obs":
        s = pos.get(f["id"], {})
        e = s.get("ecef_m")
        print("|".join([f["id"], os.path.join(d, f["path"]), ",".join(f"{v:.4f}" for v in e) if e else "", s.get("antenna_type", "")[:31]]))
PY
)
    ROVER_OBS="$SCEN/$(python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print([f["path"] for f in m["files"] if f["kind"]=="rover_obs"][0])' "$SCEN/manifest.json")"
    NAV="$SCEN/$(python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print([f["path"] for f in m["files"] if f["kind"]=="nav"][0])' "$SCEN/manifest.json")"
    # The satellites' transmitted symbols (SBAS): the stations publish them as observed.
    SYMBOLS="$(python3 -c 'import json,sys,os; m=json.load(open(sys.argv[1])); print("".join(os.path.join(os.path.dirname(sys.argv[1]), f["path"]) for f in m["files"] if f["kind"]=="nav_symbols"))' "$SCEN/manifest.json")"
    [[ ${#ST[@]} -gt 0 ]] || die "no station_obs files in $SCEN/manifest.json"
  else
    local D="$REPO/tests/data/matrtklib_static"
    for i in $(seq 1 "$N"); do ST+=("base$i|$D/base.obs||"); done
    ROVER_OBS="$D/rover.obs"; NAV="$D/base.nav"
  fi
  printf '[server]\nid = "server"\n[dds]\ndomain_id = %s\n[archive]\npath = "%s/archive.sqlite"\n[assist]\nage_of_data_ms = %s\n[http]\nport = 0\n' \
    "$DOMAIN" "$RUNDIR" "$AGE" > "$RUNDIR/server.toml"
  "$BIN/ldrn_server" --config "$RUNDIR/server.toml" --ntrip-port "$NTRIP_PORT" --port-file "$RUNDIR/http_port" > "$RUNDIR/server.log" 2>&1 &
  echo $! > "$RUNDIR/server.pid"
  for s in "${ST[@]}"; do
    IFS='|' read -r id obs ecef ant <<< "$s"
    { printf '[station]\nid = "%s"\n' "$id"
      [[ -n "$ecef" ]] && printf 'arp_ecef_m = [%s]\n' "$ecef"
      [[ -n "$ant" ]] && printf 'antenna_type = "%s"\n' "$ant"
      printf '[dds]\ndomain_id = %s\n[publish]\nwait_subscribers = 1\n' "$DOMAIN"; } > "$RUNDIR/$id.toml"
    local symargs=(); [[ -n "$SYMBOLS" ]] && symargs=(--symbols "$SYMBOLS")
    "$BIN/ldrn_station" --config "$RUNDIR/$id.toml" --rinex "$obs" --nav "$NAV" "${symargs[@]}" --speed "$SPEED" \
      --sync-wall "$sync" > "$RUNDIR/$id.log" 2>&1 &
    echo $! > "$RUNDIR/station_$id.pid"
  done
  printf '[live]\nrover_id = "rover"\n[dds]\ndomain_id = %s\n' "$DOMAIN" > "$RUNDIR/rover.toml"
  # From a simulator scenario: a calibrated relative rover table, else the stations' ANTEX entry.
  if [[ -n "$ROVER_PCV" ]]; then
    [[ -f "$ROVER_PCV" ]] || die "--rover-pcv $ROVER_PCV not found"
    printf '[rtk]\nrover_pcv_file = "%s"\n' "$(cd "$(dirname "$ROVER_PCV")" && pwd)/$(basename "$ROVER_PCV")" >> "$RUNDIR/rover.toml"
  elif [[ -n "$SCEN" ]]; then
    printf '[rtk]\nantex_file = "%s"\n' "$REPO/sim/data/trm57971_igs05.atx" >> "$RUNDIR/rover.toml"
    echo "network.sh: no --rover-pcv: the rover antenna's PCV is not corrected (calibrate it: deploy/experiments/calibrate_pcv.sh)"
  fi
  local sel=(--nearest); [[ -n "$STATION" ]] && sel=(--station "$STATION")
  # shellcheck disable=SC2046
  $(rover_cmd) --config "$RUNDIR/rover.toml" --rinex "$ROVER_OBS" --nav "$NAV" "${sel[@]}" --speed "$SPEED" \
    --sync-wall "$sync" --out "$RUNDIR/rover.pos" > "$RUNDIR/rover.log" 2>&1 &
  echo $! > "$RUNDIR/rover.pid"
  for _ in $(seq 50); do [[ -s "$RUNDIR/http_port" ]] && break; sleep 0.1; done
  echo "network.sh: ${#ST[@]} stations + server + rover started (domain $DOMAIN, speed ${SPEED}x, logs in $RUNDIR)"
  [[ -s "$RUNDIR/http_port" ]] && echo "network.sh: status http://127.0.0.1:$(cat "$RUNDIR/http_port")/"
}

case "$cmd" in
  start) start_all;;
  stop) stop_all; echo "network.sh: stopped";;
  status)
    [[ -s "$RUNDIR/http_port" ]] || die "no server port in $RUNDIR"
    curl -s "http://127.0.0.1:$(cat "$RUNDIR/http_port")/api/status"; echo;;
  run)
    start_all
    trap stop_all EXIT
    pid="$(cat "$RUNDIR/rover.pid")"
    while kill -0 "$pid" 2>/dev/null; do sleep 0.5; done
    rm -f "$RUNDIR/rover.pid"
    [[ -s "$RUNDIR/http_port" ]] && curl -s "http://127.0.0.1:$(cat "$RUNDIR/http_port")/api/status" > "$RUNDIR/status.json" || true
    tail -n 1 "$RUNDIR/rover.log"
    stop_all
    trap - EXIT
    echo "network.sh: stopped; solution $RUNDIR/rover.pos, status $RUNDIR/status.json";;
  *) sed -n '2,16p' "$0"; exit 2;;
esac
