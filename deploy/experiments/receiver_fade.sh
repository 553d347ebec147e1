#!/usr/bin/env bash
# Issue 10: adaptive and hybrid vector tracking through fades. One simulated open-sky IF
# (ldrn_ifgen, GPS L1 C/A, 4 Msps ci8, static antenna: no dynamics for the loops) in which every
# satellite's C/N0 drops by FADE_DB for a few seconds (a foliage-like fade to 20-27 dB-Hz) and,
# later, by 60 dB (a total blockage: a bridge), run through ldrn_receiver as a rover (no known
# position: SPP clock; the broadcast file as assistance) in four configurations:
#   fixed_scalar     B_θ fixed 10 Hz, scalar channels (the station's receiver)
#   adaptive_scalar  three tiers by |S_k| (channel.carrier_adaptive), open loop holds the frequency
#   fixed_vector     B_θ fixed, the carrier loop closed around the vector filter's f̄_D (vector)
#   adaptive_vector  both: open loop on f̄_D (the paper's)
# and scored against the simulator's truth (ldrn_receiver_truth): per fade, the signals that kept
# their carrier arc through it (no loss of lock, no LLI), the time from the fade's end to the
# first epoch with the signal, the carrier-phase error's jump across the fade (cycles: ±1 a slip
# the LLI does not show, ±½ a half cycle), and the slips and half-cycle slips over the run.
#
#   deploy/experiments/receiver_fade.sh [OUT_DIR]
#
# Environment: DURATION (s, 50), FADE ("22,27,20": from, to (s after the start), dB), BLOCK
# ("37,40,60"), SEED (ifgen noise, 31), EXTRA (more --set for every receiver run, e.g.
# "channel.carrier_gamma0=2.5"), CONFIGS (subset of the four), REUSE_IF=1, BIN, NICE (5).
# Writes OUT_DIR/<config>.obs/.json/.log, OUT_DIR/<config>/ (ldrn_receiver_truth), fade.md.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${1:-$ROOT/out/receiver_fade}
DURATION=${DURATION:-50}
FADE=${FADE:-22,27,20}
BLOCK=${BLOCK:-37,40,60}
SEED=${SEED:-31}
BIN=${BIN:-$ROOT/build/bin}
NICE=${NICE:-5}
CONFIGS=${CONFIGS:-"fixed_scalar adaptive_scalar fixed_vector adaptive_vector"}
NAV=$ROOT/sim/data/SEPT1890.23P
WEEK=2269
TOW=534600
LLH=35.68,139.77,40
for b in ldrn_ifgen ldrn_receiver ldrn_receiver_truth; do
  [ -x "$BIN/$b" ] || { echo "receiver_fade.sh: $BIN/$b not built (cmake --build build --target ldrn_ifgen_app ldrn_receiver ldrn_receiver_truth)" >&2; exit 2; }
done
mkdir -p "$OUT"
if [ "${REUSE_IF:-0}" != 1 ] || [ ! -f "$OUT/L1.sigmf-data" ]; then
  /usr/bin/time -f "ifgen: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_ifgen" --nav "$NAV" --llh "$LLH" \
    --start-week $WEEK --start-tow $TOW --duration "$DURATION" --rate 4e6 --format ci8 --band L1 --systems G \
    --seed "$SEED" --fade "$FADE" --fade "$BLOCK" --out "$OUT/L1" > "$OUT/ifgen.log"
fi
for cfg in $CONFIGS; do
  sets=(--set 'signals=["G1C"]' --set channels=12)
  case $cfg in
    adaptive_*) sets+=(--set channel.carrier_adaptive=true) ;;
  esac
  case $cfg in
    *_vector) sets+=(--set vector=true) ;;
  esac
  for e in ${EXTRA:-}; do sets+=(--set "$e"); done
  /usr/bin/time -f "$cfg receiver: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_receiver" \
    --if "$OUT/L1.sigmf-meta" --nav "$NAV" --marker ROVR "${sets[@]}" \
    --rinex "$OUT/$cfg.obs" --json "$OUT/$cfg.json" 2> "$OUT/$cfg.log"
  tail -1 "$OUT/$cfg.log"
  mkdir -p "$OUT/$cfg"
  "$BIN/ldrn_receiver_truth" --obs "$OUT/$cfg.obs" --nav "$NAV" --llh "$LLH" "${sets[@]}" --out-dir "$OUT/$cfg" > /dev/null
