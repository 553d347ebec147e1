#!/usr/bin/env bash
# The live rover's latency from an epoch's last sample to its Solution, on IF (issue 10 Show 4).
#
#   bench/receiver/rover_latency.sh --if-dir DIR [--out DIR] [--bin DIR] [--l1-only] [--unpaced]
#                                   [--domain N] [-- EXTRA ldrn_rover live ARGS]
#
# DIR holds l1.sigmf-meta and l2.sigmf-meta (bench/receiver/full_station_set.sh --if-only --out DIR
# [--duration 60]: 33 signals, two bands at 5 Msps ci8). Writes the rover's configuration into
# --out (default: a temporary directory):
#   rx.toml     the receiver: signals G1C E1X S1C G2X (G1C E1X S1C with --l1-only), 28 channels per
#               band, the four GEOs, vector tracking, adaptive carrier tiers, own-decision wipeoff
#               (the rover flags of bench/receiver/README.md)
#   rover.toml  [source] kind = "sigmf" on the two files (L1 alone with --l1-only), realtime = true
#               (the samples at the front end's pace; --unpaced: as fast as the CPU allows),
#               receiver_config = rx.toml; DDS domain --domain (91) with no server on it: no base,
#               no RTK solution (status "none"), so the engine's share is small; start_timeout_s 1
# and runs, with CYCLONEDDS_URI pinned to loopback (deploy/dds/loopback.xml), at nice 5:
#   ldrn_rover live --config rover.toml --speed 1000 --out OUT/paced.pos
# then prints the rover receiver's latency lines (docs/binaries/ldrn_rover.md, "summary lines") and
# the CPU time (user + sys). One run is 60 s of wall time on the 60 s IF.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
IFDIR="" OUT="" BIN="$ROOT/build/bin" L1ONLY=0 REALTIME=true DOMAIN=91
EXTRA=()
while [ $# -gt 0 ]; do
  case "$1" in
    --if-dir) IFDIR=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --bin) BIN=$2; shift 2 ;;
    --l1-only) L1ONLY=1; shift ;;
    --unpaced) REALTIME=false; shift ;;
    --domain) DOMAIN=$2; shift 2 ;;
    --) shift; EXTRA=("$@"); break ;;
    *) echo "usage: $0 --if-dir DIR [--out DIR] [--bin DIR] [--l1-only] [--unpaced] [--domain N] [-- ARGS]" >&2; exit 2 ;;
  esac
done
[ -n "$IFDIR" ] && [ -f "$IFDIR/l1.sigmf-meta" ] || { echo "--if-dir: no l1.sigmf-meta in '$IFDIR'" >&2; exit 2; }
[ -x "$BIN/ldrn_rover" ] || { echo "missing $BIN/ldrn_rover (cmake --build build --target ldrn_rover)" >&2; exit 2; }
if [ -z "$OUT" ]; then OUT=$(mktemp -d "${TMPDIR:-/tmp}/ldrn_rover_latency.XXXXXX"); else mkdir -p "$OUT"; fi
if [ $L1ONLY = 1 ]; then
  SIGNALS='["G1C", "E1X", "S1C"]' PATHS="[\"$IFDIR/l1.sigmf-meta\"]"
else
  [ -f "$IFDIR/l2.sigmf-meta" ] || { echo "--if-dir: no l2.sigmf-meta (or --l1-only)" >&2; exit 2; }
  SIGNALS='["G1C", "E1X", "S1C", "G2X"]' PATHS="[\"$IFDIR/l1.sigmf-meta\", \"$IFDIR/l2.sigmf-meta\"]"
fi
cat > "$OUT/rx.toml" <<EOF
signals = $SIGNALS
channels = 28
sbas_prns = [122, 130, 137, 143]
vector = true
[channel]
carrier_adaptive = true
[wipeoff]
own_decisions = true
EOF
cat > "$OUT/rover.toml" <<EOF
[live]
rover_id = "rover"
start_timeout_s = 1.0
[dds]
domain_id = $DOMAIN
[source]
kind = "sigmf"
paths = $PATHS
realtime = $REALTIME
receiver_config = "$OUT/rx.toml"
EOF
export CYCLONEDDS_URI="file://$ROOT/deploy/dds/loopback.xml"
/usr/bin/time -f "%U %S %e" -o "$OUT/time.txt" nice -n 5 "$BIN/ldrn_rover" live --config "$OUT/rover.toml" --speed 1000 \
  --out "$OUT/paced.pos" "${EXTRA[@]}" > "$OUT/live.log" 2>&1
grep "latency" "$OUT/live.log"
echo "cpu_s=$(awk '{print $1 + $2}' "$OUT/time.txt") wall_s=$(awk '{print $3}' "$OUT/time.txt") load_average=$(cut -d' ' -f1-3 /proc/loadavg) out=$OUT"
