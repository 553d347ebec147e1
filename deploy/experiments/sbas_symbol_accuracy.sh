#!/usr/bin/env bash
# Show 5 of issue 8: the SBAS symbols ldrn_station publishes as demodulated by its software
# receiver, against what the simulated satellites transmitted, per C/N0, beside coherent BPSK
# theory; and the latency from a symbol's last sample to its publication (DDS write).
#   deploy/experiments/sbas_symbol_accuracy.sh [OUT_DIR]
# Environment: DURATION (s of IF, default 60), CN0 (dB-Hz of the GEOs in view, in PRN order,
# default 30,32,34,36,38) applied STEP s after the start (default 8: before it the GEOs are at
# 41-45 dB-Hz so the receiver acquires and syncs them; the step is an attenuation; symbols of the
# second after the step are not scored), BATCH (symbols per batch, 25), MAX_LATENCY (s, 0.1), CORRECTED (false),
# SEED (IF noise, 1), DOMAIN (DDS domain, 77).
# Steps: ldrn_ifgen renders GPS L1 C/A + SBAS L1 at 4 Msps (Tokyo, SEPT1890.23P, 2023-07-08
# 04:30 GPST: 9 GPS, 5 GEOs), each GEO at its own fixed C/N0 (--sbas-cn0), and logs the
# transmitted symbols (if.navsym.txt); ldrn_station runs the receiver on the recording paced at
# its sample rate ([source] realtime, so latencies are wall-clock ones) and logs every stream it
# publishes ([symbols] published_log); sbas_symbol_accuracy.py compares; gnuplot draws
# OUT_DIR/sbas_symbol_accuracy.png. One receiver run: DURATION s of wall time, a few s of CPU.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
out=${1:-$(mktemp -d /tmp/sbas_symbols.XXXXXX)}
mkdir -p "$out"
out=$(cd "$out" && pwd)
bin=${LDRN_BIN:-build/bin}
for b in ldrn_ifgen ldrn_station; do
  [[ -x $bin/$b ]] || { echo "build it first: cmake --build build --target ldrn_ifgen_app ldrn_station" >&2; exit 2; }
done
dur=${DURATION:-60}
start_tow=534600
cn0=${CN0:-30,32,34,36,38}

nice -n 5 "$bin/ldrn_ifgen" --nav sim/data/SEPT1890.23P --llh 35.68,139.77,40 --start-week 2269 --start-tow $start_tow \
  --duration "$dur" --rate 4e6 --format ci8 --systems GS --sbas-cn0 "$cn0" --sbas-cn0-after "${STEP:-8}" --seed "${SEED:-1}" --out "$out/if" \
  > "$out/ifgen.log"
prns=$(sed -n 's/^sbas_cn0 S\([0-9][0-9]\) .*/1\1/p' "$out/ifgen.log" | paste -sd, -)
cat > "$out/receiver.toml" <<EOF
signals = ["G1C", "S1C"]
channels = 16
sbas_prns = [$prns]
EOF
cat > "$out/station.toml" <<EOF
[station]
id = "SBAS1"
arp_llh = [35.68, 139.77, 40.0]
[dds]
domain_id = ${DOMAIN:-77}
[publish]
lnav_predictions = false
[symbols]
signals = ["S1C"]
batch_symbols = ${BATCH:-25}
max_latency_s = ${MAX_LATENCY:-0.1}
corrected = ${CORRECTED:-false}
published_log = "published.txt"
[source]
kind = "sigmf"
paths = ["if.sigmf-meta"]
realtime = true
receiver_config = "receiver.toml"
EOF
rm -f "$out/published.txt"
CYCLONEDDS_URI=file://$root/deploy/dds/loopback.xml nice -n 5 /usr/bin/time -v "$bin/ldrn_station" --config "$out/station.toml" \
  2> "$out/station.log"
grep -E "User time|Elapsed" "$out/station.log" | sed 's/^\s*/station: /'
python3 deploy/experiments/sbas_symbol_accuracy.py --sent "$out/if.navsym.txt" --published "$out/published.txt" \
  --ifgen-log "$out/ifgen.log" --from-tow $((start_tow + ${STEP:-8} + 1)) --station-log "$out/station.log" --dat "$out/ser.dat" --latency-dat "$out/latency.dat" \
  | tee "$out/table.md"
if command -v gnuplot > /dev/null; then
  gnuplot -e "data='$out/ser.dat'; lat='$out/latency.dat'; out='$out/sbas_symbol_accuracy.png'" \
    deploy/experiments/sbas_symbol_accuracy.gp
  echo "figure: $out/sbas_symbol_accuracy.png"
fi
