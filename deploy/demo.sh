#!/usr/bin/env bash
# The main job, end to end on an embedded default: the rover's RTK engine on the bundled real
# dataset (tests/data/matrtklib_static, MIT), scored by ldrn_eval beside Debian's rnx2rtkp on the
# same files, with error-CDF and gap-CDF plots. Builds first if needed.
#
#   deploy/demo.sh [--out DIR]      (default ./out/demo)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$ROOT/out/demo
[ "${1:-}" = "--out" ] && OUT=$2
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
if [ ! -x "$BUILD_DIR/bin/ldrn_rover" ] || [ ! -x "$BUILD_DIR/bin/ldrn_eval" ]; then
  "$ROOT/deploy/setup.sh"
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target ldrn_rover ldrn_eval
fi
mkdir -p "$OUT"
D=$ROOT/tests/data/matrtklib_static
read -r BLAT BLON BH < "$D/base_position.txt" || true
read -r TLAT TLON TH < "$D/rover_position.txt" || true

echo "== ldrn_rover rtk, the paper's configuration (C/N0 >= 37.5 dB-Hz, GPS L1+L2C, Galileo E1, SBAS)"
"$BUILD_DIR/bin/ldrn_rover" rtk --rover "$D/rover.obs" --base "$D/base.obs" --nav "$D/base.nav" \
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
echo "solutions, diagnostics CSV (<pos>.diag.csv), scores.json and plots/*.png in $OUT"
