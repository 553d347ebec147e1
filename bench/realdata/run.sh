#!/usr/bin/env bash
# The real-data bench (issue 11): every real rover/base pair in ../shared/data processed
# kinematic by `ldrn_rover rtk` (defaults, --profile paper, deploy/configs/rtklib_equivalent.toml,
# the defaults and the RTKLIB-equivalent config with ambiguity_mode = persistent: *_persist)
# and by Debian's rnx2rtkp in each of its ambiguity modes (the instantaneous / continuous /
# fix-and-hold confs under each data folder's rtklib/); each also single-frequency (`_L1`: L1 C/A,
# E1, SBAS L1; rnx2rtkp with pos1-frequency=l1), clean and under street-canyon blockage
# with outage bursts and cycle slips (ldrn_rinex_degrade, one drive per seed; both tools get the
# same degraded file). Everything is scored by ldrn_eval against the static truth over the
# ORIGINAL rover file's epochs (an epoch the degradation emptied counts as unfixed for all).
#
#   bench/realdata/run.sh [--out DIR] [--seeds "1 2 ..."] [--held-back] [--datasets "a b"] [--jobs N]
#                         [--set "key=value ..."] [--no-rtklib]
#
#   --out DIR       outputs (default: a new /tmp/ldrn_realdata.XXXXXX): results.md, results.csv, realdata.png,
#                   runs/<dataset>/<scenario>/ (solutions, degraded RINEX, degrade.json, eval.json)
#   --seeds LIST    blockage seeds (default: the tuning seeds below)
#   --held-back     also run the held-back seeds, reported in their own table section
#   --datasets LIST subset of: matrtklib_static cssrlib_2021078 rtklib_gsi_2005092
#   --jobs N        scenarios run in parallel (default 1: a shared machine)
#   --set LIST      extra `--set key=value` for every ldrn_rover run but ldrn_paper (space-separated), e.g. to compare a change
#   --no-rtklib     leave the rnx2rtkp runs out (while iterating on our engine; the table then has no RTKLIB rows)
#   --tools LIST    only these ldrn_rover configurations (default: all nine below), e.g. "ldrn_default ldrn_default_L1"
#
# HELD-BACK SEEDS: 9001-9005 are never used for tuning anything (engine options, thresholds,
# the blockage model's own parameters). Tune on the tuning seeds; look at the held-back section
# only to check a change, never to choose one. Changing this list invalidates the held-back claim.
# Needs build/bin/{ldrn_rover,ldrn_eval,ldrn_rinex_degrade} (BIN=...), rnx2rtkp, python3, gnuplot.
# Exit 77 (skip) when ../shared/data is absent.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
SHARED=${LDRN_SHARED_DATA:-$ROOT/../shared/data}
TUNING_SEEDS="1 2 3 4 5 6 7 8"
HELD_BACK_SEEDS="9001 9002 9003 9004 9005"
OUT=
SEEDS=$TUNING_SEEDS
HELD=0
DATASETS="matrtklib_static cssrlib_2021078 rtklib_gsi_2005092"
JOBS=1
EXTRA_SETS=
NO_RTKLIB=0
TOOLS="ldrn_default ldrn_paper ldrn_rtklib_cfg ldrn_persist ldrn_rtklib_cfg_persist ldrn_default_L1 ldrn_rtklib_cfg_L1 ldrn_persist_L1 ldrn_rtklib_cfg_persist_L1"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --held-back) HELD=1; shift ;;
    --datasets) DATASETS=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --set) EXTRA_SETS=$2; shift 2 ;;
    --no-rtklib) NO_RTKLIB=1; shift ;;
    --tools) TOOLS=$2; shift 2 ;;
    -h|--help) sed -n '2,29p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -d "$SHARED" ] || { echo "run.sh: $SHARED absent: no real data, bench skipped" >&2; exit 77; }
[ -n "$OUT" ] || OUT=$(mktemp -d /tmp/ldrn_realdata.XXXXXX)  # a shared machine: never a fixed path
for b in ldrn_rover ldrn_eval ldrn_rinex_degrade; do
  [ -x "$BIN/$b" ] || { echo "run.sh: $BIN/$b not built (cmake --build build --target $b)" >&2; exit 2; }
done
command -v rnx2rtkp >/dev/null || echo "run.sh: rnx2rtkp not installed: RTKLIB rows left out" >&2
mkdir -p "$OUT/runs"
T_START=$(date +%s)

