#!/usr/bin/env bash
# Starts an LDRN network on one machine -- N stations + server + rover -- and stops it by PID.
#
#   network.sh start [-n N] [-s SPEED] [-d DOMAIN] [-a AGE_MS] [-r RUNDIR] [--scenario DIR] [--station ID]
#                    [--rover-pcv FILE] [--ntrip-port P] [--source receiver|recording|rinex] [--if-rate HZ]
#                    [--if-signals LIST] [--preroll S] [--ready-timeout S] [--secure [--pki DIR]]
#                    [--rover-source rinex|receiver] [--rover-preroll S] [--rover-wipeoff on|off]
#                    [--rover-sbas-lag S] [--rover-sample-clock network|writer]
#   network.sh run   (same options: start, wait for the rover to finish, stop, print the summary)
#   network.sh stop  [-r RUNDIR]
#   network.sh status [-r RUNDIR]
#
# Data: the bundled real RINEX (tests/data/matrtklib_static: every station replays base.obs,
# ids base1..baseN, the header position), or a simulator scenario directory holding
# manifest.json (ldrn_sim run): one station per "station_obs" file (position and antenna from
# manifest "stations"), the "rover_obs" file, the "nav" file and the "nav_symbols" file.
# Station sources (--source; scenario mode default "receiver"):
#   receiver   every station runs the software receiver on its own antenna's IF, streamed by the
#              simulator through a FIFO (`ldrn_sim if SCENARIO --receiver ID --out -`, the scenario,
#              length and seed of manifest.json), L1 band, --if-signals (default G1C,S1C,E1X: GPS
#              L1 C/A, SBAS L1, Galileo E1 B+C) at --if-rate complex samples/s (default 2.1e6, ci8,
#              filter pass band 0.95 x rate), starting --preroll s (default 40)
#              before the scenario start: the stations have acquired, decoded time and
#              ephemerides and solved their clocks when the rover starts. The station publishes
#              what its receiver observed and decoded (observations, ephemerides, LNAV predictions
#              from the subframes it received); no navigation file, no symbol log.
#   recording  the same receiver on the scenario's SigMF recordings ("if_meta" files of
#              `ldrn_sim run --if`, per station id, L1 and L2 bands), from the scenario start.
#   rinex      RINEX replay of the "station_obs" files with --nav (the nav file) and the symbol log
#              (SBAS symbols published as observed). The bundled data is always replayed.
# Rover source (--rover-source, scenario mode):
#   rinex      (default) the rover replays the simulator's rover RINEX on the network's clock.
#   receiver   the rover runs its own software receiver (`ldrn_rover live` with [source] kind =
#              "pipe") on the rover antenna's IF, streamed like a station's (`ldrn_sim if SCENARIO
#              --receiver rover`, the moving rover; same --if-rate and --if-signals), with no known
#              position (it solves its own; --nearest asks with its first fix), the network's
#              ephemerides as acquisition assistance; it writes its RINEX to RUNDIR/rover_rx.obs.
#              --rover-preroll S (default: --preroll) s of IF before the scenario start: the
#              rover warms up with the stations and is paced on their clock (RUNDIR/rover.ready,
#              the sync file); RINEX stations then start once the rover is warm. --rover-preroll
#              0: the rover's IF starts at the scenario start, the rover is started with the
#              network running and aligns to its time (its first epochs come after its first
#              fix: time to first fix with assistance).
#              --rover-wipeoff on (default) | off: the rover's receiver wipes the network's fused
#              symbols off (LNAV predictions on GPS L1 C/A, observed SBAS symbols; [wipeoff]
#              enabled = true in RUNDIR/rover_receiver.toml, the stations' receiver.toml plus
#              that table); off: Costas on every data signal, as the stations.
#              --rover-sbas-lag S: with wipeoff, the rover's SBAS channels run S seconds of data
#              behind their samples waiting for the fused symbols ([wipeoff] sbas_lag_s; the
#              receiver's default 0.1 s when not given; at most 0.5 s).
#              --rover-sample-clock network (default) | writer: with wipeoff, the rover's receiver
#              takes its samples no earlier than their time on the network's clock ([source]
#              samples_on_network_clock = true), so its SBAS channels run the lag behind the
#              network; writer: as fast as the simulator writes them (the epochs are still paced),
#              which leaves the SBAS channels at the stations' own data time whatever the lag.
# Timing (receiver/recording): a receiver forms epochs as fast as its samples come; its epochs
# before the scenario start are warm-up (not published). Once every station has formed its
# first epoch at the scenario start (RUNDIR/ID.ready; --ready-timeout s, default 900, at most),
# one wall time W is written to RUNDIR/sync_wall: every station publishes the epoch at t at
# W + (t - start) / SPEED, and the rover replays its RINEX on the same clock (--sync-wall W), so
# the rover's age-of-data control sees the timing of a real network. A station that falls behind
# publishes late and says so (its log's "paced at" line): SPEED must stay below what the machine
# sustains for all stations at once. -s auto (the default with receiver stations) takes 60 % of
# the pace measured during the pre-roll (8 stations of IF generation + receiver on a loaded
# 2-core machine: docs/binaries/network.md gives the measured figures).
# Rover antenna (scenario mode): --rover-pcv FILE, a table calibrated from data relative to the
# station antenna (deploy/experiments/calibrate_pcv.sh), is the rover's rover_pcv_file and no
# station ANTEX is applied (the station pattern is inside the relative table). Without it the
# rover applies the stations' ANTEX entry and no rover PCV. The simulator's true table
# (rover_pcv.csv) is never handed to the rover.
# --ntrip-port P: the server also runs its NTRIP caster on 127.0.0.1:P (open mountpoints, one per
# station, plus NEAR; uploads accepted), e.g. for deploy/ntrip/interop.sh.
# --secure: every node runs with DDS Security (deploy/security/secure.xml on top of loopback.xml,
# its own certificate and permissions); the PKI is made in RUNDIR/pki by deploy/security/make-pki.sh
# unless --pki DIR names one (docs/security.md).
# Every process runs with CYCLONEDDS_URI=deploy/dds/loopback.xml (loopback only). Binaries come
# from $LDRN_BIN (default <repo>/build/bin). PIDs and logs live in RUNDIR (default /tmp/ldrn-network).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
BIN="${LDRN_BIN:-$REPO/build/bin}"
export CYCLONEDDS_URI="file://$REPO/deploy/dds/loopback.xml"

