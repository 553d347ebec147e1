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
# Environment: SEEDS ("7 8 9"), RECEIVERS (the receivers of every seed, default "rover"; e.g.
# RECEIVERS=MAST STATIONS="" CONFIGS=station: the station rows from the station alone), STATIONS
# (MAST; first seed only), LENGTH (short), RATE (2.1e6), PREROLL (10),
# BIN (build/bin), NICE (5), EXTRA (--set k=v for every receiver run and the scoring, e.g. a
# candidate default), KEEP_IF=1 (keep the IF in IF_DIR, default OUT_DIR, and reuse it on the next
# run: the receivers alone re-run; about 1 GB per receiver and seed), CONFIGS (the receivers run on every
# IF, default "station"):
#   station                 no wipeoff, scalar fixed B_theta, L2C CM+CL (the station channel)
#   rover                   data wipeoff (LNAV predicted, SBAS observed: the simulator's transmitted
#                           symbols, --wipeoff-symbols), E1-B/CM own decisions, vector tracking,
#                           adaptive B_theta, L2C CM+CL, the assisted anchor, hot re-acquisition
#                           (Table 1 row 1)
#   rover_nowipe            as rover without wipeoff (row 2)
#   rover_scalar_adaptive   as rover, scalar channels (row 3)
#   rover_scalar_fixed      as rover, scalar channels with a fixed B_theta (row 4)
#   rover_l2cl              as rover, L2C on the CL pilot alone (G2L; row 5)
#   rover_nohc              as rover with the channels' half-cycle check off ([wipeoff]
#                           half_cycle_check = false): the before of that check, same receiver mode
#                           as rover, so never merged (MERGE_CONFIGS: the configs merged, default
#                           CONFIGS less rover_nohc)
# Each config gives one calibration (OUT_DIR/<config>/receiver_calibration.toml, rows keyed by the
# receiver mode its options describe); with several, merge_receiver_calibrations.py merges them
# into OUT_DIR/receiver_calibration.toml (measured rows win over theory rows of the same key).
# Writes OUT_DIR/receiver_calibration.toml, OUT_DIR/<config>/truth/{events,slips,noise_bins}.csv, the
# RINEX and receiver summaries. Cost measured (urban-core-drive short, 130 s of IF per receiver
# and band at 2.1 Msps): IF about 12 s user CPU per band, the receiver about 14 s per receiver
# and config (station channel). The IF is kept until every config has run on it.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SCEN=${1:-urban-core-drive}
OUT=${2:-$ROOT/out/calibrate_receiver}
SEEDS=${SEEDS:-7 8 9}
STATIONS=${STATIONS-MAST}  # STATIONS="" : the rover alone
RECEIVERS=${RECEIVERS:-rover}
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
CONFIGS=${CONFIGS:-station}
KEEP_IF=${KEEP_IF:-0}
IF_DIR=${IF_DIR:-$OUT}
sets=()
for e in ${EXTRA:-}; do sets+=(--set "$e"); done
mkdir -p "$OUT" "$IF_DIR"
# The rover configs date a re-acquired channel from the receiver's own clock fix, position and
# ephemerides at once ([assisted_anchor] enabled, docs/receiver.md "The assisted anchor"): the
# rover has the network's ephemerides and its own fix, as the paper's rover does, so it need not
# wait 6-15 s for the signal's telemetry (without wipeoff: LLI bit 1 until the telemetry gives the
# polarity). The station config keeps the default (off): a static reference station under open
# sky re-acquires rarely, and its rows must be the station receiver as the network runs it
# (deploy/network/config/station.toml leaves it off: telemetry-dated observations only, every
# Costas phase resolved before its first epoch).
# They also run hot re-acquisition ([reacquisition] enabled, docs/receiver.md "Hot re-acquisition"): on by
# default in the rover's receiver (rover::rover_receiver_defaults(), rover/live/live_config.hpp), off in the
# stations', so the rover rows measure the receiver the rover runs (without it the code lock p50 was ~7.8 s;
# with it the IF receiver recovers wiped C/A in 0-270 ms p50, docs/receiver.md "Hot re-acquisition, second pass").
ANCHOR='[assisted_anchor]\nenabled = true\n[reacquisition]\nenabled = true\n'
config_lines() {  # the receiver TOML lines of a config (after signals/channels/sbas_prns)
  case "$1" in
    station) ;;
    rover) printf "vector = true\n[channel]\ncarrier_adaptive = true\n[wipeoff]\nenabled = true\nown_decisions = true\n$ANCHOR";;
    rover_nowipe) printf "vector = true\n[channel]\ncarrier_adaptive = true\n$ANCHOR";;
    rover_scalar_adaptive) printf "[channel]\ncarrier_adaptive = true\n[wipeoff]\nenabled = true\nown_decisions = true\n$ANCHOR";;
    rover_scalar_fixed) printf "[wipeoff]\nenabled = true\nown_decisions = true\n$ANCHOR";;
    rover_l2cl) config_lines rover;;
    rover_nohc) printf "vector = true\n[channel]\ncarrier_adaptive = true\n[wipeoff]\nenabled = true\nown_decisions = true\nhalf_cycle_check = false\n$ANCHOR";;
    *) echo "calibrate_receiver.sh: unknown config $1" >&2; exit 2;;
  esac
}
config_signals() { [ "$1" = rover_l2cl ] && echo '"G1C", "E1X", "S1C", "G2L"' || echo '"G1C", "E1X", "S1C", "G2X"'; }
for c in $CONFIGS; do config_lines "$c" > /dev/null; mkdir -p "$OUT/$c"; done
declare -A RX_ARGS
MADE="ldrn_sim if $(basename "$SCEN_FILE" .toml) --length $LENGTH --from-s -$PREROLL --rate-hz $RATE --band L1|L2 (seeds $SEEDS; receivers $RECEIVERS"
first=1
for seed in $SEEDS; do
  SIM=$OUT/sim_$seed
  # for nav.rnx, and nav_symbols.txt (the symbols sent: the wipeoff configs' network)
  "$BIN/ldrn_sim" run "$SCEN_FILE" --length "$LENGTH" --seed "$seed" --receiver-model ideal --nav-symbols gps_l1ca,sbas_l1 \
    --out "$SIM" > /dev/null
  prns=$(awk '/END OF HEADER/{h=1; next} h && /^S[0-9][0-9] /{print 100 + substr($1, 2) + 0}' "$SIM/nav.rnx" | sort -un | paste -sd, -)
  for c in $CONFIGS; do
    { printf 'signals = [%s]\nchannels = 24\nsbas_prns = [%s]\n' "$(config_signals "$c")" "$prns"; config_lines "$c"; } \
      > "$OUT/$c/receiver.toml"
  done
  rxs=$RECEIVERS
  [ $first = 1 ] && rxs="$RECEIVERS $STATIONS"
  for rx in $rxs; do
    name=${rx}_$seed
    for band in L1 L2; do
      [ "$KEEP_IF" = 1 ] && [ -s "$IF_DIR/${name}_$band.sigmf-data" ] && continue
      nice -n "$NICE" "$BIN/ldrn_sim" if "$SCEN_FILE" --length "$LENGTH" --seed "$seed" --receiver "$rx" --band $band \
        --from-s "-$PREROLL" --rate-hz "$RATE" --out "$IF_DIR/${name}_$band" 2>> "$OUT/ifgen.log"
    done
    for c in $CONFIGS; do
      wo=()
      grep -q '^\[wipeoff\]' "$OUT/$c/receiver.toml" && wo=(--wipeoff-symbols "$SIM/nav_symbols.txt")
      /usr/bin/time -f "$c $name receiver: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_receiver" \
        --if "$IF_DIR/${name}_L1.sigmf-meta" --if "$IF_DIR/${name}_L2.sigmf-meta" --nav "$SIM/nav.rnx" --marker "${rx:0:4}" \
        --config "$OUT/$c/receiver.toml" "${sets[@]}" "${wo[@]}" --rinex "$OUT/$c/$name.obs" --json "$OUT/$c/$name.json" \
        2> "$OUT/$c/$name.receiver.log"
      tail -1 "$OUT/$c/$name.receiver.log"
      RX_ARGS[$c]="${RX_ARGS[$c]:-} --rx $rx:$seed=$OUT/$c/$name.obs"
    done
    [ "$KEEP_IF" = 1 ] || rm -f "$IF_DIR/${name}"_L?.sigmf-data
  done
  first=0
