#!/usr/bin/env bash
# CPU time of the receiver and the IF simulator, two builds side by side on one core (alternating,
# ROUNDS rounds), on the inputs of bench/receiver/README.md "Cold start, the rover with vector
# tracking, and the network stations":
#   bench/receiver/speed_ab.sh BEFORE_BIN_DIR AFTER_BIN_DIR OUT_DIR [ROUNDS]
# BIN_DIR holds ldrn_receiver and ldrn_sim (e.g. a copy of build/bin at each commit). OUT_DIR gets
# the IF (made once with AFTER's binaries: full_station_set.sh --duration 20 and 30 s of
# urban-core-drive MAST at 2.1 Msps), each run's RINEX/JSON and the CPU seconds (user + sys).
# Prints one line per run (name, CPU s, load average) and whether before's and after's RINEX and
# simulated IF are identical.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
B=$1 A=$2 OUT=$3 ROUNDS=${4:-2}
mkdir -p "$OUT"; cd "$OUT"
NAV=$ROOT/sim/data/SEPT1890.23P
MAST_XYZ=-3810440.7465,3566411.8480,3654163.5751   # urban-core-drive MAST (its RINEX header)
SIMARGS=(if urban-core-drive --length short --receiver MAST --from-s -40 --seconds 30 --rate-hz 2.1e6 --bandwidth-hz 1.995e6 --signals G1C,S1C,E1X)
[ -f full/l1.sigmf-meta ] || "$ROOT/bench/receiver/full_station_set.sh" --out "$OUT/full" --duration 20 --if-only --build "$(dirname "$A")" > /dev/null
[ -f mast.sigmf-meta ] || nice -n 5 "$A/ldrn_sim" "${SIMARGS[@]}" --out "$OUT/mast" > /dev/null
printf 'signals = ["G1C", "S1C", "E1X"]\nchannels = 24\nsbas_prns = [122,130,137,143]\n' > receiver.toml
FULL=(--if full/l1.sigmf-meta --if full/l2.sigmf-meta --set 'signals=["G1C","E1X","S1C","G2X"]' --set channels=28 --set 'sbas_prns=[122,130,137,143]')
t() { local name=$1; shift; /usr/bin/time -f "%U %S" -o "$name.time" "$@" > "$name.out" 2> "$name.err"
      echo "$name cpu_s=$(awk '{print $1 + $2}' "$name.time") load=$(cut -d' ' -f1 /proc/loadavg)"; }
for r in $(seq "$ROUNDS"); do
  for v in before after; do
    D=$B; [ $v = after ] && D=$A
    t full_${v}_$r taskset -c 0 "$D/ldrn_receiver" "${FULL[@]}" --position=-6281278.160,1107558.813,0.000 --rinex full_$v.obs --json full_${v}_$r.json
    t rover_${v}_$r taskset -c 0 "$D/ldrn_receiver" "${FULL[@]}" --nav "$NAV" --set vector=true --set channel.carrier_adaptive=true \
      --set wipeoff.own_decisions=true --rinex rover_$v.obs --json rover_${v}_$r.json
    t sim_${v}_$r taskset -c 0 "$D/ldrn_sim" "${SIMARGS[@]}" --out "$OUT/mast_$v"
    t st_${v}_$r taskset -c 0 "$D/ldrn_receiver" --if mast.sigmf-meta --config receiver.toml --position=$MAST_XYZ --rinex st_$v.obs --json st_${v}_$r.json
  done
done
for x in full rover st; do cmp -s ${x}_before.obs ${x}_after.obs && echo "$x: RINEX identical" || echo "$x: RINEX DIFFERS"; done
cmp -s mast_before.sigmf-data mast_after.sigmf-data && echo "sim: IF identical" || echo "sim: IF DIFFERS"