cmd="${1:-}"; shift || true
N=2; SPEED=""; DOMAIN=0; AGE=0; RUNDIR=/tmp/ldrn-network; SCEN=""; STATION=""; ROVER_PCV=""; NTRIP_PORT=0
SECURE=0; PKI=""; SOURCE=""; IF_RATE=2.1e6; IF_SIGNALS="G1C,S1C,E1X"; PREROLL=40; READY_TIMEOUT=900
ROVER_SOURCE=rinex; ROVER_PREROLL=""; ROVER_WIPEOFF=on; ROVER_SBAS_LAG=; ROVER_SAMPLE_CLOCK=network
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
    --secure) SECURE=1; shift;;
    --pki) PKI="$2"; shift 2;;
    --source) SOURCE="$2"; shift 2;;
    --if-rate) IF_RATE="$2"; shift 2;;
    --if-signals) IF_SIGNALS="$2"; shift 2;;
    --preroll) PREROLL="$2"; shift 2;;
    --ready-timeout) READY_TIMEOUT="$2"; shift 2;;
    --rover-source) ROVER_SOURCE="$2"; shift 2;;
    --rover-preroll) ROVER_PREROLL="$2"; shift 2;;
    --rover-wipeoff) ROVER_WIPEOFF="$2"; shift 2;;
    --rover-sbas-lag) ROVER_SBAS_LAG="$2"; shift 2;;
    --rover-sample-clock) ROVER_SAMPLE_CLOCK="$2"; shift 2;;
    *) echo "network.sh: unknown option $1" >&2; exit 2;;
  esac
done

