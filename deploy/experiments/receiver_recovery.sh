#!/usr/bin/env bash
# Issue 10, Shows 1 and 2: phase-lock recovery after blockages and carrier-phase slips of the IF
# receiver on a scenario's rover, against the simulator's own visibility and carrier-phase truth.
#
#   deploy/experiments/receiver_recovery.sh [SCENARIO] [OUT_DIR]
#
# `ldrn_sim run` (the nav file), `ldrn_sim if SCENARIO --receiver rover --band L1` (FROM_S s from
# the scenario start, SECONDS long, RATE Hz ci8; its BASE.navsym.txt holds the symbols the
# simulator transmitted), then `ldrn_receiver` as a rover (no known position: SPP clock; the nav
# file as assistance; signals SIGNALS) in every configuration of CONFIGS:
#   {wipe,nowipe}_{vector,scalar}_{adaptive,fixed}
#     wipe      data wipeoff: the simulator's symbols as the network supplies them
#               (--wipeoff-symbols: GPS LNAV predicted, SBAS observed SBAS_LATENCY s after the
#               network got them, the receiver's SBAS lag 0.1 s; E1 own decisions)
#     vector    hybrid vector tracking (the carrier loops closed around the central estimator's f̄_D)
#     adaptive  the three-tier B_θ (open loop below γ0)
# plus EXTRA (--set k=v for every run: a receiver change under test), each writing a channel
# trace every 10 ms (--trace), scored by `ldrn_receiver_truth --trace` (phase_recovery.hpp):
#   Show 1: per return of a signal's direct path after ≥ 50 ms without it, the time to full-cycle
#           lock (s_θ ≥ LOCK_MIN with the half cycle resolved, the replica within ¼ cycle of the
#           true carrier's full cycle, holding 100 ms), per family;
#   Show 2: unflagged cycle slips, half-cycle slips and quarter jumps in lock, jumps across
#           outages (the phase back elsewhere after a bridged blockage), and half-cycle errors
#           (claimed lock on the wrong half), per hour of claimed lock, against the true carrier phase.
# Environment: SEED (7), LENGTH (short), FROM_S (-12: pre-roll, the rover standing at its start),
# IF_SECONDS (50), RATE (2.1e6), SIGNALS (G1C,E1X,S1C), CONFIGS (all 8), EXTRA, LOCK_MIN (0.5),
# SBAS_LATENCY (0.05), REUSE_IF=1, KEEP_TRACE=1 (keep the traces), BIN (build/bin), NICE (5).
# Writes OUT_DIR/recovery.csv (every config × family), OUT_DIR/events.csv (every return),
# OUT_DIR/slips.csv, OUT_DIR/recovery.md (the table), OUT_DIR/recovery_hist.png (gnuplot:
# recovery time of GPS L1 C/A, wiped against not, per tracking mode), OUT_DIR/recovery_hist_families.png
# and recovery_families.md (recovery_hist.py: every family, every configuration).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SCEN=${1:-urban-core-drive}
OUT=${2:-$ROOT/out/receiver_recovery}
SEED=${SEED:-7}
LENGTH=${LENGTH:-short}
FROM_S=${FROM_S:--12}
SECONDS_IF=${IF_SECONDS:-50}
RATE=${RATE:-2.1e6}
SIGNALS=${SIGNALS:-G1C,E1X,S1C}
LOCK_MIN=${LOCK_MIN:-0.5}
SBAS_LATENCY=${SBAS_LATENCY:-0.05}
BIN=${BIN:-$ROOT/build/bin}
NICE=${NICE:-5}
CONFIGS=${CONFIGS:-"wipe_vector_adaptive nowipe_vector_adaptive wipe_scalar_adaptive nowipe_scalar_adaptive wipe_vector_fixed nowipe_vector_fixed wipe_scalar_fixed nowipe_scalar_fixed"}
for b in ldrn_sim ldrn_receiver ldrn_receiver_truth; do
  [ -x "$BIN/$b" ] || { echo "receiver_recovery.sh: $BIN/$b not built (cmake --build build --target ldrn_sim_app ldrn_receiver ldrn_receiver_truth)" >&2; exit 2; }
