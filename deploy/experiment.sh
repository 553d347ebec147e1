#!/usr/bin/env bash
# Network experiments on a simulated scenario: the whole chain (ldrn_sim -> ldrn_station x N ->
# ldrn_server -> ldrn_rover live over Cyclone DDS on loopback -> ldrn_eval), one run per setting.
#
#   experiment.sh age-of-data SCENARIO --out DIR [options]   server added age 0,200,400,600,1000 ms,
#                                                            rover on the master station
#   experiment.sh baseline    SCENARIO --out DIR [options]   master vs alternate (--station ID), age 0
#   experiment.sh table1      SCENARIO --out DIR [--length short|full] [--seed N] [--profile default|paper]
#                             [--rows 1,2,...]   the paper's Table 1, 15 rows, post-processed on the
#                             simulator (deploy/experiments/table1.py says how each row is set;
#                             docs/table1.md the results) -> DIR/table1.{csv,md,png}, and rnx2rtkp
#                             beside the baseline row -> DIR/rtklib.csv (--no-rtklib: not)
#   experiment.sh table2      SCENARIO --out DIR [--length short|full] [--seed N] [--ladder FILE]
#                             [--reference best|instantaneous|continuous|fix-and-hold] [--stop-at-first]
#                             the paper's Table 2 protocol on the Table-1 baseline row: our tests
#                             tightened rung by rung (deploy/experiments/table2_ladder.toml) until
#                             P_F <= rnx2rtkp's (deploy/experiments/table2.py; docs/table1.md
#                             "Table 2: against RTKLIB") -> DIR/table2.{csv,md,json,png}, ladder.csv
#
# Options:
#   --length short|full   simulated length (default short)
#   --speed N             replay speed of stations and rover (default 10)
#   --domain D            DDS domain (default 100 + PID % 100: keeps clear of other networks on
#                         the machine, which use domain 0 by default)
#   --ages LIST           age-of-data settings in ms, comma separated (default 0,200,400,600,1000)
#   --stations LIST       baseline: station ids (default: the master and the alternate of the manifest)
#   --timeout S           wall-clock limit per setting (default 180 s)
#   --seed N              simulator seed (default: the scenario's)
#
# Writes DIR/sim (ldrn_sim output), DIR/runs/SETTING/ (network.sh logs, rover.pos, rover.pos.age.csv,
# eval.json), DIR/results.csv, DIR/results.md and PNG plots (gnuplot). The network is started and
# stopped by deploy/network/network.sh (every process by PID); every DDS process runs with
# CYCLONEDDS_URI=deploy/dds/loopback.xml. The rover antenna is calibrated from data first, as in
# the paper: a static open-sky session of the scenario through `ldrn_rover calibrate-pcv`
# (deploy/experiments/calibrate_pcv.sh -> DIR/pcv), and every run uses that table (network.sh
# --rover-pcv); the simulator's true table is only printed beside it for comparison.
# Binaries come from $LDRN_BIN (default <repo>/build/bin).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
BIN="$(cd "${LDRN_BIN:-$REPO/build/bin}" && pwd)"
NETWORK="$REPO/deploy/network/network.sh"
export CYCLONEDDS_URI="file://$REPO/deploy/dds/loopback.xml"
SHARED="${LDRN_SHARED_DATA:-/work/shared/data}"

usage() { sed -n '2,34p' "$0"; exit 2; }
die() { echo "experiment.sh: $*" >&2; exit 2; }

MODE="${1:-}"; SCEN="${2:-}"
if [[ "$MODE" == table1 ]]; then
  [[ -n "$SCEN" ]] || usage
  shift 2
  exec python3 "$REPO/deploy/experiments/table1.py" "$SCEN" --bin "$BIN" "$@"
fi
if [[ "$MODE" == table2 ]]; then
  [[ -n "$SCEN" ]] || usage
  shift 2
  exec python3 "$REPO/deploy/experiments/table2.py" "$SCEN" --bin "$BIN" "$@"
fi
[[ "$MODE" == age-of-data || "$MODE" == baseline ]] || usage
[[ -n "$SCEN" ]] || usage
shift 2
OUT=""; LENGTH=short; SPEED=10; DOMAIN=$((100 + $$ % 100)); AGES="0,200,400,600,1000"; STATIONS=""
TIMEOUT=180; SEED=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2;;
    --length) LENGTH="$2"; shift 2;;
    --speed) SPEED="$2"; shift 2;;
    --domain) DOMAIN="$2"; shift 2;;
    --ages) AGES="$2"; shift 2;;
    --stations) STATIONS="$2"; shift 2;;
    --timeout) TIMEOUT="$2"; shift 2;;
    --seed) SEED=(--seed "$2"); shift 2;;
    -h|--help) usage;;
    *) die "unknown option $1";;
  esac
done
[[ -n "$OUT" ]] || die "--out DIR is required"
[[ -f "$REPO/deploy/dds/loopback.xml" ]] || die "$REPO/deploy/dds/loopback.xml missing"
for b in ldrn_sim ldrn_station ldrn_server ldrn_rover ldrn_eval; do
  [[ -x "$BIN/$b" ]] || die "$BIN/$b not built (set LDRN_BIN)"
done
command -v python3 >/dev/null || die "python3 not found"
mkdir -p "$OUT"; OUT="$(cd "$OUT" && pwd)"