# dataset -> rover base "nav..." base-arg truth-arg rx-arg (rx: the degradation's antenna position)
dataset_def() {
  case "$1" in
    matrtklib_static)
      local D=$SHARED/matrtklib_static BLAT BLON BH TLAT TLON TH
      read -r BLAT BLON BH < "$D/base_position.txt"; read -r TLAT TLON TH < "$D/rover_position.txt"
      ROVER=$D/rover.obs; BASE=$D/base.obs; NAVS=("$D/base.nav")
      BASE_ARG="--base-llh=$BLAT,$BLON,$BH"; TRUTH_ARG="--truth-llh=$TLAT,$TLON,$TH"; RX_ARG="--rx-llh=$TLAT,$TLON,$TH" ;;
    cssrlib_2021078)
      local D=$SHARED/cssrlib_2021078
      ROVER=$D/SEPT078M1.21O; BASE=$D/3034078M1.21O; NAVS=("$D/SEPT078M.21P")
      BASE_ARG="--base-ecef=-3959400.631,3385704.533,3667523.111"
      TRUTH_ARG="--truth-ecef=-3962108.673,3381309.574,3668678.638"; RX_ARG="--rx-ecef=-3962108.673,3381309.574,3668678.638" ;;
    rtklib_gsi_2005092)
      # No surveyed truth: the rover header's APPROX POSITION (RTKLIB's fixes sit ~0.17 m from it,
      # MANIFEST): d95 there measures the truth's error as much as the tools'.
      local D=$SHARED/rtklib_gsi_2005092
      ROVER=$D/07590920.05o; BASE=$D/30400920.05o; NAVS=("$D/07590920.05n" "$D/30400920.05n")
      BASE_ARG="--base-ecef=-3978242.4348,3382841.1715,3649902.7667"
      TRUTH_ARG="--truth-ecef=-3976219.5082,3382372.5671,3652512.9849"; RX_ARG="--rx-ecef=-3976219.5082,3382372.5671,3652512.9849" ;;
    *) echo "run.sh: unknown dataset $1" >&2; return 2 ;;
  esac
  CONFS=$D/rtklib
}

