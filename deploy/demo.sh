#!/usr/bin/env bash
# The main job, end to end on embedded defaults, in two parts:
#  1. the rover's RTK engine on the bundled real dataset (tests/data/matrtklib_static, MIT), scored
#     by ldrn_eval beside Debian's rnx2rtkp on the same files;
#  2. the network: a short simulated urban drive (ldrn_sim) → 8 stations replaying the
#     simulator's station RINEX (10× real time) → server (SQLite archive) →
#     rover over Cyclone DDS on loopback → ldrn_eval, beside the rover's RINEX post-processed
#     against the simulator's master-station RINEX. The rover replays the
#     simulator's RINEX (its own receiver is a later issue). `LDRN_DEMO_STATIONS=receiver` runs
#     each station's software receiver on its own antenna's simulated IF instead (GPS L1 C/A +
#     SBAS + Galileo E1, 2.1 Msps, piped from `ldrn_sim if`; network.sh --source receiver). It is
#     not the default yet: on an idle machine the network rover fixed 2 of 613 epochs. Two causes
#     were found and fixed (docs/receiver.md, "The network on receiver stations"): the rover stayed
#     on the first station on line (NW04, 21.9 km) instead of MAST (1.8 km), and MAST's receiver
#     lost G06 to a carrier false lock after pull-in, without which the urban rover never fixes.
#     Post-processing against our receiver's MAST RINEX fixes 39.15 % again; the live network on
#     an idle machine is still to be re-measured before it becomes the default. With receiver
#     stations their summary (signals tracked, ephemerides decoded, LNAV predictions published)
#     is printed. The rover antenna is calibrated from data first (a static open-sky
#     session of the scenario through ldrn_rover calibrate-pcv, deploy/experiments/calibrate_pcv.sh);
#     the simulator's true PCV table appears only in a labelled comparison run. Error-CDF and
#     gap-CDF plots for both. Builds first if needed.
#
#   deploy/demo.sh [--out DIR]      (default ./out/demo)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$ROOT/out/demo
[ "${1:-}" = "--out" ] && OUT=$2
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
NEED=(ldrn_rover ldrn_eval ldrn_sim ldrn_station ldrn_server)
STATIONS=${LDRN_DEMO_STATIONS:-rinex}
for b in "${NEED[@]}"; do
  if [ ! -x "$BUILD_DIR/bin/$b" ]; then
    "$ROOT/deploy/setup.sh"
    cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
    cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${NEED[@]}" ldrn_sim_app
    break
  fi
done
mkdir -p "$OUT"
D=$ROOT/tests/data/matrtklib_static
read -r BLAT BLON BH < "$D/base_position.txt" || true
read -r TLAT TLON TH < "$D/rover_position.txt" || true

echo "== ldrn_rover rtk --profile paper: exactly the paper's engine (C/N0 >= 37.5 dB-Hz, GPS L1+L2C, Galileo E1, SBAS)"
"$BUILD_DIR/bin/ldrn_rover" rtk --profile paper --rover "$D/rover.obs" --base "$D/base.obs" --nav "$D/base.nav" \
  --base-llh "$BLAT,$BLON,$BH" --out "$OUT/ldrn_paper.pos"
echo
echo "== side by side with rnx2rtkp (RTKLIB-equivalent settings: deploy/configs/rtklib_equivalent.toml)"
BIN=$BUILD_DIR/bin "$ROOT/deploy/compare_rtklib.sh" bundled --out "$OUT/compare" | tail -n +2
echo
echo "== all solutions, one scorer"
SOLS=(--solution "$OUT/ldrn_paper.pos" --label ldrn_paper --solution "$OUT/compare/ldrn.pos" --label ldrn_rtklib_cfg)
[ -f "$OUT/compare/rtklib.pos" ] && SOLS+=(--solution "$OUT/compare/rtklib.pos" --label rnx2rtkp)
"$BUILD_DIR/bin/ldrn_eval" --truth-llh "$TLAT,$TLON,$TH" --schedule "$D/rover.obs" "${SOLS[@]}" \
  --json "$OUT/scores.json" --plots "$OUT/plots"

