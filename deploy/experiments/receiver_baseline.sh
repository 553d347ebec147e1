#!/usr/bin/env bash
# Show 3 of issue 8: two simulated stations 2.5 km apart (the same open sky at the same time), each
# antenna's two-band IF (L1: GPS C/A + Galileo E1 B+C + SBAS; L2: GPS L2C CM+CL) through our
# receiver into RINEX 3.04; the two files into `ldrn_rover rtk` (base = the first station with its
# known position, rover = the second) and into rnx2rtkp (kinematic and static), scored by ldrn_eval
# against the rover's known position.
#
#   deploy/experiments/receiver_baseline.sh [OUT_DIR]
#
# Environment: DURATION (s of IF, default 300), RATE (Hz, 4e6), KEEP_IF=1 keeps the IF files
# (4 Msps ci8: 8 MB/s per band and station), REUSE_OBS=1 keeps OUT_DIR/{base,rover}.obs of an
# earlier run (scoring only), BIN (build/bin), NICE (5).
# The base receiver is given its position (a station: clock-only solution); the rover receiver is
# not (it solves position and clock by SPP). Both get the nav file as assistance (acquisition
# windows, an early clock fix); ephemerides are decoded from the air regardless.
# Writes OUT_DIR/{base,rover}.obs, *.json (receiver summaries), ldrn.pos, rtklib_kinematic.pos,
# rtklib_static.pos, scores.json, table.md.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${1:-$ROOT/out/receiver_baseline}
DURATION=${DURATION:-300}
RATE=${RATE:-4e6}
BIN=${BIN:-$ROOT/build/bin}
NICE=${NICE:-5}
NAV=$ROOT/sim/data/SEPT1890.23P
WEEK=2269
TOW=534600
BASE_LLH=35.68,139.77,40
# 2.5 km from the base: 1.5 km north, 2.0 km east, the same height. The open-sky simulator has no
# atmosphere, while both RTK engines model the troposphere (rnx2rtkp 2.4.3 always applies the
# hydrostatic Saastamoinen delay in relative mode): with a height difference that model alone
# would be a differential error (5 m up measured: E −2.3, N −2.0 mm in rnx2rtkp, U +7 mm in
# ldrn_rover, none with its model off), not the receiver's.
ROVER_LLH=35.6935188,139.7921140,40
for b in ldrn_ifgen ldrn_receiver ldrn_rover ldrn_eval; do
  [ -x "$BIN/$b" ] || { echo "receiver_baseline.sh: $BIN/$b not built (cmake --build build --target ldrn_ifgen_app ldrn_receiver ldrn_rover ldrn_eval)" >&2; exit 2; }
done
command -v rnx2rtkp > /dev/null || { echo "receiver_baseline.sh: rnx2rtkp (Debian rtklib) not installed" >&2; exit 2; }
mkdir -p "$OUT"

ecef() {  # WGS84 lat,lon,h (deg, deg, m) -> X,Y,Z (m), as gnss::ecef_from_geodetic
  python3 -c "
import math,sys
lat,lon,h=(float(v) for v in sys.argv[1].split(','))
a=6378137.0; f=1/298.257223563; e2=f*(2-f)
p,l=math.radians(lat),math.radians(lon)
n=a/math.sqrt(1-e2*math.sin(p)**2)
print('%.4f,%.4f,%.4f'%((n+h)*math.cos(p)*math.cos(l),(n+h)*math.cos(p)*math.sin(l),(n*(1-e2)+h)*math.sin(p)))" "$1"
}
BASE_XYZ=$(ecef $BASE_LLH)
ROVER_XYZ=$(ecef $ROVER_LLH)
python3 -c "
import sys
b=[float(v) for v in '$BASE_XYZ'.split(',')]; r=[float(v) for v in '$ROVER_XYZ'.split(',')]
print('baseline %.1f m' % sum((x-y)**2 for x,y in zip(b,r))**0.5)"

