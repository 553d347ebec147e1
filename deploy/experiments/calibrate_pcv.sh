#!/usr/bin/env bash
# Calibrates the simulated rover antenna from data, as the paper did, instead of handing the rover
# the simulator's true PCV table: a static open-sky session of the scenario (ldrn_sim run
# --static-session-s: same sky, stations, rover antenna, atmosphere and noise; city removed; the
# rover parked at the street intersection nearest to the master station, its truth position the
# "surveyed" point) through
# `ldrn_rover calibrate-pcv` against the master station MAST.
#
#   deploy/experiments/calibrate_pcv.sh SCENARIO --out DIR [--length short|full] [--seconds S] [--seed N]
#
# Writes DIR/rover_pcv_calibrated.csv and DIR/static/ (the session). The table is relative to the
# station antenna (TRM57971.00, the type of every simulated station), because calibrate-pcv
# fits DD residuals with no antenna model applied: use it as rover_pcv_file WITHOUT antex_file
# (the base pattern is inside it). Prints, as a labelled comparison only, the calibrated table
# beside the simulator's true rover table (an absolute pattern: the difference contains the
# station antenna's elevation pattern as well as the calibration error).
# Defaults: --seconds 600, --seed 1001 (not the drive's seed: a different session's noise).
# Binaries from $LDRN_BIN (default <repo>/build/bin).
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="${LDRN_BIN:-$REPO/build/bin}"
die() { echo "calibrate_pcv.sh: $*" >&2; exit 2; }
[[ $# -ge 1 ]] || die "usage: calibrate_pcv.sh SCENARIO --out DIR [--length short|full] [--seconds S] [--seed N]"
SCEN="$1"; shift
OUT=""; LENGTH=short; SECONDS_STATIC=600; SEED=1001
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2;;
    --length) LENGTH="$2"; shift 2;;
    --seconds) SECONDS_STATIC="$2"; shift 2;;
    --seed) SEED="$2"; shift 2;;
    *) die "unknown option $1";;
  esac
done
[[ -n "$OUT" ]] || die "--out DIR is required"
for b in ldrn_sim ldrn_rover; do [[ -x "$BIN/$b" ]] || die "$BIN/$b not built (set LDRN_BIN)"; done
mkdir -p "$OUT"
ST="$OUT/static"
"$BIN/ldrn_sim" run "$SCEN" --length "$LENGTH" --seed "$SEED" --static-session-s "$SECONDS_STATIC" --out "$ST"
# The surveyed rover point: the (static) truth; the master station's observation file.
read -r ROVER_ECEF MAST_OBS < <(python3 - "$ST" <<'PY'
import csv, json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
path = lambda kind: [f["path"] for f in m["files"] if f["kind"] == kind]
row = next(csv.DictReader(open(os.path.join(d, path("truth")[0]))))
mast = [f["path"] for f in m["files"] if f["kind"] == "station_obs" and f.get("role") == "master"][0]
print(",".join(row[k] for k in ("x_ecef_m", "y_ecef_m", "z_ecef_m")), os.path.join(d, mast))
PY
)
"$BIN/ldrn_rover" calibrate-pcv --rover "$ST/rover.obs" --base "$MAST_OBS" --nav "$ST/nav.rnx" \
  --rover-ecef="$ROVER_ECEF" --out "$OUT/rover_pcv_calibrated.csv"
python3 - "$OUT/rover_pcv_calibrated.csv" "$ST/rover_pcv.csv" <<'PY'
import csv, math, sys
def table(p):
    rows = [r for r in csv.reader(l for l in open(p) if not l.startswith("#"))]
    head, body = rows[0], rows[1:]
    return head, [[float(x) for x in r] for r in body]
hc, cal = table(sys.argv[1]); ht, tru = table(sys.argv[2])
def interp(rows, col, el):
    for a, b in zip(rows, rows[1:]):
        if a[0] <= el <= b[0]:
            f = (el - a[0]) / (b[0] - a[0]) if b[0] > a[0] else 0
            return a[col] + f * (b[col] - a[col])
    return None
print("calibrated vs the simulator's true rover PCV (comparison only; the runs use the calibrated table)")
print(" el_deg " + " ".join(f"{h + '_cal_mm':>10} {h + '_true_mm':>10}" for h in hc[1:] if h in ht))
for r in cal:
    cells = []
    for c, h in enumerate(hc[1:], 1):
        if h not in ht: continue
        t = interp(tru, ht.index(h), r[0])
        cells.append(f"{1e3 * r[c]:10.2f} {1e3 * t:10.2f}" if t is not None else f"{1e3 * r[c]:10.2f} {'-':>10}")
    print(f"{r[0]:7.1f} " + " ".join(cells))
for c, h in enumerate(hc[1:], 1):
    if h not in ht: continue
    d = [r[c] - interp(tru, ht.index(h), r[0]) for r in cal if interp(tru, ht.index(h), r[0]) is not None]
    print(f"{h}: RMS(calibrated - true) {1e3 * math.sqrt(sum(x * x for x in d) / len(d)):.2f} mm over {len(d)} nodes")
PY
echo "calibrate_pcv.sh: $OUT/rover_pcv_calibrated.csv (use as rover_pcv_file, without antex_file)"
