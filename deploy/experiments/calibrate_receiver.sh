#!/usr/bin/env bash
# The receiver calibration of the observation-level simulator (issue 10): the IF receiver on the
# scenario's own IF, scored against the scenario's truth, written as the file `ldrn_sim run`
# draws its receiver from (sim/receiver_model/receiver_calibration.hpp).
#
#   deploy/experiments/calibrate_receiver.sh [SCENARIO] [OUT_DIR]
#
# For each seed of SEEDS: `ldrn_sim run` (the nav file), then for the rover (every seed) and the
# STATIONS (first seed only): `ldrn_sim if` L1 and L2 (PREROLL s before the start to the end,
# RATE Hz, ci8) -> `ldrn_receiver` (station channel: no wipeoff; the nav file as assistance; no
# known position) -> RINEX; then `ldrn_receiver_truth --scenario ... --calibration-out` on all of
# them. The IF is deleted after each receiver run (about 4 MB/s per band).
# Environment: SEEDS ("7 8 9"), STATIONS (MAST), LENGTH (short), RATE (2.1e6), PREROLL (10),
# BIN (build/bin), NICE (5).
# Writes OUT_DIR/receiver_calibration.toml, OUT_DIR/truth/{events,slips,noise_bins}.csv, the
# RINEX and receiver summaries. Cost measured (urban-core-drive short, 130 s of IF per receiver
# and band at 2.1 Msps): IF about 12 s user CPU per band, the receiver about 14 s per receiver.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SCEN=${1:-urban-core-drive}
OUT=${2:-$ROOT/out/calibrate_receiver}
SEEDS=${SEEDS:-7 8 9}
STATIONS=${STATIONS:-MAST}
LENGTH=${LENGTH:-short}
RATE=${RATE:-2.1e6}
PREROLL=${PREROLL:-10}
BIN=${BIN:-$ROOT/build/bin}
NICE=${NICE:-5}
for b in ldrn_sim ldrn_receiver ldrn_receiver_truth; do
  [ -x "$BIN/$b" ] || { echo "calibrate_receiver.sh: $BIN/$b not built (cmake --build build --target ldrn_sim_app ldrn_receiver ldrn_receiver_truth)" >&2; exit 2; }
done
SCEN_FILE=$SCEN
[ -f "$SCEN_FILE" ] || SCEN_FILE=$ROOT/sim/scenarios/$SCEN.toml
mkdir -p "$OUT"
RX_ARGS=()
MADE="ldrn_sim if $(basename "$SCEN_FILE" .toml) --length $LENGTH --from-s -$PREROLL --rate-hz $RATE --band L1|L2 (seeds $SEEDS; receivers rover"
first=1
for seed in $SEEDS; do
  SIM=$OUT/sim_$seed
  "$BIN/ldrn_sim" run "$SCEN_FILE" --length "$LENGTH" --seed "$seed" --receiver-model ideal --out "$SIM" > /dev/null  # for nav.rnx
  prns=$(awk '/END OF HEADER/{h=1; next} h && /^S[0-9][0-9] /{print 100 + substr($1, 2) + 0}' "$SIM/nav.rnx" | sort -un | paste -sd, -)
  printf 'signals = ["G1C", "E1X", "S1C", "G2X"]\nchannels = 24\nsbas_prns = [%s]\n' "$prns" > "$OUT/receiver.toml"
  rxs=rover
  [ $first = 1 ] && rxs="rover $STATIONS"
  for rx in $rxs; do
    name=${rx}_$seed
    for band in L1 L2; do
      nice -n "$NICE" "$BIN/ldrn_sim" if "$SCEN_FILE" --length "$LENGTH" --seed "$seed" --receiver "$rx" --band $band \
        --from-s "-$PREROLL" --rate-hz "$RATE" --out "$OUT/${name}_$band" 2>> "$OUT/ifgen.log"
    done
    /usr/bin/time -f "$name receiver: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_receiver" \
      --if "$OUT/${name}_L1.sigmf-meta" --if "$OUT/${name}_L2.sigmf-meta" --nav "$SIM/nav.rnx" --marker "${rx:0:4}" \
      --config "$OUT/receiver.toml" --rinex "$OUT/$name.obs" --json "$OUT/$name.json" 2> "$OUT/$name.receiver.log"
    tail -1 "$OUT/$name.receiver.log"
    rm -f "$OUT/${name}"_L?.sigmf-data
    RX_ARGS+=(--rx "$rx:$seed=$OUT/$name.obs")
  done
  first=0
done
MADE="$MADE, $STATIONS with the first seed) -> ldrn_receiver --nav NAV --config receiver.toml (signals G1C E1X S1C G2X, 24 channels) -> ldrn_receiver_truth --scenario --calibration-out (deploy/experiments/calibrate_receiver.sh)"
"$BIN/ldrn_receiver_truth" --scenario "$SCEN_FILE" --length "$LENGTH" "${RX_ARGS[@]}" --config "$OUT/receiver.toml" \
  --calibration-out "$OUT/receiver_calibration.toml" --out-dir "$OUT/truth" --made-with "$MADE"
echo "calibration: $OUT/receiver_calibration.toml (commit as sim/data/receiver_calibration.toml after review)"
