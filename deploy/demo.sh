#!/usr/bin/env bash
# The main job, end to end on embedded defaults, in two parts:
#  1. the rover's RTK engine on the bundled real dataset (tests/data/matrtklib_static, MIT), scored
#     by ldrn_eval beside Debian's rnx2rtkp on the same files;
#  2. the network: a short simulated urban drive (ldrn_sim) -> 8 stations -> server (SQLite
#     archive) -> rover over Cyclone DDS on loopback -> ldrn_eval. By default every station runs
#     the software receiver on its own antenna's simulated IF, and so does the rover: the
#     simulator streams each antenna's IF (GPS L1 C/A + SBAS + Galileo E1 B+C, 2.1 Msps ci8)
#     through a FIFO (network.sh --source receiver --rover-source receiver, paced -s auto:
#     60 % of what the machine sustained in the 40 s pre-roll); the rover's receiver wipes the
#     network's fused symbols off (LNAV predictions, observed SBAS: network.sh --rover-wipeoff,
#     default on; LDRN_DEMO_ROVER_WIPEOFF=off for Costas as the stations; its SBAS channels run
#     LDRN_DEMO_SBAS_LAG s, default 0.3, behind the network's clock). Scored beside the same rover
#     receiver's RINEX post-processed (ldrn_rover rtk) against the master station's receiver
#     RINEX as the server archived it (ldrn_server export), and beside the simulator's own
#     RINEX post-processed (the observation-level simulator's receiver). Each station's
#     receiver summary (signals tracked, ephemerides decoded, LNAV predictions published) and
#     the rover receiver's are printed. LDRN_DEMO_STATIONS=rinex replays the simulator's
#     station RINEX instead; LDRN_DEMO_ROVER=rinex replays the simulator's rover RINEX (both
#     rinex: the earlier demo, 10x real time, about a minute). The choice of signals, IF rate
#     and station count, and the measured wall and CPU times: docs/binaries/network.md,
#     "The demo's network part". The rover antenna is calibrated from data first (a static
#     open-sky session of the scenario through ldrn_rover calibrate-pcv,
#     deploy/experiments/calibrate_pcv.sh); the simulator's true PCV table appears only in a
#     labelled comparison run. Error-CDF and gap-CDF plots for both. Builds first if needed.
#
#   deploy/demo.sh [--out DIR]      (default ./out/demo)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$ROOT/out/demo
[ "${1:-}" = "--out" ] && OUT=$2
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
NEED=(ldrn_rover ldrn_eval ldrn_sim ldrn_station ldrn_server)
STATIONS=${LDRN_DEMO_STATIONS:-receiver}
ROVER=${LDRN_DEMO_ROVER:-receiver}
case "$STATIONS" in receiver|rinex) ;; *) echo "demo.sh: LDRN_DEMO_STATIONS=$STATIONS: receiver or rinex" >&2; exit 2;; esac
case "$ROVER" in receiver|rinex) ;; *) echo "demo.sh: LDRN_DEMO_ROVER=$ROVER: receiver or rinex" >&2; exit 2;; esac
for b in "${NEED[@]}"; do
  if [ ! -x "$BUILD_DIR/bin/$b" ]; then
    "$ROOT/deploy/setup.sh"
    cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null  # deploy/test.sh's build type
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
echo "== the network: simulated urban drive -> 8 stations ($STATIONS) -> server -> rover ($ROVER) over DDS (loopback)"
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
NET=(--source "$STATIONS" --rover-source "$ROVER" --rover-wipeoff "${LDRN_DEMO_ROVER_WIPEOFF:-on}")
# The rover's SBAS channels wait this long (data s) behind the network's clock for the fused SBAS
# symbols: their measured age at the rover is p50 0.26 s of data here (docs/binaries/network.md).
[ "$ROVER" = receiver ] && NET+=(--rover-sbas-lag "${LDRN_DEMO_SBAS_LAG:-0.3}")
[ "$STATIONS" = rinex ] && [ "$ROVER" = rinex ] && NET+=(-s 10)
LDRN_BIN=$BUILD_DIR/bin "$ROOT/deploy/network/network.sh" run --scenario "$SIM" "${NET[@]}" -d 35 -r "$OUT/network" --rover-pcv "$PCV"
if [ "$ROVER" = receiver ]; then
  echo "rover receiver (its summary lines in $OUT/network/rover.log):"
  grep -E '^(rover receiver|receiver:|  |ldrn_rover\[rover\]: SBAS wipeoff timing)' "$OUT/network/rover.log" | head -n 14 || true