# One scenario: dataset, scenario name (clean | rewrite | seed number), section (clean|tuning|held_back).
run_scenario() {
  local ds=$1 sc=$2 section=$3
  dataset_def "$ds"
  local W=$OUT/runs/$ds/$sc R=$ROVER
  mkdir -p "$W"
  echo "$section" > "$W/section"
  case "$sc" in
    clean) ;;
    rewrite)  # the filter with everything off: shows the RINEX rewrite itself changes nothing
      "$BIN/ldrn_rinex_degrade" --obs "$ROVER" "${NAVS[@]/#/--nav=}" "$RX_ARG" --seed 0 --no-canyon --no-outages \
        --no-slips --out "$W/rover.obs" --report "$W/degrade.json" 2> "$W/degrade.log"
      R=$W/rover.obs ;;
    *)
      "$BIN/ldrn_rinex_degrade" --obs "$ROVER" "${NAVS[@]/#/--nav=}" "$RX_ARG" --seed "$sc" \
        --out "$W/rover.obs" --report "$W/degrade.json" 2> "$W/degrade.log"
      R=$W/rover.obs ;;
  esac
  local sols=()
  local RC=$ROOT/deploy/configs/rtklib_equivalent.toml
  # Dual-frequency as configured, and single-frequency (L1 only: GPS L1 C/A, Galileo E1, SBAS L1).
  local -A cfg=([ldrn_default]="" [ldrn_paper]="--profile paper" [ldrn_rtklib_cfg]="--config $RC"
                [ldrn_default_L1]="--set use_gps_l2c=false --set use_gps_l2w=false --set use_galileo_e5b=false"
                [ldrn_rtklib_cfg_L1]="--config $RC --set use_gps_l2w=false --set use_galileo_e5b=false")
  # The same with ambiguities carried across epochs (ambiguity_mode = persistent, issue 11).
  local P="--set ambiguity_mode=persistent"
  cfg+=([ldrn_persist]="$P" [ldrn_rtklib_cfg_persist]="--config $RC $P"
        [ldrn_persist_L1]="--set use_gps_l2c=false --set use_gps_l2w=false --set use_galileo_e5b=false $P"
        [ldrn_rtklib_cfg_persist_L1]="--config $RC --set use_gps_l2w=false --set use_galileo_e5b=false $P")
  # The epoch mode with the persistent engine's confirmed fixes (ambiguity_mode = confirmed; --tools only).
  local C="--set ambiguity_mode=confirmed"
  cfg+=([ldrn_confirmed]="$C" [ldrn_confirmed_L1]="--set use_gps_l2c=false --set use_gps_l2w=false --set use_galileo_e5b=false $C")
  local extra=()
  for kv in $EXTRA_SETS; do extra+=(--set "$kv"); done
  for tool in $TOOLS; do
    local ex=("${extra[@]}"); [ "$tool" = ldrn_paper ] && ex=()  # the paper's engine stays the paper's
    # shellcheck disable=SC2086
    "$BIN/ldrn_rover" rtk --quiet --no-progress ${cfg[$tool]} "${ex[@]}" --rover "$R" --base "$BASE" "${NAVS[@]/#/--nav=}" \
      "$BASE_ARG" --out "$W/$tool.pos" 2>> "$W/tools.log" || echo "$tool exit $?" >> "$W/tools.log"
    sols+=(--solution "$W/$tool.pos" --label "$tool")
  done
  if [ "$NO_RTKLIB" = 0 ] && command -v rnx2rtkp >/dev/null; then
    for mode in instantaneous continuous fix-and-hold; do
      local conf=$CONFS/kin_$mode.conf
      [ -f "$conf" ] || continue
      rnx2rtkp -k "$conf" -o "$W/rnx2rtkp_$mode.pos" "$R" "$BASE" "${NAVS[@]}" > /dev/null 2>> "$W/rnx2rtkp.log" || true
      sols+=(--solution "$W/rnx2rtkp_$mode.pos" --label "rnx2rtkp_$mode")
      sed 's/^pos1-frequency *=.*/pos1-frequency     =l1/' "$conf" > "$W/kin_${mode}_L1.conf"
      rnx2rtkp -k "$W/kin_${mode}_L1.conf" -o "$W/rnx2rtkp_${mode}_L1.pos" "$R" "$BASE" "${NAVS[@]}" > /dev/null \
        2>> "$W/rnx2rtkp.log" || true
      sols+=(--solution "$W/rnx2rtkp_${mode}_L1.pos" --label "rnx2rtkp_${mode}_L1")
    done
  fi
  "$BIN/ldrn_eval" "$TRUTH_ARG" --schedule "$ROVER" "${sols[@]}" --json "$W/eval.json" > "$W/eval.txt" 2>> "$W/eval.log"
  echo "  $ds $sc ($section): $(tail -n +2 "$W/eval.txt" | awk '{printf "%s %s%% ", $1, $4}')"
}
export -f run_scenario dataset_def
export OUT BIN ROOT SHARED EXTRA_SETS NO_RTKLIB TOOLS

echo "real-data bench -> $OUT"
echo "datasets: $DATASETS"
echo "tuning seeds: $SEEDS"
[ $HELD = 1 ] && echo "held-back seeds: $HELD_BACK_SEEDS (never used for tuning)"
[ -n "$EXTRA_SETS" ] && echo "every ldrn_rover run with: $EXTRA_SETS"
LIST=$OUT/scenarios.txt; : > "$LIST"
for ds in $DATASETS; do
  echo "$ds clean clean" >> "$LIST"; echo "$ds rewrite clean" >> "$LIST"
  for s in $SEEDS; do echo "$ds $s tuning" >> "$LIST"; done
  if [ $HELD = 1 ]; then for s in $HELD_BACK_SEEDS; do echo "$ds $s held_back" >> "$LIST"; done; fi
done
rm -rf "${OUT:?}/runs"; mkdir -p "$OUT/runs"
xargs -P "$JOBS" -L 1 bash -c 'run_scenario "$0" "$1" "$2"' < "$LIST"
T_END=$(date +%s)
HB=(); [ $HELD = 1 ] && HB=(--held-back-seeds "$HELD_BACK_SEEDS")
python3 "$ROOT/bench/realdata/table.py" "$OUT" --runtime-s $((T_END - T_START)) --seeds "$SEEDS" "${HB[@]}"
echo "bench wall time: $((T_END - T_START)) s; table: $OUT/results.md, $OUT/results.csv, $OUT/realdata.png"