done
SCEN_FILE=$SCEN
[ -f "$SCEN_FILE" ] || SCEN_FILE=$ROOT/sim/scenarios/$SCEN.toml
mkdir -p "$OUT"
SIM=$OUT/sim
if [ "${REUSE_IF:-0}" != 1 ] || [ ! -f "$OUT/rover_L1.sigmf-data" ]; then
  "$BIN/ldrn_sim" run "$SCEN_FILE" --length "$LENGTH" --seed "$SEED" --receiver-model ideal --out "$SIM" > /dev/null
  /usr/bin/time -f "ldrn_sim if: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_sim" if "$SCEN_FILE" --length "$LENGTH" \
    --seed "$SEED" --receiver rover --band L1 --signals "$SIGNALS" --from-s "$FROM_S" --seconds "$SECONDS_IF" \
    --rate-hz "$RATE" --out "$OUT/rover_L1" 2> "$OUT/ifgen.log"
fi
prns=$(awk '/END OF HEADER/{h=1; next} h && /^S[0-9][0-9] /{print 100 + substr($1, 2) + 0}' "$SIM/nav.rnx" | sort -un | paste -sd, -)
sigs=$(echo "$SIGNALS" | sed 's/\([A-Z0-9]*\)/"\1"/g')
printf 'signals = [%s]\nchannels = 24\nsbas_prns = [%s]\n' "$sigs" "$prns" > "$OUT/receiver.toml"
: > "$OUT/recovery.csv.tmp"
: > "$OUT/events.csv.tmp"
: > "$OUT/slips.csv.tmp"
for cfg in $CONFIGS; do
  sets=()
  wipe=()
  case $cfg in
    wipe_*) sets+=(--set wipeoff.enabled=true --set wipeoff.own_decisions=true)
            wipe=(--wipeoff-symbols "$OUT/rover_L1.navsym.txt" --wipeoff-sbas-latency-s "$SBAS_LATENCY") ;;
  esac
  case $cfg in *_vector_*) sets+=(--set vector=true) ;; esac
  case $cfg in *_adaptive) sets+=(--set channel.carrier_adaptive=true) ;; esac
  for e in ${EXTRA:-}; do sets+=(--set "$e"); done
  /usr/bin/time -f "$cfg receiver: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_receiver" \
    --if "$OUT/rover_L1.sigmf-meta" --nav "$SIM/nav.rnx" --marker ROVR --config "$OUT/receiver.toml" "${sets[@]}" "${wipe[@]}" \
    --trace "$OUT/$cfg.trace.csv" --rinex "$OUT/$cfg.obs" --json "$OUT/$cfg.json" 2> "$OUT/$cfg.log"
  tail -1 "$OUT/$cfg.log"
  mkdir -p "$OUT/$cfg"
  "$BIN/ldrn_receiver_truth" --trace "$OUT/$cfg.trace.csv" --scenario "$SCEN_FILE" --length "$LENGTH" --rx "rover:$SEED" \
    --label "$cfg" --lock-min "$LOCK_MIN" --out-dir "$OUT/$cfg" | tail -n +2
  tail -n +2 "$OUT/$cfg/recovery_summary.csv" >> "$OUT/recovery.csv.tmp"
  tail -n +2 "$OUT/$cfg/recovery_events.csv" >> "$OUT/events.csv.tmp"
  tail -n +2 "$OUT/$cfg/slips.csv" >> "$OUT/slips.csv.tmp"
  [ "${KEEP_TRACE:-0}" = 1 ] || rm -f "$OUT/$cfg.trace.csv"  # about 10 MB a minute; the scores are kept
