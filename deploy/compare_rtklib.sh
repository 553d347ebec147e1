#!/usr/bin/env bash
# Side by side: Debian's rnx2rtkp and `ldrn_rover rtk` on the same files with equivalent settings,
# both scored by ldrn_eval, with their speed (epochs per second, single-threaded, median of 3 runs)
# and the speed ratio.
#
#   deploy/compare_rtklib.sh [bundled|matrtklib_static|cssrlib_2021078] [--out DIR] [--config FILE] [--set key=value ...]
#
# `bundled` is the excerpt in tests/data (no ../shared/data needed). Needs a build (deploy/test.sh
# or cmake) and, for the RTKLIB column, the rtklib package (deploy/setup.sh installs it).
# RUNS=n (default 3) runs each; TIMING=cpu times CPU (user + system) instead of wall.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
DATASET=${1:-bundled}
shift || true
OUT=""
CONFIG="$ROOT/deploy/configs/rtklib_equivalent.toml"
RUNS=${RUNS:-3}
SETS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --config) CONFIG=$2; shift 2 ;;
    --set) SETS+=(--set "$2"); shift 2 ;;
    *) echo "compare_rtklib.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
BIN=${BIN:-$ROOT/build/bin}
SHARED=${LDRN_SHARED_DATA:-$ROOT/../shared/data}
for b in ldrn_rover ldrn_eval; do
  [ -x "$BIN/$b" ] || { echo "compare_rtklib.sh: $BIN/$b not built (run deploy/test.sh first)" >&2; exit 2; }
done

case "$DATASET" in
  bundled)
    D=$ROOT/tests/data/matrtklib_static
    ROVER=$D/rover.obs; BASE=$D/base.obs; NAV=$D/base.nav
    read -r BLAT BLON BH < "$D/base_position.txt" || true; read -r TLAT TLON TH < "$D/rover_position.txt" || true
    BASE_ARG="--base-llh $BLAT,$BLON,$BH"; BASE_RTK="llh $BLAT $BLON $BH"; TRUTH_ARG="--truth-llh $TLAT,$TLON,$TH" ;;
  matrtklib_static)
    D=$SHARED/matrtklib_static
    ROVER=$D/rover.obs; BASE=$D/base.obs; NAV=$D/base.nav
    read -r BLAT BLON BH < "$D/base_position.txt" || true; read -r TLAT TLON TH < "$D/rover_position.txt" || true
    BASE_ARG="--base-llh $BLAT,$BLON,$BH"; BASE_RTK="llh $BLAT $BLON $BH"; TRUTH_ARG="--truth-llh $TLAT,$TLON,$TH" ;;
  cssrlib_2021078)
    D=$SHARED/cssrlib_2021078
    ROVER=$D/SEPT078M1.21O; BASE=$D/3034078M1.21O; NAV=$D/SEPT078M.21P
    BASE_ARG="--base-ecef=-3959400.631,3385704.533,3667523.111"; BASE_RTK="xyz -3959400.631 3385704.533 3667523.111"
    TRUTH_ARG="--truth-ecef=-3962108.673,3381309.574,3668678.638" ;;
  *) echo "compare_rtklib.sh: unknown dataset '$DATASET' (bundled, matrtklib_static, cssrlib_2021078)" >&2; exit 2 ;;
esac
[ -f "$ROVER" ] || { echo "compare_rtklib.sh: $ROVER missing (is ../shared/data present?)" >&2; exit 2; }
OUT=${OUT:-$(mktemp -d /tmp/ldrn_compare.XXXXXX)}
mkdir -p "$OUT"

