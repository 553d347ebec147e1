#!/usr/bin/env bash
# Speed of the receiver on the full station signal set on ONE core (issue 8, Show 6).
#
#   bench/receiver/full_station_set.sh [--out DIR] [--build DIR] [--duration S] [--rate HZ]
#                                      [--assisted] [--keep] [--if-only] [-- EXTRA ldrn_receiver ARGS]
#
# The input: DURATION (60) s of simulated open-sky IF (sim/ifgen, ldrn_ifgen), two aligned bands
# at RATE (5 Msps) complex int8 (the station front end's format, like PocketSDR's), 4 MHz
# filter, at 0 N 170 E 40 m, GPS week 2269 TOW 534600 (2023-07-08 04:30 GPST) from the bundled
# sim/data/SEPT1890.23P, elevation mask 5 degrees:
#   L1 (1575.42 MHz): GPS L1 C/A (13 satellites), Galileo E1 B+C (7), SBAS L1 (4 GEOs: 122 130 137 143)
#   L2 (1227.60 MHz): GPS L2C CM+CL (the 9 L2C-capable GPS satellites above the mask)
# 33 signals. ldrn_receiver runs on both files pinned with taskset -c 0 as a station does: the
# antenna position known, signals G1C E1X S1C G2X, 28 channels per band, the 4 GEO PRNs listed
# (sbas_prns); cold (no ephemerides given: it decodes its own) unless --assisted (the nav file
# as assistance). Its wall time and CPU time (user + sys) are measured by /usr/bin/time.
# Prints the signals tracked at the end (by family, against the simulated ones) and
#   realtime_factor=X           (wall: data seconds / wall seconds; the machine may be loaded)
#   cpu_realtime_factor=Y       (data seconds / CPU seconds: the figure the target is set on)
#   load_average=...            (/proc/loadavg at the end of the run)
# --if-only: generate the IF into --out and stop (for profiling runs: valgrind, perf).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
OUT="" BUILD="$ROOT/build" DUR=60 FS=5000000 KEEP=0 ASSISTED=0 IF_ONLY=0
EXTRA=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --duration) DUR=$2; shift 2 ;;
    --rate) FS=$2; shift 2 ;;
    --assisted) ASSISTED=1; shift ;;
    --keep) KEEP=1; shift ;;
    --if-only) IF_ONLY=1; shift ;;
    --) shift; EXTRA=("$@"); break ;;
    *) echo "usage: $0 [--out DIR] [--build DIR] [--duration S] [--rate HZ] [--assisted] [--keep] [--if-only] [-- ARGS]" >&2; exit 2 ;;
  esac
done
IFGEN=$BUILD/bin/ldrn_ifgen RX=$BUILD/bin/ldrn_receiver
for b in "$IFGEN" "$RX"; do [ -x "$b" ] || { echo "missing $b (cmake --build $BUILD --target ldrn_ifgen_app ldrn_receiver)" >&2; exit 2; }; done
if [ -z "$OUT" ]; then OUT=$(mktemp -d "${TMPDIR:-/tmp}/ldrn_full_station.XXXXXX"); else mkdir -p "$OUT"; KEEP=1; fi
NAV=$ROOT/sim/data/SEPT1890.23P
LAT=0.0 LON=170.0 H=40.0 WEEK=2269 TOW=534600 MASK=5 CH=28
SBAS_PRNS="[122,130,137,143]"
GEN=(--nav "$NAV" --llh "$LAT,$LON,$H" --start-week $WEEK --start-tow $TOW --mask $MASK)

# The IF is reused when the same parameters made it before (--out DIR of an earlier run).
STAMP="dur=$DUR fs=$FS $(sha256sum "$IFGEN" | cut -c1-16)"
if [ "$(cat "$OUT/if.stamp" 2>/dev/null)" != "$STAMP" ]; then
  echo "== IF: ${DUR} s, two bands at $FS sps ci8, ${LAT},${LON},${H} week ${WEEK} tow ${TOW} -> $OUT/l1, $OUT/l2"
  nice -n 5 "$IFGEN" "${GEN[@]}" --duration "$DUR" --rate "$FS" --band L1 --systems GES --format ci8 --seed 1 \
    --out "$OUT/l1" > "$OUT/ifgen_l1.log"
  nice -n 5 "$IFGEN" "${GEN[@]}" --duration "$DUR" --rate "$FS" --band L2 --format ci8 --seed 2 \
    --out "$OUT/l2" > "$OUT/ifgen_l2.log"
  echo "$STAMP" > "$OUT/if.stamp"