die() { echo "network.sh: $*" >&2; exit 2; }
# as NODE CMD... &: execs CMD (in the background subshell: its pid is $!) with NODE's DDS identity
# (--secure), else plainly.
as() {
  local node="$1"; shift
  [[ $SECURE == 1 ]] || exec "$@"
  [[ -s "$PKI/$node.pem" ]] || { echo "network.sh: no certificate $PKI/$node.pem (make-pki.sh --stations ...)" >&2; exit 2; }
  exec env LDRN_PKI="$PKI" LDRN_NODE="$node" CYCLONEDDS_URI="$CYCLONEDDS_URI,file://$REPO/deploy/security/secure.xml" "$@"
}
[[ -z "$SOURCE" ]] && { [[ -n "$SCEN" ]] && SOURCE=receiver || SOURCE=rinex; }
[[ -z "$ROVER_PREROLL" ]] && ROVER_PREROLL="$PREROLL"
[[ "$ROVER_WIPEOFF" == on || "$ROVER_WIPEOFF" == off ]] || die "--rover-wipeoff $ROVER_WIPEOFF: on or off"
# A receiver rover with a pre-roll warms up with the receiver stations (or before the RINEX ones start).
ROVER_WARM=0; [[ "$ROVER_SOURCE" == receiver ]] && python3 -c 'import sys; sys.exit(0 if float(sys.argv[1]) > 0 else 1)' "$ROVER_PREROLL" && ROVER_WARM=1
[[ -z "$SPEED" ]] && { [[ "$SOURCE" == rinex ]] && SPEED=1 || SPEED=auto; }
[[ "$SPEED" == auto && "$SOURCE" == rinex && $ROVER_WARM == 0 ]] && die "-s auto is for receivers (--source receiver|recording, or --rover-source receiver)"
case "$ROVER_SOURCE" in
  rinex) ;;
  receiver) [[ -n "$SCEN" ]] || die "--rover-source receiver needs --scenario DIR (the bundled data has no IF)";;
  *) die "--rover-source $ROVER_SOURCE: expected rinex or receiver";;
esac
case "$SOURCE" in
  receiver|recording) [[ -n "$SCEN" ]] || die "--source $SOURCE needs --scenario DIR (the bundled data has no IF)";;
  rinex) ;;
  *) die "--source $SOURCE: expected receiver, recording or rinex";;
esac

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

# The receiver's options for the demo's stations: the signals of --if-signals, enough channels for
# the GPS and SBAS satellites in view, the SBAS PRNs of the navigation file (searched: the
# receiver's own nav store knows no GEO before it has decoded one).
write_receiver_toml() {
  local nav="$1" out="$2" sigs prns
  sigs="$(python3 -c 'import sys; print(", ".join(f"\"{s}\"" for s in sys.argv[1].split(",") if s))' "$IF_SIGNALS")"
  prns="$(awk '/END OF HEADER/{h=1; next} h && /^S[0-9][0-9] /{print 100 + substr($1, 2) + 0}' "$nav" | sort -un | paste -sd, -)"
  { printf '# written by network.sh: the stations'"'"' receiver (docs/binaries/ldrn_receiver.md)\n'
    printf 'signals = [%s]\nchannels = 24\n' "$sigs"
    [[ -n "$prns" ]] && printf 'sbas_prns = [%s]\n' "$prns"
    true; } > "$out"
}

