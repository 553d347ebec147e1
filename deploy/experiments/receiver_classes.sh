#!/usr/bin/env bash
# Our engine against rnx2rtkp on the simulator's rover set to the receivers people own (issue 11
# Show 1, "otherwise the simulator's receiver model set to such a receiver"): the geodetic-class
# rover of the scenario as it is, and a u-blox F9P-class rover (a patch antenna 3 dB lower at
# zenith, no carrier phase below 40 dB-Hz: `ldrn_sim run --rover-cn0-zenith 45
# --rover-phase-min-cn0 40`; sim/README.md "A receiver without phase on weak signals").
#
#   deploy/experiments/receiver_classes.sh [--length short|full] [--seeds "7 8 22"] [--held-back]
#                                          [--classes "geodetic f9p"] [--out DIR]
#
# Per class and seed: `ldrn_sim run urban-core-drive`, then on its rover/MAST RINEX `ldrn_rover rtk`
# with the defaults, with `--set ambiguity_mode=confirmed`, with the RTKLIB-equivalent config, and
# rnx2rtkp (Debian rtklib) in each of its three AR modes (sim/rtklib/kinematic_l12_gesbas.conf:
# L1+L2, GPS + Galileo + SBAS, 15°); every solution scored by ldrn_eval against truth.csv.
# Writes DIR/results.md (P_V / P_F / wrong fixes / longest wrong run / d95 per class, seed and
# tool) and DIR/results.csv. Held-back seeds (--held-back): 21 and 24, never used to tune anything.
# About 2 min per full seed and class on 2 cores. BIN (default build/bin).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
LENGTH=short SEEDS="7 8 22" HELD="" CLASSES="geodetic f9p" OUT=""
while [ $# -gt 0 ]; do
  case "$1" in
    --length) LENGTH=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --held-back) HELD="21 24"; shift ;;
    --classes) CLASSES=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "receiver_classes.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
for b in ldrn_sim ldrn_rover ldrn_eval; do
  [ -x "$BIN/$b" ] || { echo "receiver_classes.sh: $BIN/$b not built (deploy/test.sh or cmake --build build)" >&2; exit 2; }
done
HAVE_RTK=1
command -v rnx2rtkp > /dev/null || { HAVE_RTK=0; echo "receiver_classes.sh: rnx2rtkp not installed: RTKLIB rows left out" >&2; }
OUT=${OUT:-$(mktemp -d /tmp/ldrn_receiver_classes.XXXXXX)}
mkdir -p "$OUT"
echo "receiver classes -> $OUT (length $LENGTH, seeds $SEEDS${HELD:+, held back $HELD})"
CSV=$OUT/results.csv
echo "class,seed,section,tool,epochs,P_V,P_F,wrong,wrong_run_max_s,d95_3d_m,no_phase_share" > "$CSV"

class_args() {
  case "$1" in
    geodetic) echo "" ;;
    f9p) echo "--rover-cn0-zenith 45 --rover-phase-min-cn0 40" ;;
    *) echo "receiver_classes.sh: unknown class $1 (geodetic, f9p)" >&2; return 2 ;;
  esac
}

# Share of the rover's code observations without a carrier phase (RINEX 3 columns).
no_phase_share() {
  python3 - "$1" <<'PY'
import sys
lines = open(sys.argv[1]).read().split("\n")
end = next(n for n, l in enumerate(lines) if "END OF HEADER" in l)
types, cur = {}, None
for l in lines[:end]:
    if "SYS / # / OBS TYPES" in l:
        if l[0] != " ":
            cur = l[0]; types[cur] = l[7:60].split()
        else:
            types[cur] += l[7:60].split()
tot = nophase = 0
for l in lines[end + 1:]:
    if not l or l[0] == ">" or l[0] not in types:
        continue
    t = types[l[0]]
    vals = [l[3 + 16 * k:3 + 16 * k + 14].strip() for k in range(len(t))]
    for k, ty in enumerate(t):
        if ty[0] == "C" and vals[k]:
            tot += 1
            li = "L" + ty[1:]
            if li in t and not vals[t.index(li)]:
                nophase += 1
print(f"{nophase / tot:.3f}" if tot else "0")
PY
}