done
MADE="$MADE${STATIONS:+, $STATIONS with the first seed}) -> ldrn_receiver --nav NAV --config receiver.toml (24 channels"
for c in $CONFIGS; do
  # shellcheck disable=SC2086
  "$BIN/ldrn_receiver_truth" --scenario "$SCEN_FILE" --length "$LENGTH" ${RX_ARGS[$c]} --config "$OUT/$c/receiver.toml" "${sets[@]}" \
    --calibration-out "$OUT/$c/receiver_calibration.toml" --out-dir "$OUT/$c/truth" \
    --made-with "$MADE; config $c: $(tr '\n' ' ' < "$OUT/$c/receiver.toml" | sed 's/sbas_prns = \[[0-9,]*\] //')${EXTRA:+; --set $EXTRA}) -> ldrn_receiver_truth --scenario --calibration-out (deploy/experiments/calibrate_receiver.sh)"
done
MERGE_CONFIGS=${MERGE_CONFIGS:-$(for c in $CONFIGS; do [ "$c" = rover_nohc ] || echo "$c"; done)}
set -- $MERGE_CONFIGS
CONFIGS=$MERGE_CONFIGS
if [ $# = 1 ]; then
  cp "$OUT/$1/receiver_calibration.toml" "$OUT/receiver_calibration.toml"
else
  python3 "$ROOT/deploy/experiments/merge_receiver_calibrations.py" --out "$OUT/receiver_calibration.toml" \
    $(for c in $CONFIGS; do echo "$c=$OUT/$c/receiver_calibration.toml"; done)
fi
echo "calibration: $OUT/receiver_calibration.toml (commit as sim/data/receiver_calibration.toml after review)"
