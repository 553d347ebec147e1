#!/usr/bin/env bash
# Show 2 of issue 8: a simulated open-sky station (ldrn_ifgen: L1 GPS C/A + Galileo E1 B+C + SBAS,
# L2 GPS L2C CM+CL, 4 Msps ci8) through our receiver, cold (no assistance: every ephemeris from
# the air; the station knows its position and which SBAS GEOs exist), scored against the
# simulator's truth by ldrn_receiver_truth: signals tracked against those transmitted, decoded
# ephemerides against the simulated ones, pseudorange and carrier-phase errors per signal and
# C/N0 band beside the thermal-noise formulas, slips and half cycles; the RINEX through rnx2rtkp
# (single point).
#
#   deploy/experiments/receiver_open_sky.sh [OUT_DIR]
#
# Environment: DURATION (s, default 600), RATE (4e6), KEEP_IF=1 keeps the IF files (8 MB/s per
# band), REUSE_IF=1 uses OUT_DIR/L1.sigmf-* and L2.sigmf-* already there (ldrn_ifgen of this
# station, e.g. receiver_baseline.sh's base with KEEP_IF=1), BIN (build/bin), NICE (5). Writes OUT_DIR/station.obs, decoded.nav, receiver.json,
# table.md (+ residuals.csv, arcs.csv, summary.json), spp.pos, receiver_open_sky.png.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${1:-$ROOT/out/receiver_open_sky}
DURATION=${DURATION:-600}
RATE=${RATE:-4e6}
BIN=${BIN:-$ROOT/build/bin}
NICE=${NICE:-5}
NAV=$ROOT/sim/data/SEPT1890.23P
WEEK=2269
TOW=534600
LLH=35.68,139.77,40
for b in ldrn_ifgen ldrn_receiver ldrn_receiver_truth; do
  [ -x "$BIN/$b" ] || { echo "receiver_open_sky.sh: $BIN/$b not built (cmake --build build --target ldrn_ifgen_app ldrn_receiver ldrn_receiver_truth)" >&2; exit 2; }