for cls in $CLASSES; do
  args=$(class_args "$cls")
  for seed in $SEEDS $HELD; do
    section=tuning
    for h in $HELD; do [ "$seed" = "$h" ] && section=held_back; done
    W=$OUT/$cls/$seed
    mkdir -p "$W"
    echo "  $cls seed $seed ($section): simulating"
    # shellcheck disable=SC2086
    (cd "$ROOT" && "$BIN/ldrn_sim" run urban-core-drive --length "$LENGTH" --seed "$seed" --out "$W/sim" $args) > "$W/sim.log" 2>&1 ||
      { echo "receiver_classes.sh: ldrn_sim failed, see $W/sim.log" >&2; exit 1; }
    S=$W/sim
    share=$(no_phase_share "$S/rover.obs")
    R=("$BIN/ldrn_rover" rtk --quiet --no-progress --rover "$S/rover.obs" --base "$S/MAST.obs" --nav "$S/nav.rnx"
       --set "antex_file=$ROOT/sim/data/trm57971_igs05.atx" --set "rover_pcv_file=$S/rover_pcv.csv")
    "${R[@]}" --out "$W/ldrn_default.pos" &
    "${R[@]}" --set ambiguity_mode=confirmed --out "$W/ldrn_confirmed.pos" &
    "${R[@]}" --config "$ROOT/deploy/configs/rtklib_equivalent.toml" --out "$W/ldrn_rtklib_cfg.pos" &
    wait
    tools="ldrn_default ldrn_confirmed ldrn_rtklib_cfg"
    if [ $HAVE_RTK = 1 ]; then
      for m in instantaneous continuous fix-and-hold; do
        sed "s/^pos2-armode .*/pos2-armode        =$m/" "$ROOT/sim/rtklib/kinematic_l12_gesbas.conf" > "$W/$m.conf"
        rnx2rtkp -k "$W/$m.conf" -o "$W/rnx2rtkp_$m.pos" "$S/rover.obs" "$S/MAST.obs" "$S/nav.rnx" > "$W/rnx2rtkp_$m.log" 2>&1 &
        tools="$tools rnx2rtkp_$m"
      done
      wait
    fi
    sols=()
    for t in $tools; do sols+=(--solution "$W/$t.pos" --label "$t"); done
    "$BIN/ldrn_eval" --truth "$S/truth.csv" --schedule "$S/rover.obs" "${sols[@]}" --json "$W/eval.json" > "$W/eval.txt" 2>&1
    python3 - "$W/eval.json" "$cls" "$seed" "$section" "$share" >> "$CSV" <<'PY'
import json, sys
for e in json.load(open(sys.argv[1])):
    print(",".join([sys.argv[2], sys.argv[3], sys.argv[4], e["label"], str(e["epochs"]), f"{e['P_V']:.6f}", f"{e['P_F']:.6f}",
                    str(e["failures"]), f"{e['wrong_fix_run_max_s']:.1f}", f"{e['d95_3d_m']:.4f}" if e["fixed"] else "", sys.argv[5]]))
PY
  done
done

python3 - "$CSV" "$LENGTH" > "$OUT/results.md" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(f"# Receiver classes on urban-core-drive ({sys.argv[2]})\n")
print("Cells: P_V % / P_F % (wrong fixes) / longest wrong run / d95 3D. `no phase`: share of the rover's code")
print("observations without a carrier phase.\n")
tools = list(dict.fromkeys(r["tool"] for r in rows))
print("| class | seed | no phase | " + " | ".join(tools) + " |")
print("|---|---|---|" + "---|" * len(tools))
for key in dict.fromkeys((r["class"], r["seed"], r["section"]) for r in rows):
    cells = []
    for t in tools:
        r = next((x for x in rows if (x["class"], x["seed"], x["section"]) == key and x["tool"] == t), None)
        if not r:
            cells.append("")
            continue
        d95 = f"{100 * float(r['d95_3d_m']):.1f} cm" if r["d95_3d_m"] else "–"
        cells.append(f"{100 * float(r['P_V']):.2f} / {100 * float(r['P_F']):.3f} ({r['wrong']}) / {r['wrong_run_max_s']} s / {d95}")
    share = next(x["no_phase_share"] for x in rows if (x["class"], x["seed"]) == key[:2])
    seed = key[1] + (" (held back)" if key[2] == "held_back" else "")
    print(f"| {key[0]} | {seed} | {100 * float(share):.0f} % | " + " | ".join(cells) + " |")
PY
cat "$OUT/results.md"
echo "outputs in $OUT"