done
first=$(echo "$CONFIGS" | awk '{print $1}')
{ head -1 "$OUT/$first/recovery_summary.csv"; cat "$OUT/recovery.csv.tmp"; } > "$OUT/recovery.csv"
{ head -1 "$OUT/$first/recovery_events.csv"; cat "$OUT/events.csv.tmp"; } > "$OUT/events.csv"
{ head -1 "$OUT/$first/slips.csv"; cat "$OUT/slips.csv.tmp"; } > "$OUT/slips.csv"
rm -f "$OUT"/*.csv.tmp
python3 - "$OUT" > "$OUT/recovery.md" << 'PY'
import csv, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(f'{out}/recovery.csv')))
print('| config | family | returns | recovered | censored | kept channel | p50 ms | p90 ms | max ms | p50 kept / re-acquired ms | hours of lock | in lock: cycle slips | half-cycle slips | quarter jumps | jumps across outages | half-cycle errors | slips in lock /h | half-cycle errors /h |')
print('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|')
for r in rows:
    print(f"| {r['label']} | {r['family']} | {r['returns']} | {r['recovered']} | {r['censored']} | {r['kept']} | {r['recovery_p50_ms']} | "
          f"{r['recovery_p90_ms']} | {r['recovery_max_ms']} | {r['kept_p50_ms'] or '—'} / {r['reacquired_p50_ms'] or '—'} | "
          f"{float(r['exposure_h']):.3f} | {r['cycle_slips']} | {r['half_cycle_slips']} | {r['quarter_jumps']} | {r['outage_jumps']} | "
          f"{r['half_cycle_errors']} | {r['slips_per_h']} | {r['half_cycle_errors_per_h']} |")
# Histogram input: GPS L1 C/A recovery times in bins widening with the time (the last: never
# within the return's visibility run, censored).
ev = list(csv.DictReader(open(f'{out}/events.csv')))
labels = sorted({e['label'] for e in ev})
edges = [0, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 1e8]
names = ['<50ms', '50-100ms', '0.1-0.2s', '0.2-0.5s', '0.5-1s', '1-2s', '2-5s', '5-10s', '10-20s', '>20s', 'never']
with open(f'{out}/hist.dat', 'w') as f:
    f.write('bin ' + ' '.join(labels) + '\n')
    for i, name in enumerate(names):
        counts = []
        for l in labels:
            n = 0
            for e in ev:
                if e['label'] != l or e['family'] != 'gps_l1ca':
                    continue
                if not e['recovery_s']:
                    n += name == 'never'
                elif name != 'never':
                    t = float(e['recovery_s'])
                    n += edges[i] <= t < edges[i + 1]
            counts.append(str(n))
        f.write(name + ' ' + ' '.join(counts) + '\n')
with open(f'{out}/hist_labels.txt', 'w') as f:
    f.write(' '.join(labels) + '\n')
PY
cat "$OUT/recovery.md"
if command -v gnuplot > /dev/null && [ -s "$OUT/hist_labels.txt" ] && [ -n "$(tr -d " \n" < "$OUT/hist_labels.txt")" ]; then
  labels=$(cat "$OUT/hist_labels.txt")
  n=$(wc -w < "$OUT/hist_labels.txt")
  gnuplot -e "set terminal pngcairo noenhanced size 1200,600; set output '$OUT/recovery_hist.png'; \
    set title 'GPS L1 C/A: time from the return of the direct path to full-cycle lock ($SCEN, seed $SEED)'; \
    set style data histograms; set style histogram clustered gap 1; set style fill solid 0.8 border -1; \
    set key autotitle columnheader top center; set ylabel 'returns'; set xlabel 'recovery time'; set yrange [0:*]; \
    plot for [i=2:$((n + 1))] '$OUT/hist.dat' using i:xtic(1)" || echo "gnuplot failed" >&2
fi
# Per family (C/A, E1, SBAS), every configuration: recovery_hist_families.png (+ its table).
python3 "$ROOT/deploy/experiments/recovery_hist.py" "$OUT" "$SCEN, seed $SEED${EXTRA:+, $EXTRA}" > "$OUT/recovery_families.md" || true
echo "receiver_recovery.sh: $OUT/recovery.csv, $OUT/recovery.md, $OUT/recovery_hist.png, $OUT/recovery_hist_families.png"
