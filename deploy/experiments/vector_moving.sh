#!/usr/bin/env bash
# Issue 10: hybrid vector tracking against the scalar loops on a moving rover's IF, scored
# against the scenario's truth (carrier-phase noise and slips per family; docs/receiver.md
# "Vector tracking on a moving rover").
#
#   deploy/experiments/vector_moving.sh [SCENARIO] [OUT_DIR]
#
# `ldrn_sim run` (nav file, the transmitted symbols), `ldrn_sim if SCENARIO --receiver rover`
# L1 and L2 (PREROLL s before the start, IF_SECONDS long (default: to the end), RATE Hz; kept in
# OUT_DIR for REUSE_IF=1), then `ldrn_receiver` as the Table-1 rover (data wipeoff from the
# simulator's symbols, own decisions, G1C E1X S1C G2X, 24 channels) in every config of CONFIGS:
#   vector   vector = true, adaptive B_theta (Table 1 row 1)
#   scalar   scalar channels, adaptive B_theta (row 3)
# plus EXTRA (--set k=v for every run; VEXTRA for the vector runs only), then
# `ldrn_receiver_truth --scenario --rx rover:SEED=RINEX` on each (phase/code σ per C/N0 bin,
# unflagged slips per family: tools/receiver_truth/scenario_calibration.hpp).
# Environment: SEED (7), LENGTH (short), RATE (2.1e6), PREROLL (10), IF_SECONDS, CONFIGS
# ("vector scalar"), EXTRA, VEXTRA, TAG (a suffix of the config's directory), REUSE_IF=1,
# BIN (build/bin), NICE (5).
# Writes OUT_DIR/<config><TAG>/{receiver.toml,rover.obs,rover.json,summary.txt,truth/}.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SCEN=${1:-urban-core-drive}
OUT=${2:-$ROOT/out/vector_moving}
SEED=${SEED:-7}
LENGTH=${LENGTH:-short}
RATE=${RATE:-2.1e6}
PREROLL=${PREROLL:-10}
BIN=${BIN:-$ROOT/build/bin}
NICE=${NICE:-5}
CONFIGS=${CONFIGS:-vector scalar}
TAG=${TAG:-}
for b in ldrn_sim ldrn_receiver ldrn_receiver_truth; do
  [ -x "$BIN/$b" ] || { echo "vector_moving.sh: $BIN/$b not built" >&2; exit 2; }
done
SCEN_FILE=$SCEN
[ -f "$SCEN_FILE" ] || SCEN_FILE=$ROOT/sim/scenarios/$SCEN.toml
mkdir -p "$OUT"
SIM=$OUT/sim
secs=()
[ -n "${IF_SECONDS:-}" ] && secs=(--seconds "$IF_SECONDS")
if [ "${REUSE_IF:-0}" != 1 ] || [ ! -f "$OUT/rover_L2.sigmf-data" ]; then
  "$BIN/ldrn_sim" run "$SCEN_FILE" --length "$LENGTH" --seed "$SEED" --receiver-model ideal --nav-symbols gps_l1ca,sbas_l1 \
    --out "$SIM" > /dev/null
  for band in L1 L2; do
    /usr/bin/time -f "ldrn_sim if $band: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_sim" if "$SCEN_FILE" \
      --length "$LENGTH" --seed "$SEED" --receiver rover --band $band --from-s "-$PREROLL" "${secs[@]}" \
      --rate-hz "$RATE" --out "$OUT/rover_$band" 2>> "$OUT/ifgen.log"
  done
fi
prns=$(awk '/END OF HEADER/{h=1; next} h && /^S[0-9][0-9] /{print 100 + substr($1, 2) + 0}' "$SIM/nav.rnx" | sort -un | paste -sd, -)
for cfg in $CONFIGS; do
  dir=$OUT/$cfg$TAG
  mkdir -p "$dir"
  {
    printf 'signals = ["G1C", "E1X", "S1C", "G2X"]\nchannels = 24\nsbas_prns = [%s]\n' "$prns"
    [ "$cfg" = vector ] && printf 'vector = true\n'
    printf '[channel]\ncarrier_adaptive = true\n[wipeoff]\nenabled = true\nown_decisions = true\n'
  } > "$dir/receiver.toml"
  sets=()
  for e in ${EXTRA:-}; do sets+=(--set "$e"); done
  [ "$cfg" = vector ] && for e in ${VEXTRA:-}; do sets+=(--set "$e"); done
  /usr/bin/time -f "$cfg$TAG receiver: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_receiver" \
    --if "$OUT/rover_L1.sigmf-meta" --if "$OUT/rover_L2.sigmf-meta" --nav "$SIM/nav.rnx" --marker ROVR \
    --config "$dir/receiver.toml" "${sets[@]}" --wipeoff-symbols "$SIM/nav_symbols.txt" \
    --rinex "$dir/rover.obs" --json "$dir/rover.json" 2> "$dir/receiver.log"
  tail -1 "$dir/receiver.log"
  "$BIN/ldrn_receiver_truth" --scenario "$SCEN_FILE" --length "$LENGTH" --rx "rover:$SEED=$dir/rover.obs" \
    --config "$dir/receiver.toml" "${sets[@]}" --calibration-out "$dir/receiver_calibration.toml" --out-dir "$dir/truth" \
    --made-with "deploy/experiments/vector_moving.sh $SCEN seed $SEED $cfg$TAG ${EXTRA:-} ${VEXTRA:-}" > "$dir/summary.txt"
  echo "== $cfg$TAG (${EXTRA:-} ${VEXTRA:-})"
  cat "$dir/summary.txt"
done