fi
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
sp = j.get("bit_fusion_spans", {})
if sp:
    late = ", ".join(f"{k} {v}" for k, v in sorted(sp.get("late_disagreeing_symbols_by_station", {}).items()) if v)
    print(f"server bit fusion spans: {sp.get('complete', 0)} complete, {sp.get('by_quorum', 0)} by quorum, "
          f"{sp.get('by_window', 0)} by window, {sp.get('late_streams', 0)} late streams"
          + (f" (late symbols differing from the vote: {late})" if late else ""))
PY
"$BUILD_DIR/bin/ldrn_rover" rtk --quiet --rover "$SIM/rover.obs" --base "$SIM/MAST.obs" --nav "$SIM/nav.rnx" \
  --set rover_pcv_file="$PCV" --out "$OUT/sim_postprocessed.pos"
# Comparison only: the same post-processing handed the simulator's TRUE rover PCV (+ station ANTEX).
"$BUILD_DIR/bin/ldrn_rover" rtk --quiet --rover "$SIM/rover.obs" --base "$SIM/MAST.obs" --nav "$SIM/nav.rnx" \
  --set antex_file="$ROOT/sim/data/trm57971_igs05.atx" --set rover_pcv_file="$SIM/rover_pcv.csv" \
  --out "$OUT/sim_postprocessed_true_pcv.pos"
RX_SOLS=()
if [ "$ROVER" = receiver ]; then
  # The same rover receiver's RINEX post-processed against the master station's observations as
  # the server archived them (with receiver stations: MAST's receiver RINEX).
  T0=$(python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print("%d:%.3f" % (m["gps_week"], m["start_tow_s"]))' "$SIM/manifest.json")
  T1=$(python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print("%d:%.3f" % (m["gps_week"], m["start_tow_s"] + m["duration_s"] + 1))' "$SIM/manifest.json")
  "$BUILD_DIR/bin/ldrn_server" export --archive "$OUT/network/archive.sqlite" --station MAST --from "$T0" --to "$T1" \
    --out "$OUT/network/MAST_archived.obs" > /dev/null
  "$BUILD_DIR/bin/ldrn_rover" rtk --quiet --rover "$OUT/network/rover_rx.obs" --base "$OUT/network/MAST_archived.obs" \
    --nav "$SIM/nav.rnx" --set rover_pcv_file="$PCV" --out "$OUT/rx_postprocessed.pos"
  # (no --fixed-integers: the receivers' carrier phases start at their own integers, not the simulator's)
  RX_SOLS=(--solution "$OUT/rx_postprocessed.pos" --label rx_postprocessed)
fi
echo
echo "== scores (rover PCV calibrated from data; true_pcv_comparison was handed the simulator's true table;"
echo "   postprocessed / true_pcv_comparison: the simulator's rover and MAST RINEX (its observation-level receiver);"
[ "$ROVER" = receiver ] && echo "   rx_postprocessed: the rover receiver's RINEX of this run against MAST as archived ($STATIONS); network_rover: live on IF;"
echo "   P_Fi%: wrong fixes by the simulator's true integers, for the post-processed runs that log their integers)"
"$BUILD_DIR/bin/ldrn_eval" --truth "$SIM/truth.csv" --schedule "$SIM/rover.obs" \
  --true-ambiguities "$SIM/ambiguities.csv" --ambiguity-base MAST \
  --solution "$OUT/sim_postprocessed.pos" --label postprocessed --fixed-integers "$OUT/sim_postprocessed.pos.fixed_dd.csv" \
  --solution "$OUT/sim_postprocessed_true_pcv.pos" --label true_pcv_comparison \
  --fixed-integers "$OUT/sim_postprocessed_true_pcv.pos.fixed_dd.csv" \
  "${RX_SOLS[@]}" \
  --solution "$OUT/network/rover.pos" --label network_rover \
  --json "$OUT/network_scores.json" --plots "$OUT/network_plots"
echo
echo "real data: solutions, diagnostics CSV (<pos>.diag.csv), scores.json, plots/*.png in $OUT"
echo "network:   $OUT/network (rover.pos, NMEA, age of data, logs, status.json), network_plots/*.png"
echo "antenna:   $OUT/pcv (static session, rover_pcv_calibrated.csv, pcv.log with the true-table comparison)"