done
mkdir -p "$OUT"
XYZ=$(python3 -c "
import math
lat,lon,h=$LLH
a=6378137.0; f=1/298.257223563; e2=f*(2-f)
p,l=math.radians(lat),math.radians(lon)
n=a/math.sqrt(1-e2*math.sin(p)**2)
print('%.4f,%.4f,%.4f'%((n+h)*math.cos(p)*math.cos(l),(n+h)*math.cos(p)*math.sin(l),(n*(1-e2)+h)*math.sin(p)))")

for band in L1 L2; do
  [ "${REUSE_IF:-0}" = 1 ] && [ -f "$OUT/$band.sigmf-data" ] && continue
  nice -n "$NICE" "$BIN/ldrn_ifgen" --nav "$NAV" --llh "$LLH" --start-week $WEEK --start-tow $TOW --duration "$DURATION" \
    --rate "$RATE" --format ci8 --band $band --systems GES --seed $((7 + ${#band})) --out "$OUT/$band" > "$OUT/$band.ifgen.log"
done
# The GEOs the sky has (a station is configured with its region's SBAS PRNs; cold search of all 39 is costly).
SBAS_PRNS=$(python3 -c "
import json
s=json.load(open('$OUT/L1.sigmf-meta'))['global']['ldrn:signals']
print(','.join(str(100+int(x[1:3])) for x in s if x.startswith('S')))")
/usr/bin/time -f "receiver: %U s user, %e s wall, %M kB" nice -n "$NICE" "$BIN/ldrn_receiver" \
  --if "$OUT/L1.sigmf-meta" --if "$OUT/L2.sigmf-meta" --position="$XYZ" --marker OPEN \
  --set 'signals=["G1C","E1X","S1C","G2X"]' --set channels=20 --set "sbas_prns=[$SBAS_PRNS]" \
  --rinex "$OUT/station.obs" --nav-out "$OUT/decoded.nav" --json "$OUT/receiver.json" 2> "$OUT/receiver.log"
tail -2 "$OUT/receiver.log"
[ "${KEEP_IF:-0}" = 1 ] || rm -f "$OUT"/L?.sigmf-data

"$BIN/ldrn_receiver_truth" --obs "$OUT/station.obs" --nav "$NAV" --llh "$LLH" --set channels=20 \
  --decoded-nav "$OUT/decoded.nav" --out-dir "$OUT" > /dev/null

# Signals transmitted (the simulator's list, both bands) against those in the RINEX and those
# phase-locked at the end.
python3 - "$OUT" >> "$OUT/table.md" << 'PY'
import json, sys, re
out = sys.argv[1]
sent = set()
for b in ('L1', 'L2'):
    for s in json.load(open(f'{out}/{b}.sigmf-meta'))['global']['ldrn:signals']:
        sat, code = s.split()
        sent.add(f'{sat}:{code}')
seen = set()
sys_types = {}
for line in open(f'{out}/station.obs'):
    if 'SYS / # / OBS TYPES' in line:
        sys_types[line[0]] = line[7:58].split()
    if line.startswith('>') or 'END OF HEADER' in line or len(line) < 3 or not re.match(r'[GERS]\d\d', line[:3]):
        continue
    types = sys_types.get(line[0], [])
    for k, t in enumerate(types):
        if t[0] == 'L' and line[3 + 16 * k: 3 + 16 * k + 14].strip():
            seen.add(f'{line[:3]}:{t[1:]}')
tracked = set(json.load(open(f'{out}/receiver.json'))['signals_tracked'])
print(f'\nsignals transmitted {len(sent)}, observed in the RINEX {len(seen & sent)}, phase-locked at the end {len(tracked & sent)}')
print('transmitted, never observed:', ' '.join(sorted(sent - seen)) or 'none')
print('transmitted, not locked at the end:', ' '.join(sorted(sent - tracked)) or 'none')
PY

if command -v rnx2rtkp > /dev/null; then
  nice -n "$NICE" rnx2rtkp -p 0 -sys G,E -o "$OUT/spp.pos" "$OUT/station.obs" "$NAV" > /dev/null 2>&1 || true
  python3 - "$OUT/spp.pos" "$XYZ" "$OUT/station.obs" >> "$OUT/table.md" << 'PY'
import math, sys
x0 = [float(v) for v in sys.argv[2].split(',')]
epochs = sum(1 for l in open(sys.argv[3]) if l.startswith('>'))
a = 6378137.0; f = 1 / 298.257223563; e2 = f * (2 - f)
err = []
for line in open(sys.argv[1]):
    if line.startswith('%'): continue
    v = line.split()
    lat, lon, h = math.radians(float(v[2])), math.radians(float(v[3])), float(v[4])
    n = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
    x = ((n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon), (n * (1 - e2) + h) * math.sin(lat))
    err.append(math.dist(x, x0))
err.sort()
if err:
    print(f'\nrnx2rtkp single point on station.obs: {len(err)} solutions of {epochs} epochs, 3D error p50 {err[len(err)//2]:.2f} m, '
          f'p95 {err[min(len(err)-1, int(0.95*len(err)))]:.2f} m (broadcast Klobuchar and Saastamoinen against a sky without atmosphere)')
else:
    print('\nrnx2rtkp single point on station.obs: no solution')
PY
fi
cat "$OUT/table.md"

if command -v gnuplot > /dev/null; then
  python3 - "$OUT" << 'PY'
import json, sys
out = sys.argv[1]
j = json.load(open(f'{out}/summary.json'))
with open(f'{out}/bands.dat', 'w') as f:
    for sig in sorted({b['signal'] for b in j['bands']}):
        f.write(f'# {sig}\n')
        for b in j['bands']:
            if b['signal'] == sig:
                f.write(f"{b['cn0_mean_dbhz']:.2f} {b['code_sigma_m']:.4f} {b['code_theory_m']:.4f} "
                        f"{1e3*b['phase_sigma_m']:.3f} {1e3*b['phase_theory_m']:.3f} {b['samples']}\n")
        f.write('\n\n')
PY
  gnuplot -e "data='$OUT/bands.dat'; out='$OUT/receiver_open_sky.png'" "$ROOT/deploy/experiments/receiver_open_sky.gp"
  echo "figure: $OUT/receiver_open_sky.png"
fi
