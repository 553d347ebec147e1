#!/usr/bin/env bash
# Benchmark: observation-level generation of the full-length (~1.8 h drive + 14 min static)
# urban-core-drive route at 5 Hz for the rover + 2 stations (master, alternate), against the
# 60 s budget of issue 3. Prints wall seconds, simulated seconds and the ratio to the budget.
# Usage: sim/bench/bench_sim_obs.sh [BUILD_DIR]   (run from the repository root)
set -euo pipefail
BUILD=${1:-build}
SIM="$BUILD/bin/ldrn_sim"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
sed 's/^write_network = true /write_network = false/' sim/scenarios/urban-core-drive.toml > "$TMP/bench.toml"
start=$(date +%s.%N)
"$SIM" run "$TMP/bench.toml" --length full --out "$TMP/out" > /dev/null
end=$(date +%s.%N)
dur=$(python3 -c "import json;print(json.load(open('$TMP/out/manifest.json'))['duration_s'])")
python3 - "$start" "$end" "$dur" <<'PY'
import sys
s, e, d = map(float, sys.argv[1:4])
w = e - s
print(f"bench_sim_obs: {d:.0f} s of route (rover + 2 stations, 5 Hz) in {w:.1f} s wall; "
      f"ratio to the 60 s budget {w/60:.2f}; {d/w:.0f}x real time")
PY
