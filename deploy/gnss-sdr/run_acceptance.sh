#!/usr/bin/env bash
# GNSS-SDR acceptance of the LDRN IF simulator (sim/ifgen): 60 s of open-sky static GPS L1 C/A
# IF (int16 I/Q = gnss-sdr "ishort", 4 Msps, 2.5 MHz band) at a known position, processed by
# gnss-sdr pinned to one core. Passes when gnss-sdr tracks every simulated satellite (all GPS above
# 10 degrees), has an LNAV ephemeris for each (its RINEX nav output) and every reported position
# is within 10 m (3D) of the truth.
#
#   deploy/gnss-sdr/run_acceptance.sh <path/to/ldrn_ifgen> [work_dir]
# Exit 0 pass, 1 fail, 77 skipped (gnss-sdr or the shared nav file absent).
# Needs ~1 GB in work_dir (default: a fresh directory under ${TMPDIR:-/tmp}); removed on success.
#
# gnss-sdr 0.0.17 notes: it validates an LNAV ephemeris only when the whole 10-bit IODC equals IODE
# (IS-GPS-200 requires only the 8 LSBs to match), so the simulator is run with
# --lnav-iodc-equals-iode; 'cshort' sample handling crashes its L1 tracking, so the samples are
# converted to gr_complex (Ishort_To_Complex).
set -euo pipefail
IFGEN=${1:?usage: run_acceptance.sh <ldrn_ifgen> [work_dir]}
HERE=$(cd "$(dirname "$0")" && pwd)
SHARED=${LDRN_SHARED_DATA:-$HERE/../../../shared/data}
NAV=$HERE/../../sim/data/SEPT1890.23P  # bundled
if ! command -v gnss-sdr >/dev/null; then echo "SKIP: gnss-sdr not installed (deploy/setup.sh installs it)"; exit 77; fi
if [ ! -f "$NAV" ]; then echo "SKIP: $NAV absent"; exit 77; fi
WORK=${2:-$(mktemp -d "${TMPDIR:-/tmp}/ldrn_gnss_sdr.XXXXXX")}
mkdir -p "$WORK"
LAT=35.68 LON=139.77 H=40.0
WEEK=2269 TOW=534600   # 2023-07-08 04:30:00 GPST
DUR=${LDRN_ACCEPT_DURATION_S:-60}
FS=4000000

echo "== generating ${DUR} s of GPS L1 C/A IF into $WORK"
taskset -c 0 "$IFGEN" --nav "$NAV" --llh "$LAT,$LON,$H" --start-week $WEEK --start-tow $TOW \
  --duration "$DUR" --rate $FS --bandwidth 2.5e6 --format ci16 --systems G --lnav-iodc-equals-iode --cn0-zenith 49 --cn0-horizon 41 \
  --out "$WORK/sky" > "$WORK/ifgen.log"
head -1 "$WORK/ifgen.log"
"$IFGEN" --nav "$NAV" --llh "$LAT,$LON,$H" --start-week $WEEK --start-tow $TOW --systems G \
  --truth-at $((TOW + DUR / 2)) > "$WORK/truth.txt"

sed -e "s|@FILE@|$WORK/sky.sigmf-data|; s|@FS@|$FS|g; s|@OUT@|$WORK|" "$HERE/gps_l1_ca_ishort.conf" > "$WORK/run.conf"
echo "== gnss-sdr $(gnss-sdr --version 2>&1 | head -1 | awk '{print $NF}') (taskset -c 0)"
start_s=$(date +%s.%N)
(cd "$WORK" && taskset -c 0 gnss-sdr --config_file="$WORK/run.conf" --log_dir="$WORK" > "$WORK/gnss-sdr.log" 2>&1) || true
end_s=$(date +%s.%N)

python3 - "$WORK" "$LAT" "$LON" "$H" "$DUR" "$start_s" "$end_s" <<'PY'
import glob, math, re, sys
work, lat0, lon0, h0, dur, t0, t1 = sys.argv[1], *map(float, sys.argv[2:])
def ecef(lat, lon, h):
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo), (n * (1 - e2) + h) * math.sin(la))
truth = ecef(lat0, lon0, h0)
log = re.sub(r'\x1b\[[0-9;]*m', '', open(work + '/gnss-sdr.log', errors='replace').read())
expected = sorted({l.split()[1] for l in open(work + '/truth.txt') if float(l.split('el=')[1]) >= 10.0})
tracked = sorted({'G%02d' % int(p) for p in re.findall(r'Tracking of GPS L1 C/A signal started on channel \d+ for satellite GPS PRN (\d+)', log)})
eph = set()
for f in glob.glob(work + '/*.[0-9][0-9]N') + glob.glob(work + '/*.[0-9][0-9]n'):
    for l in open(f):
        m = re.match(r'^(G\d\d) \d{4} ', l)
        if m: eph.add(m.group(1))
pos = re.findall(r'Position at (\S+ \S+) UTC using (\d+) observations is Lat = (\S+) \[deg\], Long = (\S+) \[deg\], Height = (\S+) \[m\]', log)
errs, nobs = [], []
for _, n, la, lo, h in pos:
    p = ecef(float(la), float(lo), float(h))
    errs.append(math.dist(p, truth)); nobs.append(int(n))
print('expected (GPS above 10 deg): %s' % ' '.join(expected))
print('tracked by gnss-sdr:         %s' % ' '.join(tracked))
print('ephemerides decoded:         %s' % ' '.join(sorted(eph)))
print('gnss-sdr wall time %.1f s for %.0f s of signal (%.2fx real time, one core)' % (t1 - t0, dur, dur / (t1 - t0)))
ok = True
if errs:
    srt = sorted(errs)
    print('positions: %d, observations used %d..%d, 3D error mean %.2f m, 95%% %.2f m, max %.2f m' % (
        len(errs), min(nobs), max(nobs), sum(errs) / len(errs), srt[int(0.95 * (len(srt) - 1))], srt[-1]))
else:
    print('positions: none'); ok = False
miss_t = [s for s in expected if s not in tracked]
miss_e = [s for s in expected if s not in eph]
if miss_t: print('FAIL: not tracked:', ' '.join(miss_t)); ok = False
if miss_e: print('FAIL: no ephemeris:', ' '.join(miss_e)); ok = False
if errs and max(errs) > 10.0: print('FAIL: position error above 10 m'); ok = False
if len(errs) < 10: print('FAIL: fewer than 10 positions'); ok = False
print('PASS' if ok else 'FAIL')
sys.exit(0 if ok else 1)
PY
rc=$?
if [ $rc -eq 0 ] && [ $# -lt 2 ]; then rm -rf "$WORK"; else echo "work dir kept: $WORK"; fi
exit $rc