done

python3 - "$OUT" "$TOW" "$FADE" "$BLOCK" "$CONFIGS" > "$OUT/fade.md" << 'PY'
import csv, json, sys, statistics
out, tow0, fades, configs = sys.argv[1], float(sys.argv[2]), sys.argv[3:5], sys.argv[5].split()
windows = []
for f in fades:
    a, b, db = (float(x) for x in f.split(','))
    windows.append((tow0 + a, tow0 + b, db))
print('| config | fade | signals before | kept arc through | back within 0.2 s | re-appear after end s (p50 / max) | |phase jump| > 0.25 cyc (of kept) | slips outside fades | of them half-cycle | losses | vector: dopplers used / rejected |')
print('|---|---|---|---|---|---|---|---|---|---|---|')
for cfg in configs:
    rows = list(csv.DictReader(open(f'{out}/{cfg}/residuals.csv')))
    arcs = list(csv.DictReader(open(f'{out}/{cfg}/arcs.csv')))
    js = json.load(open(f'{out}/{cfg}.json'))
    by_sig = {}
    for r in rows:
        by_sig.setdefault(r['sat'] + r['signal'], []).append((float(r['gps_tow_s']), int(r['arc']), float(r['phase_err_m'])))
    lam = 299792458.0 / 1575.42e6
    # Slips outside the fades (each fade and the second after it left out: there the phase is
    # noise): steps of the phase error between consecutive epochs of one arc, > 0.25 cycle; half
    # cycle when within 1/8 of 1/2.
    def in_fade(t):
        return any(a <= t < b + 1.0 for (a, b, _) in windows)
    slips = halfs = 0
    for obs in by_sig.values():
        for p, q in zip(obs, obs[1:]):
            if p[1] != q[1] or in_fade(p[0]) or in_fade(q[0]):
                continue
            st = abs(q[2] - p[2]) / lam
            if st > 0.25:
                slips += 1
                halfs += abs(st - 0.5) < 0.125
    for (a, b, db) in windows:
        before = kept = back = jumps = 0
        reappear = []
        for sig, obs in by_sig.items():
            pre = [o for o in obs if a - 1.0 <= o[0] < a]
            if not pre:
                continue
            before += 1
            post = [o for o in obs if o[0] >= b]
            if not post:
                reappear.append(float('inf'))
                continue
            reappear.append(post[0][0] - b)
            back += post[0][0] - b <= 0.2 + 1e-6
            if post[0][1] == pre[-1][1]:
                kept += 1
                # Phase error across the fade: 1 s before it against 1-3 s after its end.
                after = [o[2] for o in post if b + 1.0 <= o[0] < b + 3.0 and o[1] == pre[-1][1]]
                if after:
                    jump = (statistics.median(after) - statistics.median(o[2] for o in pre)) / lam
                    jumps += abs(jump) > 0.25
        fin = sorted(reappear)
        p50 = fin[len(fin) // 2] if fin else float('nan')
        mx = fin[-1] if fin else float('nan')
        vec = js.get('vector', {})
        vtxt = f"{vec.get('dopplers_used', 0)} / {vec.get('rejected', 0)}" if vec.get('updates') else '—'
        print(f'| {cfg} | {a - tow0:.0f}-{b - tow0:.0f} s, −{db:.0f} dB | {before} | {kept} | {back} | {p50:.1f} / {mx:.1f} | {jumps} | {slips} | {halfs} | {js["losses"]} | {vtxt} |')
PY
cat "$OUT/fade.md"
[ "${KEEP_IF:-0}" = 1 ] || [ "${REUSE_IF:-0}" = 1 ] || true