# 1. Simulate (observation level).
echo "experiment.sh: ldrn_sim run $SCEN --length $LENGTH -> $OUT/sim"
"$BIN/ldrn_sim" run "$SCEN" --length "$LENGTH" --out "$OUT/sim" "${SEED[@]}" > "$OUT/sim.log" 2>&1 \
  || { cat "$OUT/sim.log" >&2; die "ldrn_sim failed"; }
SIM="$OUT/sim"
mf() { python3 - "$SIM/manifest.json" "$@" <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); what = sys.argv[2]
files = m["files"]
if what == "file":
    print([f["path"] for f in files if f["kind"] == sys.argv[3]][0])
elif what == "role":
    print(",".join(f["id"] for f in files if f["kind"] == "station_obs" and f.get("role") == sys.argv[3]))
elif what == "ids":
    print(",".join(f["id"] for f in files if f["kind"] == "station_obs"))
PY
}
TRUTH="$SIM/$(mf file truth)"; ROVER_OBS="$SIM/$(mf file rover_obs)"
MASTER="$(mf role master | cut -d, -f1)"; ALTERNATE="$(mf role alternate | cut -d, -f1)"
IDS=",$(mf ids),"
[[ -n "$MASTER" ]] || die "no master station in $SIM/manifest.json"

# 2. The rover antenna, calibrated from a static session of the scenario (not the true table).
echo "experiment.sh: calibrating the rover antenna (static session) -> $OUT/pcv"
LDRN_BIN="$BIN" "$REPO/deploy/experiments/calibrate_pcv.sh" "$SCEN" --length "$LENGTH" --out "$OUT/pcv" \
  > "$OUT/pcv.log" 2>&1 || { cat "$OUT/pcv.log" >&2; die "calibrate_pcv.sh failed"; }
grep "RMS(calibrated - true)" "$OUT/pcv.log" | sed 's/^/experiment.sh: /' || true
PCV="$OUT/pcv/rover_pcv_calibrated.csv"

# 3. One network run per setting.
RUNS="$OUT/runs.tsv"
printf 'setting\tage_of_data_ms\tstation\trundir\twall_s\trc\n' > "$RUNS"
CUR_RUNDIR=""
cleanup() { if [[ -n "$CUR_RUNDIR" ]]; then "$NETWORK" stop -r "$CUR_RUNDIR" > /dev/null 2>&1 || true; fi; }
trap cleanup EXIT
trap 'cleanup; exit 130' INT TERM

run_setting() {  # name age_ms station
  local name="$1" age="$2" st="$3" rundir="$OUT/runs/$1" t0 t1 rc=0
  [[ "$IDS" == *",$st,"* ]] || die "station $st not in $SIM/manifest.json (have ${IDS:1:-1})"
  rm -rf "$rundir"; mkdir -p "$rundir"
  echo "experiment.sh: [$name] age ${age} ms, station $st, speed ${SPEED}x, domain $DOMAIN"
  CUR_RUNDIR="$rundir"
  t0="$(date +%s%N)"
  LDRN_BIN="$BIN" timeout --foreground "$TIMEOUT" "$NETWORK" run --scenario "$SIM" -s "$SPEED" -d "$DOMAIN" \
    -a "$age" -r "$rundir" --station "$st" --rover-pcv "$PCV" > "$rundir/network.log" 2>&1 || rc=$?
  t1="$(date +%s%N)"
  "$NETWORK" stop -r "$rundir" > /dev/null 2>&1 || true  # after a timeout: stop what is left, by PID
  CUR_RUNDIR=""
  if [[ $rc -ne 0 ]]; then
    echo "experiment.sh: [$name] network.sh exited $rc (timeout ${TIMEOUT}s = 124); see $rundir" >&2
  fi
  if [[ -s "$rundir/rover.pos" ]]; then
    "$BIN/ldrn_eval" --truth "$TRUTH" --schedule "$ROVER_OBS" --solution "$rundir/rover.pos" --label "$name" \
      --json "$rundir/eval.json" > "$rundir/eval.txt" 2>&1 || echo "experiment.sh: [$name] ldrn_eval failed" >&2
  fi
  tail -n 1 "$rundir/rover.log" 2>/dev/null | sed "s/^/experiment.sh: [$name] /" || true
  local ms=$(( (t1 - t0) / 1000000 ))
  printf '%s\t%s\t%s\t%s\t%d.%d\t%s\n' "$name" "$age" "$st" "$rundir" $((ms / 1000)) $((ms % 1000 / 100)) "$rc" >> "$RUNS"
}

if [[ "$MODE" == age-of-data ]]; then
  IFS=',' read -r -a AGE_LIST <<< "$AGES"
  for a in "${AGE_LIST[@]}"; do run_setting "age_${a}ms" "$a" "$MASTER"; done
else
  if [[ -z "$STATIONS" ]]; then
    [[ -n "$ALTERNATE" ]] || die "no alternate station in $SIM/manifest.json (use --stations)"
    STATIONS="$MASTER,$ALTERNATE"
  fi
  IFS=',' read -r -a ST_LIST <<< "$STATIONS"
  for s in "${ST_LIST[@]}"; do [[ "$IDS" == *",$s,"* ]] || die "station $s not in $SIM/manifest.json (have ${IDS:1:-1})"; done
  for s in "${ST_LIST[@]}"; do run_setting "station_$s" 0 "$s"; done
fi
trap - EXIT INT TERM

# 4. Table and plots.
python3 "$REPO/deploy/experiments/summarize.py" --mode "$MODE" --runs "$RUNS" --sim "$SIM" --out "$OUT" \
  --scenario "$SCEN" --speed "$SPEED"
cat "$OUT/results.md"