# Waits until every receiver station has written its ready file (or died, or READY_TIMEOUT s
# passed), then names the one wall time the stations and the rover start from. Prints it.
sync_receivers() {
  local ids=("$@") t0 id all
  t0=$(date +%s)
  while :; do
    all=1
    for id in "${ids[@]}"; do
      [[ -s "$RUNDIR/$id.ready" ]] && continue
      local pidf="$RUNDIR/station_$id.pid"; [[ "$id" == rover ]] && pidf="$RUNDIR/rover.pid"
      if ! kill -0 "$(cat "$pidf")" 2>/dev/null; then
        echo "network.sh: $id exited before it was ready: $(tail -n 3 "$RUNDIR/$id.log" | tr '\n' ' ')" >&2
        continue
      fi
      all=0
    done
    [[ $all == 1 ]] && break
    if (( $(date +%s) - t0 > READY_TIMEOUT )); then
      echo "network.sh: not every station was ready after ${READY_TIMEOUT} s: starting anyway (the late ones publish late)" >&2
      break
    fi
    sleep 0.5
  done
  local warm_s=$(( $(date +%s) - t0 )) w
  # -s auto: 60 % of the pace the machine sustained for all stations during the pre-roll
  # (PREROLL s of IF each in warm_s s of wall time), within [0.1, 2].
  if [[ "$SPEED" == auto ]]; then
    # The span warmed: the stations' pre-roll, a recording's first 40 s, or (RINEX stations) the
    # receiver rover's pre-roll.
    local span=40; [[ "$SOURCE" == receiver ]] && span="$PREROLL"; [[ "$SOURCE" == rinex ]] && span="$ROVER_PREROLL"
    SPEED="$(python3 -c 'import sys; p, w = float(sys.argv[1]), max(1.0, float(sys.argv[2])); print(f"{min(2.0, max(0.1, 0.6 * p / w)):.2f}")' \
      "$span" "$warm_s")"
    echo "network.sh: -s auto: ${SPEED}x (60 % of the pace sustained during the pre-roll)" >&2
  fi
  # RINEX stations (a receiver rover) are started after this: they need a moment more.
  w="$(python3 -c 'import time, sys; print(f"{time.time()+float(sys.argv[1]):.3f}")' "$([[ "$SOURCE" == rinex ]] && echo 4 || echo 2)")"
  echo "$w $SPEED" > "$RUNDIR/sync_wall.tmp" && mv "$RUNDIR/sync_wall.tmp" "$RUNDIR/sync_wall"
  echo "network.sh: receivers warm after ${warm_s} s of pre-roll processing" >&2
  echo "$w $SPEED" > "$RUNDIR/sync_and_speed"
}

# The rover's receiver on its IF (--rover-source receiver): the simulator streams the rover
# antenna's IF into RUNDIR/rover.fifo; `ldrn_rover live` reads it ([source] of rover.toml). Extra
# arguments go to the rover. Uses ROVER_SIM_ARGS and sel from start_all.
start_rover_receiver() {
  mkfifo "$RUNDIR/rover.fifo"
  "$BIN/ldrn_sim" "${ROVER_SIM_ARGS[@]}" > "$RUNDIR/rover.fifo" 2> "$RUNDIR/rover_if.log" &
  echo $! > "$RUNDIR/ifgen_rover.pid"
  # shellcheck disable=SC2046
  as rover_rover $(rover_cmd) --config "$RUNDIR/rover.toml" "${sel[@]}" "$@" --out "$RUNDIR/rover.pos" \
    --rinex-out "$RUNDIR/rover_rx.obs" > "$RUNDIR/rover.log" 2>&1 &
  echo $! > "$RUNDIR/rover.pid"
}

manifest_get() {  # manifest_get DIR EXPR: a python expression over the manifest m
  python3 -c 'import json,sys,os; m=json.load(open(os.path.join(sys.argv[1], "manifest.json"))); print(eval(sys.argv[2]))' "$1" "$2"
}

