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
# beside what it should find: the simulator's true rover table minus the station antenna's
# elevation pattern (PCO up + NOAZI of sim/data/trm57971_igs05.atx), and the RMS of their
# difference with the constant (which no DD sees) removed.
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
python3 - "$OUT/rover_pcv_calibrated.csv" "$ST/rover_pcv.csv" "$REPO/sim/data/trm57971_igs05.atx" <<'PY'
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
# The station antenna as the simulator applies it (sim/obs/observer.cpp, antenna_model pco_pcv, NOAZI;
# the horizontal PCO, <= 1.3 mm, left out): added to the station's range -PCO_up sin(el) + PCV(90 - el).
pat, cur, f = {}, None, None
for line in open(sys.argv[3]):
    lab = line[60:].strip()
    if lab == "START OF FREQUENCY": cur = line.split()[0]; pat[cur] = {}
    elif cur and lab == "NORTH / EAST / UP": pat[cur]["up_m"] = float(line[:30].split()[2]) / 1e3
    elif cur and line.strip().startswith("NOAZI"): pat[cur]["noazi_m"] = [float(x) / 1e3 for x in line.split()[1:]]
    elif lab == "END OF FREQUENCY": cur = None
def station_m(code, el):
    p = pat[code]; z = 90.0 - el; i = min(int(z // 5), len(p["noazi_m"]) - 2); w = (z - 5 * i) / 5
    return -p["up_m"] * math.sin(math.radians(el)) + (1 - w) * p["noazi_m"][i] + w * p["noazi_m"][i + 1]
freq = {"l1_m": "G01", "l2_m": "G02"}
def expected(col, h, el):  # what the calibration should find: rover minus station, 0 at zenith
    r = interp(tru, ht.index(h), el)
    return None if r is None else (r - interp(tru, ht.index(h), 90.0)) - (station_m(freq[h], el) - station_m(freq[h], 90.0))
print("calibrated vs what it should find: the simulator's true rover PCV minus the station antenna (TRM57971 PCO_up + NOAZI),")
print("both 0 at zenith (comparison only; the runs use the calibrated table). A constant offset cancels in every DD:")
print("'DD RMS' is the RMS of (calibrated - expected) less its mean over the nodes from 15 to 70 deg (the sky of the session)")
print(" el_deg " + " ".join(f"{h + '_cal_mm':>10} {h + '_exp_mm':>10}" for h in hc[1:] if h in ht and h in freq))
for r in cal:
    cells = []
    for c, h in enumerate(hc[1:], 1):
        if h not in ht or h not in freq: continue
        e = expected(c, h, r[0])
        cells.append(f"{1e3 * r[c]:10.2f} {1e3 * e:10.2f}" if e is not None else f"{1e3 * r[c]:10.2f} {'-':>10}")
    print(f"{r[0]:7.1f} " + " ".join(cells))
for c, h in enumerate(hc[1:], 1):
    if h not in ht or h not in freq: continue
    d = [r[c] - expected(c, h, r[0]) for r in cal if 15.0 <= r[0] <= 70.0 and expected(c, h, r[0]) is not None]
    m = sum(d) / len(d)
    print(f"{h}: DD RMS(calibrated - expected) {1e3 * math.sqrt(sum((x - m) ** 2 for x in d) / len(d)):.2f} mm over "
          f"{len(d)} nodes (15-70 deg; constant offset {1e3 * m:.2f} mm removed)")
PY
echo "calibrate_pcv.sh: $OUT/rover_pcv_calibrated.csv (use as rover_pcv_file, without antex_file)"