echo
echo "== the network: simulated urban drive -> 8 stations ($STATIONS) -> server -> rover over DDS (loopback)"
SIM=$OUT/sim
"$BUILD_DIR/bin/ldrn_sim" run urban-core-drive --length short --out "$SIM"
"$BUILD_DIR/bin/ldrn_sim" stats urban-core-drive --length short | head -1
echo
echo "== the rover antenna calibrated from data: a 600 s static open-sky session of the scenario -> ldrn_rover calibrate-pcv"
LDRN_BIN=$BUILD_DIR/bin "$ROOT/deploy/experiments/calibrate_pcv.sh" urban-core-drive --length short --out "$OUT/pcv" \
  > "$OUT/pcv.log" 2>&1 || { cat "$OUT/pcv.log" >&2; exit 1; }
sed -n '/^calibrated/,$p' "$OUT/pcv.log"
PCV=$OUT/pcv/rover_pcv_calibrated.csv
echo
if [ "$STATIONS" = rinex ]; then NET=(--source rinex -s 10); else NET=(--source "$STATIONS"); fi
LDRN_BIN=$BUILD_DIR/bin "$ROOT/deploy/network/network.sh" run --scenario "$SIM" "${NET[@]}" -d 35 -r "$OUT/network" --rover-pcv "$PCV"
python3 - "$OUT/network/status.json" <<'PY'
import json, sys
try:
    j = json.load(open(sys.argv[1]))
except (OSError, ValueError) as e:
    sys.exit(f"no server status: {e}")
for kind, f in j.get("bit_fusion", {}).items():
    out = ", ".join(f"{k} {v}" for k, v in sorted(f["outvoted_symbols_by_station"].items()) if v)
    print(f"server bit fusion ({kind}): {f['fused_streams']} streams voted from {f['input_streams']} station streams, "
          f"{f['disagreeing_symbols']} of {f['symbols']} symbols disagreed" + (f" (outvoted: {out})" if out else ""))
PY
"$BUILD_DIR/bin/ldrn_rover" rtk --quiet --rover "$SIM/rover.obs" --base "$SIM/MAST.obs" --nav "$SIM/nav.rnx" \
  --set rover_pcv_file="$PCV" --out "$OUT/sim_postprocessed.pos"
# Comparison only: the same post-processing handed the simulator's TRUE rover PCV (+ station ANTEX).
"$BUILD_DIR/bin/ldrn_rover" rtk --quiet --rover "$SIM/rover.obs" --base "$SIM/MAST.obs" --nav "$SIM/nav.rnx" \
  --set antex_file="$ROOT/sim/data/trm57971_igs05.atx" --set rover_pcv_file="$SIM/rover_pcv.csv" \
  --out "$OUT/sim_postprocessed_true_pcv.pos"
echo
echo "== scores (rover PCV calibrated from data; true_pcv_comparison was handed the simulator's true table;"
echo "   P_Fi%: wrong fixes by the simulator's true integers, for the post-processed runs that log their integers)"
"$BUILD_DIR/bin/ldrn_eval" --truth "$SIM/truth.csv" --schedule "$SIM/rover.obs" \
  --true-ambiguities "$SIM/ambiguities.csv" --ambiguity-base MAST \
  --solution "$OUT/sim_postprocessed.pos" --label postprocessed --fixed-integers "$OUT/sim_postprocessed.pos.fixed_dd.csv" \
  --solution "$OUT/sim_postprocessed_true_pcv.pos" --label true_pcv_comparison \
  --fixed-integers "$OUT/sim_postprocessed_true_pcv.pos.fixed_dd.csv" \
  --solution "$OUT/network/rover.pos" --label network_rover \
  --json "$OUT/network_scores.json" --plots "$OUT/network_plots"
echo
echo "real data: solutions, diagnostics CSV (<pos>.diag.csv), scores.json, plots/*.png in $OUT"
echo "network:   $OUT/network (rover.pos, NMEA, age of data, logs, status.json), network_plots/*.png"
echo "antenna:   $OUT/pcv (static session, rover_pcv_calibrated.csv, pcv.log with the true-table comparison)"