else
  echo "== IF: reusing $OUT/l1, $OUT/l2 ($STAMP)"
fi
# the simulated signals (both bands), from the generator's own list
SIMULATED=$(awk '/^  [GERSJC][0-9][0-9] /{print $1":"$2}' "$OUT/ifgen_l1.log" "$OUT/ifgen_l2.log" | sort)
echo "simulated: $(echo "$SIMULATED" | wc -l) signals"
[ $IF_ONLY -eq 1 ] && { echo "IF only: $OUT"; exit 0; }

XYZ=$(python3 -c "
import math
a,f=6378137.0,1/298.257223563; e2=f*(2-f); la,lo,h=math.radians($LAT),math.radians($LON),$H
n=a/math.sqrt(1-e2*math.sin(la)**2)
print('%.3f,%.3f,%.3f'%((n+h)*math.cos(la)*math.cos(lo),(n+h)*math.cos(la)*math.sin(lo),(n*(1-e2)+h)*math.sin(la)))")
ARGS=(--if "$OUT/l1.sigmf-meta" --if "$OUT/l2.sigmf-meta" --position "$XYZ"
      --set 'signals=["G1C","E1X","S1C","G2X"]' --set channels=$CH --set "sbas_prns=$SBAS_PRNS"
      --rinex "$OUT/ours.obs" --json "$OUT/ours.json")
[ $ASSISTED -eq 1 ] && ARGS+=(--nav "$NAV")
echo "$SIMULATED" > "$OUT/simulated.txt"
printf '%q ' taskset -c 0 "$RX" "${ARGS[@]}" "${EXTRA[@]}" > "$OUT/command.txt"
cat "$OUT/l1.sigmf-data" "$OUT/l2.sigmf-data" > /dev/null  # read from the page cache

echo "== ldrn_receiver ($( [ $ASSISTED -eq 1 ] && echo assisted || echo cold ), taskset -c 0)"
/usr/bin/time -f "%e %U %S" -o "$OUT/ours.time" taskset -c 0 "$RX" "${ARGS[@]}" "${EXTRA[@]}" 2> "$OUT/ours.log" \
  || { tail "$OUT/ours.log"; exit 1; }
LOAD=$(cut -d' ' -f1-3 /proc/loadavg)
tail -1 "$OUT/ours.log"

python3 - "$OUT" "$DUR" "$LOAD" <<'PY'
import json, sys
out, dur, load = sys.argv[1], float(sys.argv[2]), sys.argv[3]
w, u, s = map(float, open(f'{out}/ours.time').read().split()[-3:])
c = u + s
j = json.load(open(f'{out}/ours.json'))
tracked = set(j['signals_tracked'])
simulated = set(open(f'{out}/simulated.txt').read().split())
fam = {'G:1C': 'GPS L1 C/A', 'E:1X': 'Galileo E1 B+C', 'S:1C': 'SBAS L1', 'G:2X': 'GPS L2C CM+CL'}
for key, name in fam.items():
    sys_, code = key.split(':')
    sim = sorted(x for x in simulated if x[0] == sys_ and x.endswith(':' + code))
    got = sorted(x for x in tracked if x[0] == sys_ and x.endswith(':' + code))
    missing = sorted(set(sim) - set(got))
    print(f"{name:16s} tracked {len(got):2d} of {len(sim):2d} simulated" + (f"; not tracked: {' '.join(missing)}" if missing else ""))
extra = sorted(tracked - simulated)
if extra: print(f"tracked but not simulated: {' '.join(extra)}")
print(f"wall {w:.2f} s, cpu {c:.2f} s (user {u:.2f}, sys {s:.2f}) for {dur:.0f} s of two-band samples; epochs {j['epochs']}; "
      f"searches {j.get('searches')}; ephemerides decoded {j.get('ephemerides_decoded')}")
print(f"signals_tracked={len(tracked & simulated)} simulated={len(simulated)}")
print(f"realtime_factor={dur / w:.2f}")
print(f"cpu_realtime_factor={dur / c:.2f}")
print(f"load_average={load}")
PY
if [ $KEEP -eq 0 ]; then rm -rf "$OUT"; else echo "kept: $OUT"; fi