SIGNALS='["G1C","E1X","S1C","G2X"]'
station() {  # name llh seed [--position X,Y,Z]
  local name=$1 llh=$2 seed=$3
  shift 3
  [ "${REUSE_OBS:-0}" = 1 ] && [ -f "$OUT/$name.obs" ] && return
  for band in L1 L2; do
    nice -n "$NICE" "$BIN/ldrn_ifgen" --nav "$NAV" --llh "$llh" --start-week $WEEK --start-tow $TOW --duration "$DURATION" \
      --rate "$RATE" --format ci8 --band $band --systems GES --seed $((seed + ${#band})) --out "$OUT/${name}_$band" \
      > "$OUT/${name}_$band.ifgen.log"
  done
  /usr/bin/time -f "$name receiver: %U s user, %e s wall" nice -n "$NICE" "$BIN/ldrn_receiver" \
    --if "$OUT/${name}_L1.sigmf-meta" --if "$OUT/${name}_L2.sigmf-meta" --nav "$NAV" --marker "$name" \
    --set "signals=$SIGNALS" --set channels=20 "$@" --rinex "$OUT/$name.obs" --json "$OUT/$name.json" \
    2> "$OUT/$name.receiver.log"
  tail -2 "$OUT/$name.receiver.log"
  [ "${KEEP_IF:-0}" = 1 ] || rm -f "$OUT/${name}"_L?.sigmf-data
}
station base $BASE_LLH 100 "--position=$BASE_XYZ"
station rover $ROVER_LLH 200

nice -n "$NICE" "$BIN/ldrn_rover" rtk --quiet --no-progress --rover "$OUT/rover.obs" --base "$OUT/base.obs" --nav "$NAV" \
  "--base-ecef=$BASE_XYZ" --out "$OUT/ldrn.pos"
# Diagnostic: the simulated sky has no atmosphere, so the engines' troposphere models are an error
# of their own (elevation differences of 1e-4 rad at 2.5 km: mm at low elevations).
nice -n "$NICE" "$BIN/ldrn_rover" rtk --quiet --no-progress --rover "$OUT/rover.obs" --base "$OUT/base.obs" --nav "$NAV" \
  "--base-ecef=$BASE_XYZ" --set troposphere_model=false --out "$OUT/ldrn_no_tropo_model.pos"
read -r BX BY BZ <<< "${BASE_XYZ//,/ }"
for mode in kinematic static; do
  cat > "$OUT/rtklib_$mode.conf" << CONF
pos1-posmode       =$mode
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
ant2-postype       =xyz
ant2-pos1          =$BX
ant2-pos2          =$BY
ant2-pos3          =$BZ
CONF
  nice -n "$NICE" rnx2rtkp -k "$OUT/rtklib_$mode.conf" -o "$OUT/rtklib_$mode.pos" "$OUT/rover.obs" "$OUT/base.obs" "$NAV" \
    > /dev/null 2>&1
done
"$BIN/ldrn_eval" "--truth-ecef=$ROVER_XYZ" --schedule "$OUT/rover.obs" \
  --solution "$OUT/ldrn.pos" --label ldrn_rover \
  --solution "$OUT/rtklib_kinematic.pos" --label rnx2rtkp_kinematic \
  --solution "$OUT/rtklib_static.pos" --label rnx2rtkp_static \
  --solution "$OUT/ldrn_no_tropo_model.pos" --label ldrn_rover_no_tropo_model \
  --json "$OUT/scores.json" | tee "$OUT/table.md"
# The same after the receivers' start-up: from the rover file's first epoch with GPS (before it,
# only SBAS and Galileo are dated: too few DDs to fix).
python3 - "$OUT/rover.obs" "$OUT/rover_after_startup.obs" << 'PY' | tee -a "$OUT/table.md"
import sys
lines = open(sys.argv[1]).read().splitlines(True)
i = next(k for k, l in enumerate(lines) if 'END OF HEADER' in l) + 1
eps = []
for l in lines[i:]:
    if l.startswith('>'):
        eps.append([l])
    elif eps:
        eps[-1].append(l)
k = next(j for j, e in enumerate(eps) if any(x.startswith('G') for x in e[1:]))
print(f'\nreceivers\' start-up: rover file from {eps[0][0].split()[6]} s, first epoch with GPS at {eps[k][0].split()[6]} s '
      f'({k} of {len(eps)} epochs before); scored from there:')
open(sys.argv[2], 'w').write(''.join(lines[:i]) + ''.join(''.join(e) for e in eps[k:]))
PY
"$BIN/ldrn_eval" "--truth-ecef=$ROVER_XYZ" --schedule "$OUT/rover_after_startup.obs" \
  --solution "$OUT/ldrn.pos" --label ldrn_rover \
  --solution "$OUT/rtklib_kinematic.pos" --label rnx2rtkp_kinematic \
  --solution "$OUT/rtklib_static.pos" --label rnx2rtkp_static | tee -a "$OUT/table.md"
python3 - "$OUT/scores.json" << 'PY'
import json, sys
ok = True
for s in json.load(open(sys.argv[1])):
    if s["label"].endswith("no_tropo_model"): continue
    good = s["P_V"] >= 0.99 and s["d95_3d_m"] is not None and s["d95_3d_m"] <= 0.01
    ok &= good
    print(f'{s["label"]:20s} fixed {100 * s["P_V"]:6.2f} %  d95 3D {1000 * (s["d95_3d_m"] or float("nan")):6.1f} mm  '
          f'{"meets" if good else "MISSES"} >= 99 % fixed, d95 <= 1 cm')
sys.exit(0 if ok else 1)
PY