start_all() {
  for b in ldrn_server ldrn_station; do [[ -x "$BIN/$b" ]] || die "$BIN/$b not built (set LDRN_BIN)"; done
  [[ "$SOURCE" == receiver && ! -x "$BIN/ldrn_sim" ]] && die "$BIN/ldrn_sim not built (set LDRN_BIN)"
  [[ "$ROVER_SOURCE" == receiver && ! -x "$BIN/ldrn_rover" ]] && die "$BIN/ldrn_rover not built (set LDRN_BIN)"
  mkdir -p "$RUNDIR"
  ls "$RUNDIR"/*.pid >/dev/null 2>&1 && die "$RUNDIR has running processes: network.sh stop -r $RUNDIR first"
  # A fresh archive per run: replaying the same files into an old archive would be rejected
  # as duplicate epochs (and not republished).
  rm -f "$RUNDIR/http_port" "$RUNDIR"/archive.sqlite* "$RUNDIR"/*.ready "$RUNDIR/sync_wall" "$RUNDIR"/*.fifo "$RUNDIR/sync_and_speed"
  if [[ $SECURE == 1 ]]; then
    [[ -n "$PKI" ]] || { PKI="$RUNDIR/pki"; rm -rf "$PKI"; }
    PKI="$(mkdir -p "$PKI" && cd "$PKI" && pwd)"
    [[ -s "$PKI/governance.p7s" ]] || NEED_PKI=1
  fi
  local sync=""
  # stations: id|obs|ecef|antenna|if_meta (ecef "" = header; if_meta: the L1 and L2 recordings, comma-separated)
  local -a ST=(); local ROVER_OBS NAV SYMBOLS=""
  if [[ -n "$SCEN" ]]; then
    [[ -f "$SCEN/manifest.json" ]] || die "$SCEN/manifest.json not found"
    mapfile -t ST < <(python3 - "$SCEN" <<'PY'
import json, sys, os
d = sys.argv[1]; m = json.load(open(os.path.join(d, "manifest.json")))
pos = {s["id"]: s for s in m.get("stations", [])}
meta = {}
for f in m["files"]:
    if f["kind"] == "if_meta":
        meta.setdefault(f["id"], []).append(os.path.join(d, f["path"]))
for f in m["files"]:
    if f["kind"] == "station_obs":
        s = pos.get(f["id"], {})
        e = s.get("ecef_m")
        print("|".join([f["id"], os.path.join(d, f["path"]), ",".join(f"{v:.4f}" for v in e) if e else "",
                        s.get("antenna_type", "")[:31], ",".join(sorted(meta.get(f["id"], [])))]))
PY
)
    ROVER_OBS="$SCEN/$(manifest_get "$SCEN" '[f["path"] for f in m["files"] if f["kind"]=="rover_obs"][0]')"
    NAV="$SCEN/$(manifest_get "$SCEN" '[f["path"] for f in m["files"] if f["kind"]=="nav"][0]')"
    # The satellites' transmitted symbols (SBAS): RINEX-replay stations publish them as observed.
    SYMBOLS="$(manifest_get "$SCEN" '"".join(os.path.join(sys.argv[1], f["path"]) for f in m["files"] if f["kind"]=="nav_symbols")')"
    [[ ${#ST[@]} -gt 0 ]] || die "no station_obs files in $SCEN/manifest.json"
  else
    local D="$REPO/tests/data/matrtklib_static"
    for i in $(seq 1 "$N"); do ST+=("base$i|$D/base.obs|||"); done
    ROVER_OBS="$D/rover.obs"; NAV="$D/base.nav"
  fi
  local T0="" SIM_ARGS=() ROVER_SIM_ARGS=()
  if [[ "$SOURCE" != rinex || "$ROVER_SOURCE" == receiver ]]; then
    # The scenario start (the rover's first epoch): the stations' first published epoch.
    T0="$(manifest_get "$SCEN" '"%d:%.3f" % (m["gps_week"], m["start_tow_s"])')"
    write_receiver_toml "$NAV" "$RUNDIR/receiver.toml"
    # The rover's receiver: the stations' options, plus data wipeoff from the network's symbols.
    { cat "$RUNDIR/receiver.toml"
      # The rover's defaults (rover::rover_receiver_defaults) wipe off, track vector, adapt B_θ:
      # say the wipeoff either way, so that --rover-wipeoff off turns it off.
      [[ "$ROVER_WIPEOFF" == on ]] && printf '[wipeoff]\nenabled = true\n' || printf '[wipeoff]\nenabled = false\n'
      [[ "$ROVER_WIPEOFF" == on && -n "$ROVER_SBAS_LAG" ]] && printf 'sbas_lag_s = %s\n' "$ROVER_SBAS_LAG"
      true; } > "$RUNDIR/rover_receiver.toml"
  fi
  if [[ "$SOURCE" == receiver || "$ROVER_SOURCE" == receiver ]]; then
    [[ -x "$BIN/ldrn_sim" ]] || die "$BIN/ldrn_sim not built (set LDRN_BIN)"
    local sf; sf="$(manifest_get "$SCEN" 'm.get("scenario_file", "")')"
    [[ -f "$sf" ]] || sf="$(manifest_get "$SCEN" 'm["scenario"]')"
    [[ "$(manifest_get "$SCEN" '"static_session_s" in m')" == False ]] || die "$SCEN is a static session: not a network scenario"
    local common=(if "$sf" --length "$(manifest_get "$SCEN" 'm["length"]')" --seed "$(manifest_get "$SCEN" 'm["seed"]')"
              --rate-hz "$IF_RATE" --bandwidth-hz "$(python3 -c 'import sys; print(0.95 * float(sys.argv[1]))' "$IF_RATE")"
              --signals "$IF_SIGNALS" --format ci8 --out -)
    SIM_ARGS=("${common[@]}" --from-s "-$PREROLL")
    ROVER_SIM_ARGS=("${common[@]}" --from-s "-$ROVER_PREROLL" --receiver rover)
  fi
  # The silence tests (the server's station list, the rover's switch) are in wall time: below
  # real time a station's epochs come 0.2 / SPEED s apart, so "silent" means one second of data
  # (at most 10 s of wall time; 10 s while -s auto is open). With the server's 1 s default at
  # 0.1x a list held only the stations that happened to publish in the last second.
  local silent; silent="$(python3 -c 'import sys; s = sys.argv[1]; print("10.00" if s == "auto" else f"{min(10.0, max(1.0, 1.0 / float(s))):.2f}")' "$SPEED")"
  printf '[server]\nid = "server"\n[dds]\ndomain_id = %s\n[archive]\npath = "%s/archive.sqlite"\n[assist]\nage_of_data_ms = %s\nsilent_after_s = %s\n[http]\nport = 0\n' \
    "$DOMAIN" "$RUNDIR" "$AGE" "$silent" > "$RUNDIR/server.toml"
  if [[ $SECURE == 1 && ${NEED_PKI:-0} == 1 ]]; then
    local ids; ids="$(for s in "${ST[@]}"; do printf '%s,' "${s%%|*}"; done)"
    "$REPO/deploy/security/make-pki.sh" "$PKI" --stations "${ids%,}" --rovers rover > "$RUNDIR/pki.log" 2>&1 || die "make-pki.sh failed: $RUNDIR/pki.log"
  fi
  as server "$BIN/ldrn_server" --config "$RUNDIR/server.toml" --ntrip-port "$NTRIP_PORT" --port-file "$RUNDIR/http_port" > "$RUNDIR/server.log" 2>&1 &
  echo $! > "$RUNDIR/server.pid"
  local -a IDS=() RINEX_ST=()
  # The receiver stations' first sample time (once: each python3 start costs seconds on a loaded machine).
  local STATION_START=""
  [[ -n "$T0" ]] && STATION_START="$(python3 -c 'import sys; w, t = sys.argv[1].split(":"); print(f"{w}:{float(t) - float(sys.argv[2]):.3f}")' "$T0" "$PREROLL")"
  # The rover's configuration (before the rover: a warming receiver rover starts with the stations;
  # its silence test: the server's, above).
  printf '[live]\nrover_id = "rover"\nstation_silent_s = %s\n[dds]\ndomain_id = %s\n' "$silent" "$DOMAIN" > "$RUNDIR/rover.toml"
  if [[ "$ROVER_SOURCE" == receiver ]]; then
    printf '[source]\nkind = "pipe"\npaths = ["%s"]\ndatatype = "ci8"\nsample_rate_hz = %s\n' "$RUNDIR/rover.fifo" "$IF_RATE" >> "$RUNDIR/rover.toml"
    [[ "$ROVER_SAMPLE_CLOCK" == writer ]] && printf 'samples_on_network_clock = false\n' >> "$RUNDIR/rover.toml"
    printf 'center_frequency_hz = 1575.42e6\nstart_gpst = "%s"\nreceiver_config = "%s"\n' \
      "$(python3 -c 'import sys; w, t = sys.argv[1].split(":"); print(f"{w}:{float(t) - float(sys.argv[2]):.3f}")' "$T0" "$ROVER_PREROLL")" \
      "$RUNDIR/rover_receiver.toml" >> "$RUNDIR/rover.toml"
  fi
  # From a simulator scenario: a calibrated relative rover table, else the stations' ANTEX entry.
  if [[ -n "$ROVER_PCV" ]]; then
    [[ -f "$ROVER_PCV" ]] || die "--rover-pcv $ROVER_PCV not found"
    printf '[rtk]\nrover_pcv_file = "%s"\n' "$(cd "$(dirname "$ROVER_PCV")" && pwd)/$(basename "$ROVER_PCV")" >> "$RUNDIR/rover.toml"
  elif [[ -n "$SCEN" ]]; then
    printf '[rtk]\nantex_file = "%s"\n' "$REPO/sim/data/trm57971_igs05.atx" >> "$RUNDIR/rover.toml"
    echo "network.sh: no --rover-pcv: the rover antenna's PCV is not corrected (calibrate it: deploy/experiments/calibrate_pcv.sh)"
  fi
  local sel=(--nearest); [[ -n "$STATION" ]] && sel=(--station "$STATION")
  if [[ $ROVER_WARM == 1 ]]; then
    start_rover_receiver --start "$T0" --sync-wall-file "$RUNDIR/sync_wall" --ready-file "$RUNDIR/rover.ready"
  fi
  for s in "${ST[@]}"; do
    IFS='|' read -r id obs ecef ant meta <<< "$s"
    IDS+=("$id")
    { printf '[station]\nid = "%s"\n' "$id"
      [[ -n "$ecef" ]] && printf 'arp_ecef_m = [%s]\n' "$ecef"
      [[ -n "$ant" ]] && printf 'antenna_type = "%s"\n' "$ant"
      printf '[dds]\ndomain_id = %s\n[publish]\nwait_subscribers = 1\n' "$DOMAIN"
      if [[ "$SOURCE" == receiver ]]; then
        printf '[source]\nkind = "pipe"\npaths = ["%s"]\ndatatype = "ci8"\nsample_rate_hz = %s\n' "$RUNDIR/$id.fifo" "$IF_RATE"
        printf 'center_frequency_hz = 1575.42e6\nstart_gpst = "%s"\nreceiver_config = "%s"\n' \
          "$STATION_START" \
          "$RUNDIR/receiver.toml"
      elif [[ "$SOURCE" == recording ]]; then
        # The L1 recording; the L2 one too when --if-signals asks for an L2 signal (G2S, G2L, G2X).
        [[ "$IF_SIGNALS" == *G2* ]] || meta="$(tr ',' '\n' <<< "$meta" | grep '_L1\.sigmf-meta$' | paste -sd, -)"
        [[ -n "$meta" ]] || die "no if_meta recording of $id in $SCEN/manifest.json (ldrn_sim run --if)"
        printf '[source]\nkind = "sigmf"\npaths = [%s]\nreceiver_config = "%s"\n' \
          "$(python3 -c 'import sys; print(", ".join(f"\"{p}\"" for p in sys.argv[1].split(",")))' "$meta")" "$RUNDIR/receiver.toml"
      fi
      true; } > "$RUNDIR/$id.toml"
    if [[ "$SOURCE" == rinex ]]; then
      RINEX_ST+=("$id|$obs")
      continue
    fi
    if [[ "$SOURCE" == receiver ]]; then
      mkfifo "$RUNDIR/$id.fifo"
      "$BIN/ldrn_sim" "${SIM_ARGS[@]}" --receiver "$id" > "$RUNDIR/$id.fifo" 2> "$RUNDIR/${id}_if.log" &
      echo $! > "$RUNDIR/ifgen_$id.pid"
    fi
    # The speed and start time come from the sync file (-s auto: measured during the pre-roll).
    as "station_$id" "$BIN/ldrn_station" --config "$RUNDIR/$id.toml" --start "$T0" --sync-wall-file "$RUNDIR/sync_wall" \
      --ready-file "$RUNDIR/$id.ready" > "$RUNDIR/$id.log" 2>&1 &
    echo $! > "$RUNDIR/station_$id.pid"
  done
  local -a SYNC_IDS=()
  [[ "$SOURCE" != rinex ]] && SYNC_IDS+=("${IDS[@]}")
  [[ $ROVER_WARM == 1 ]] && SYNC_IDS+=(rover)
  if [[ ${#SYNC_IDS[@]} -gt 0 ]]; then
    sync_receivers "${SYNC_IDS[@]}"
    read -r sync SPEED < "$RUNDIR/sync_and_speed"
  fi
  # RINEX stations (after a warming receiver rover: on the clock it was given). Without receivers
  # the shared start is named only now, 3 s ahead, once the server is up and every configuration
  # written (named before those, a loaded machine used up the lead and the stations' first
  # seconds were late: the rover's first ~3 s had no base).
  [[ -z "$sync" ]] && sync="$(awk -v t="$(date +%s.%N)" 'BEGIN { printf "%.3f", t + 3 }')"
  local symargs=(); [[ -n "$SYMBOLS" ]] && symargs=(--symbols "$SYMBOLS")
  for s in "${RINEX_ST[@]}"; do
    IFS='|' read -r id obs <<< "$s"
    as "station_$id" "$BIN/ldrn_station" --config "$RUNDIR/$id.toml" --rinex "$obs" --nav "$NAV" "${symargs[@]}" --speed "$SPEED" \
      --sync-wall "$sync" > "$RUNDIR/$id.log" 2>&1 &
    echo $! > "$RUNDIR/station_$id.pid"
  done
  if [[ "$ROVER_SOURCE" == rinex ]]; then
    # shellcheck disable=SC2046
    as rover_rover $(rover_cmd) --config "$RUNDIR/rover.toml" --rinex "$ROVER_OBS" --nav "$NAV" "${sel[@]}" --speed "$SPEED" \
      --sync-wall "$sync" --out "$RUNDIR/rover.pos" > "$RUNDIR/rover.log" 2>&1 &
    echo $! > "$RUNDIR/rover.pid"
  elif [[ $ROVER_WARM == 0 ]]; then
    # No pre-roll: the rover joins the running network and aligns to its time.
    start_rover_receiver --speed "$SPEED"
  fi
  for _ in $(seq 50); do [[ -s "$RUNDIR/http_port" ]] && break; sleep 0.1; done
  echo "network.sh: ${#ST[@]} stations ($SOURCE) + server + rover ($ROVER_SOURCE) started$([[ $SECURE == 1 ]] && echo " with DDS Security (PKI $PKI)") (domain $DOMAIN, speed ${SPEED}x, logs in $RUNDIR)"
  [[ -s "$RUNDIR/http_port" ]] && echo "network.sh: status http://127.0.0.1:$(cat "$RUNDIR/http_port")/"
  true
}

# One line per station from its log: what its receiver tracked, decoded and predicted.
station_summary() {
  python3 - "$RUNDIR" <<'PY'
import glob, os, re, sys
d = sys.argv[1]
PATTERNS = {
    "signals": r"signals in its last epoch: (\d+ \([^)]*\))",
    "eph": r"(\d+) ephemerides decoded",
    "lnav": r"(\d+) LNAV bit predictions published",
    "lnav_obs": r"\((\d+) from observed subframes",
    "eph_rx": r"(\d+) ephemerides received from the source",
    "epochs": r"(\d+) epochs, \d+ ephemeris messages",
    "speed": r"paced at ([0-9.]+)x",
    "late": r"(\d+) formed after their due time",
    "late_max": r"at most ([0-9.]+) s late",
}
for log in sorted(glob.glob(os.path.join(d, "*.log"))):
    name = os.path.basename(log)[:-4]
    if name in ("server", "rover") or name.endswith("_if"):
        continue
    text = open(log, errors="replace").read()
    if "software receiver" not in text:
        continue
    v = {}
    for k, pat in PATTERNS.items():
        m = re.search(pat, text)
        v[k] = m.group(1) if m else "?"
    print(f"station {name}: signals tracked at the end {v['signals']}; {v['eph']} ephemeris decodes; "
          f"{v['eph_rx']} ephemerides published; "
          f"{v['lnav']} LNAV predictions published ({v['lnav_obs']} from observed subframes); "
          f"{v['epochs']} epochs published at {v['speed']}x, {v['late']} late (at most {v['late_max']} s)")
PY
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
    [[ "$SOURCE" != rinex ]] && station_summary
    trap - EXIT
    echo "network.sh: stopped; solution $RUNDIR/rover.pos, status $RUNDIR/status.json";;
  *) sed -n '2,50p' "$0"; exit 2;;
esac