# Median time of RUNS runs of a command, seconds: wall time, or with TIMING=cpu the process's CPU
# time (user + system, getrusage of the child), which a loaded machine disturbs less.
TIMING=${TIMING:-wall}
one_time() {
  if [ "$TIMING" = cpu ]; then
    # wait4: the rusage of this one child (RUSAGE_CHILDREN would count the interpreter's own helpers)
    python3 -c 'import os, shutil, sys
null = os.open(os.devnull, os.O_WRONLY)
fa = [(os.POSIX_SPAWN_DUP2, null, 1), (os.POSIX_SPAWN_DUP2, null, 2)]
pid = os.posix_spawn(shutil.which(sys.argv[1]), sys.argv[1:], os.environ, file_actions=fa)
_, _, ru = os.wait4(pid, 0)
print(ru.ru_utime + ru.ru_stime)' "$@"
  else
    local t0 t1
    t0=$(date +%s.%N); "$@" >/dev/null 2>&1; t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc -l
  fi
}
median_time() {
  local times=()
  for _ in $(seq "$RUNS"); do times+=("$(one_time "$@")"); done
  printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'
}

SOLS=(--solution "$OUT/ldrn.pos" --label ldrn_rover)
LDRN_CMD=(taskset -c 0 "$BIN/ldrn_rover" rtk --quiet --no-progress --rover "$ROVER" --base "$BASE" --nav "$NAV" $BASE_ARG
          --config "$CONFIG" ${SETS[@]+"${SETS[@]}"} --out "$OUT/ldrn.pos")
"${LDRN_CMD[@]}"
T_LDRN=$(median_time "${LDRN_CMD[@]}")

T_RTK=""
if command -v rnx2rtkp >/dev/null; then
  read -r PT P1 P2 P3 <<< "$BASE_RTK"
  cat > "$OUT/rtklib.conf" <<CONF
pos1-posmode       =kinematic
pos1-frequency     =l1+2
pos1-soltype       =forward
pos1-elmask        =15
pos1-snrmask_r     =off
pos1-snrmask_b     =off
pos1-dynamics      =off
pos1-ionoopt       =brdc
pos1-tropopt       =saas
pos1-sateph        =brdc
pos1-navsys        =11
pos2-armode        =continuous
pos2-arthres       =3
pos2-maxage        =30
out-solformat      =llh
out-outhead        =on
out-timesys        =gpst
out-timeform       =hms
out-timendec       =3
out-height         =ellipsoidal
ant2-postype       =$PT
ant2-pos1          =$P1
ant2-pos2          =$P2
ant2-pos3          =$P3
CONF
  RTK_CMD=(taskset -c 0 rnx2rtkp -k "$OUT/rtklib.conf" -o "$OUT/rtklib.pos" "$ROVER" "$BASE" "$NAV")
  "${RTK_CMD[@]}" >/dev/null 2>&1
  T_RTK=$(median_time "${RTK_CMD[@]}")
  SOLS+=(--solution "$OUT/rtklib.pos" --label rnx2rtkp)
else
  echo "note: rnx2rtkp not installed (Debian package rtklib): RTKLIB column skipped" >&2
fi

echo "dataset: $DATASET  ($ROVER vs $BASE)"
"$BIN/ldrn_eval" $TRUTH_ARG --schedule "$ROVER" "${SOLS[@]}" --json "$OUT/scores.json" ${PLOTS:+--plots "$OUT/plots"}
EPOCHS=$(grep -c '^>' "$ROVER" || true)
[ "$EPOCHS" -gt 0 ] || EPOCHS=$(python3 -c "import json;print(json.load(open('$OUT/scores.json'))[0]['epochs'])")
echo
printf '%-10s %8s %10s %12s\n' tool epochs "${TIMING}_s" epochs_per_s
printf '%-10s %8d %10.3f %12.0f\n' ldrn_rover "$EPOCHS" "$T_LDRN" "$(echo "$EPOCHS / $T_LDRN" | bc -l)"
if [ -n "$T_RTK" ]; then
  printf '%-10s %8d %10.3f %12.0f\n' rnx2rtkp "$EPOCHS" "$T_RTK" "$(echo "$EPOCHS / $T_RTK" | bc -l)"
  printf 'speed ratio ldrn_rover / rnx2rtkp: %.1fx (same input, one core each, median of %d runs, %s time)\n' \
    "$(echo "$T_RTK / $T_LDRN" | bc -l)" "$RUNS" "$TIMING"
fi
echo "outputs in $OUT"
