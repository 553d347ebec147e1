#!/usr/bin/env bash
# Data wipeoff against Costas in one tracking channel (issue 10; docs/receiver.md "Data wipeoff"):
# GPS L1 C/A and SBAS L1 on a synthetic IF (common/sdr/channel/tests/synthetic_if.hpp: 4 Msps,
# known random symbols), a Costas lane and a wiped lane on the same samples, pulled in at 40
# dB-Hz then stepped to the C/N0 under test; the full-cycle phase error against the truth, the
# time on the wrong half cycle and s_θ, from 1 s after the step.
#   deploy/experiments/channel_wipeoff.sh [OUT_DIR]     # SECONDS_PER_RUN=12 SEEDS=3
# Writes OUT_DIR/sweep_G1C.csv, sweep_S1C.csv (sdr_channel_wipeoff_sweep's columns), summary.dat
# (per signal and C/N0: means over the seeds in which both lanes locked on the signal) and
# channel_wipeoff.png (gnuplot). Then blockages (GPS L1 C/A at 35 dB-Hz, 10 per run, BLOCKAGE_MS
# "60 120 300", BLOCKAGE_SEEDS 2): blockage_<ms>.csv and, per mode, the time from the signal's
# return to full-cycle lock (within a quarter cycle of the truth from then on, and with s_θ ≥ 0.5
# from a window begun after the return): p50 / p90 / never, in blockages.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-$(mktemp -d /tmp/channel_wipeoff.XXXXXX)}
bin=${LDRN_BIN:-build/bin}/sdr_channel_wipeoff_sweep
[[ -x $bin ]] || { echo "build it first: cmake --build build --target sdr_channel_wipeoff_sweep" >&2; exit 2; }
secs=${SECONDS_PER_RUN:-12}
seeds=${SEEDS:-3}
mkdir -p "$out"
[[ -s $out/sweep_G1C.csv ]] || nice -n 5 "$bin" C "$secs" "$seeds" 20 22 24 26 28 30 34 38 > "$out/sweep_G1C.csv"
[[ -s $out/sweep_S1C.csv ]] || nice -n 5 "$bin" S "$secs" "$seeds" 24 26 28 30 34 38 > "$out/sweep_S1C.csv"
# summary.dat: signal cn0 runs rms_costas rms_wiped wrong_costas wrong_wiped lock_costas lock_wiped theory_costas theory_wiped
# (a seed counts when both lanes' polarity was resolved, i.e. both locked on the signal; the
#  runs excluded are counted in the header)
awk -F, 'FNR == 1 { next }
  { key = $1 "," $2 "," $3; row[key, $4] = $0; keys[key] = 1 }
  END {
    for (k in keys) {
      split(row[k, "costas"], c, ","); split(row[k, "wiped"], w, ",")
      if (c[12] != 1 || w[12] != 1) { bad[c[1] "," c[2]]++; continue }
      g = c[1] "," c[2]; n[g]++
      rc[g] += c[9] * c[9]; rw[g] += w[9] * w[9]; hc[g] += c[7]; hw[g] += w[7]; lc[g] += c[8]; lw[g] += w[8]
      tc[g] = c[10]; tw[g] = w[10]
    }
    print "# signal cn0_dbhz runs rms_costas_deg rms_wiped_deg wrong_half_costas wrong_half_wiped s_theta_costas s_theta_wiped theory_costas_deg theory_wiped_deg excluded_runs"
    for (g in n) {
      split(g, p, ",")
      printf "%s %s %d %.2f %.2f %.4f %.4f %.4f %.4f %.2f %.2f %d\n", p[1], p[2], n[g], sqrt(rc[g] / n[g]), sqrt(rw[g] / n[g]),
             hc[g] / n[g], hw[g] / n[g], lc[g] / n[g], lw[g] / n[g], tc[g], tw[g], bad[g] + 0
    }
  }' "$out/sweep_G1C.csv" "$out/sweep_S1C.csv" | sort -k1,1 -k2,2n > "$out/summary.dat"
column -t "$out/summary.dat"
: > "$out/blockages.md"
for ms in ${BLOCKAGE_MS:-60 120 300}; do
  [[ -s $out/blockage_$ms.csv ]] || nice -n 5 "$bin" B 35 "$ms" 10 "${BLOCKAGE_SEEDS:-2}" > "$out/blockage_$ms.csv"
  python3 - "$out/blockage_$ms.csv" "$ms" >> "$out/blockages.md" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for mode in ("costas", "wiped"):
    for col, name in (("phase_lock_ms", "phase"), ("stat_lock_ms", "phase + s_θ ≥ 0.5")):
        v = [r[col] for r in rows if r["mode"] == mode]
        n, got = len(v), sorted(float(x) for x in v if x != "")
        def q(p):
            i = max(0, min(n - 1, int(round(p * n + 0.5)) - 1))
            return f"{got[i]:.0f}" if i < len(got) else "never"
        print(f"| {sys.argv[2]} ms | {mode} | {name} | {n} | {q(0.5)} | {q(0.9)} | {n - len(got)} |")
PY
done
cat "$out/blockages.md"
if command -v gnuplot > /dev/null; then
  gnuplot -e "data='$out/summary.dat'; out='$out/channel_wipeoff.png'" deploy/experiments/channel_wipeoff.gp
  echo "figure: $out/channel_wipeoff.png"
fi
