#!/usr/bin/env bash
# Issue 10: the Costas false-lock detector (docs/receiver.md "Costas false frequency lock") before
# and after, on the scenario's own IF: unflagged phase jumps per family (SBAS first) against the
# scenario's truth, and the corrections the receiver counted.
#
#   deploy/experiments/sbas_false_lock.sh [SCENARIO] [OUT_DIR]
#
# For each seed of SEEDS: `ldrn_sim run` (nav file, transmitted symbols), then for each receiver
# of RXS (rover; a station id such as MAST: open sky) `ldrn_sim if` L1 (PREROLL s pre-roll, to the
# end, RATE Hz), and `ldrn_receiver` (G1C E1X S1C, 24 channels, the nav file as assistance) in
# every config of CONFIGS, each with `--set channel.false_lock=false` (before) and `=true`
# (after):
#   station   no wipeoff, scalar fixed B_theta (the station channel)
#   rover     data wipeoff (the simulator's symbols), own decisions, vector, adaptive B_theta, the
#             assisted anchor (Table 1 row 1)
# then `ldrn_receiver_truth --scenario --rx RX:SEED=RINEX` per run (slips.csv: every step above
# 1/4 cycle between consecutive epochs of an arc, with its LLI). The IF is deleted after its runs.
# Environment: SEEDS ("7 8"), RXS ("rover MAST"), CONFIGS ("station rover"), LENGTH (short),
# RATE (2.1e6), PREROLL (10), BIN (build/bin), SIM_BIN (BIN: ldrn_sim, ldrn_receiver_truth), NICE (5).
# Writes OUT_DIR/<rx>_<seed>/<config>_<off|on>/{rx.obs,rx.json,truth/} and OUT_DIR/summary.csv:
#   rx,seed,config,detector,false_locks,sbas_jumps,sbas_unflagged,sbas_unflagged_ge45,ca_unflagged,e1_unflagged,
#   sbas_alias_epochs,sbas_jump_epochs
# (a run of jumps of one signal, epochs 0.2 s apart, counts once; unflagged: LLI bit 0 clear on its
# first jump; sbas_alias_epochs: SBAS jumps of 49-51 cycles, 250 Hz over 0.2 s; sbas_jump_epochs:
# every SBAS jump).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SCEN=${1:-urban-core-drive}
OUT=${2:-$ROOT/out/sbas_false_lock}
SEEDS=${SEEDS:-7 8}
RXS=${RXS:-rover MAST}
CONFIGS=${CONFIGS:-station rover}
LENGTH=${LENGTH:-short}
RATE=${RATE:-2.1e6}
PREROLL=${PREROLL:-10}
BIN=${BIN:-$ROOT/build/bin}
SIM_BIN=${SIM_BIN:-$BIN}
NICE=${NICE:-5}
[ -x "$BIN/ldrn_receiver" ] || { echo "sbas_false_lock.sh: $BIN/ldrn_receiver not built" >&2; exit 2; }
for b in ldrn_sim ldrn_receiver_truth; do
  [ -x "$SIM_BIN/$b" ] || { echo "sbas_false_lock.sh: $SIM_BIN/$b not built" >&2; exit 2; }
done
SCEN_FILE=$SCEN
[ -f "$SCEN_FILE" ] || SCEN_FILE=$ROOT/sim/scenarios/$SCEN.toml
mkdir -p "$OUT"
SUMMARY=$OUT/summary.csv
[ -f "$SUMMARY" ] || echo "rx,seed,config,detector,false_locks,sbas_jumps,sbas_unflagged,sbas_unflagged_ge45,ca_unflagged,e1_unflagged,sbas_alias_epochs,sbas_jump_epochs" > "$SUMMARY"
config_lines() {
  case "$1" in
    station) ;;
    rover) printf 'vector = true\n[channel]\ncarrier_adaptive = true\n[wipeoff]\nenabled = true\nown_decisions = true\n[assisted_anchor]\nenabled = true\n';;
    *) echo "sbas_false_lock.sh: unknown config $1" >&2; exit 2;;
  esac
}
# Unflagged jump runs of a family in slips.csv (receiver,sat,signal,t_s,step_cyc,cn0_true_dbhz,lli):
# consecutive rows of one signal 0.2 s apart are one run; a run is unflagged when its first row's
# LLI bit 0 is clear.
count() {  # slips.csv sat-prefix signal [min_cn0]
  awk -F, -v p="$2" -v s="$3" -v m="${4:-0}" 'NR > 1 && substr($2, 1, 1) == p && $3 == s {
      key = $2 ":" $3; t = $4 + 0
      if (!(key in last) || t - last[key] > 0.25) { if ($6 + 0 >= m && int($7) % 2 == 0) n++ }
      last[key] = t }
    END { printf "%d", n + 0 }' "$1"
}
epochs() {  # slips.csv: SBAS jumps of 49-51 cycles, and all SBAS jumps
  awk -F, 'NR > 1 && substr($2, 1, 1) == "S" { s = $5 < 0 ? -$5 : $5; a += (s > 49 && s < 51); n++ }
    END { printf "%d,%d", a + 0, n + 0 }' "$1"
}
runs() { awk -F, -v p="$2" 'NR > 1 && substr($2, 1, 1) == p { key = $2 ":" $3; t = $4 + 0
      if (!(key in last) || t - last[key] > 0.25) n++; last[key] = t } END { printf "%d", n + 0 }' "$1"; }
for seed in $SEEDS; do
  SIM=$OUT/sim_$seed
  "$SIM_BIN/ldrn_sim" run "$SCEN_FILE" --length "$LENGTH" --seed "$seed" --receiver-model ideal --nav-symbols gps_l1ca,sbas_l1 \
    --out "$SIM" > /dev/null
  prns=$(awk '/END OF HEADER/{h=1; next} h && /^S[0-9][0-9] /{print 100 + substr($1, 2) + 0}' "$SIM/nav.rnx" | sort -un | paste -sd, -)
  for rx in $RXS; do
    D=$OUT/${rx}_$seed
    mkdir -p "$D"
    IF=$D/if_L1
    /usr/bin/time -f "ldrn_sim if $rx seed $seed L1: %U s user, %e s wall" nice -n "$NICE" "$SIM_BIN/ldrn_sim" if "$SCEN_FILE" \
      --length "$LENGTH" --seed "$seed" --receiver "$rx" --band L1 --from-s "-$PREROLL" --rate-hz "$RATE" --out "$IF" 2>> "$OUT/ifgen.log"
    tail -1 "$OUT/ifgen.log"
    for c in $CONFIGS; do
      for det in off on; do
        R=$D/${c}_$det
        mkdir -p "$R"
        { printf 'signals = ["G1C", "E1X", "S1C"]\nchannels = 24\nsbas_prns = [%s]\n' "$prns"; config_lines "$c"; } > "$R/receiver.toml"
        wo=()
        [ "$c" = rover ] && wo=(--wipeoff-symbols "$SIM/nav_symbols.txt")
        fl=false
        [ $det = on ] && fl=true
        /usr/bin/time -f "$rx $seed $c false_lock=$fl: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_receiver" \
          --if "$IF.sigmf-meta" --nav "$SIM/nav.rnx" --marker "${rx:0:4}" --config "$R/receiver.toml" "${wo[@]}" \
          --set channel.false_lock=$fl --rinex "$R/rx.obs" --json "$R/rx.json" 2> "$R/receiver.log"
        tail -1 "$R/receiver.log"
        "$SIM_BIN/ldrn_receiver_truth" --scenario "$SCEN_FILE" --length "$LENGTH" --rx "$rx:$seed=$R/rx.obs" \
          --config "$R/receiver.toml" --calibration-out "$R/calibration.toml" --out-dir "$R/truth" > "$R/truth.log" 2>&1 || true
        S=$R/truth/slips.csv
        fls=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get('false_locks', {}).get('corrected', 0))" "$R/rx.json")
        echo "$rx,$seed,$c,$det,$fls,$(runs "$S" S),$(count "$S" S 1C),$(count "$S" S 1C 45),$(count "$S" G 1C),$(count "$S" E 1X),$(epochs "$S")" | tee -a "$SUMMARY"
      done
    done
    rm -f "$IF.sigmf-data"
  done
done
