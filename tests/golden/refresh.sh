#!/usr/bin/env bash
# Rewrites the committed golden files from the current build, after a deliberate numeric change:
#
#   tests/golden/refresh.sh [BUILD_DIR]      (default ./build; needs ldrn_rover, ldrn_eval, ldrn_sim)
#
# then review `git diff tests/golden` (every changed position, status and score) and commit it
# with the change that caused it.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BUILD="${1:-$HERE/../../build}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
"$HERE/run.sh" "$BUILD/bin" "$TMP"
ROOT="$(cd "$HERE/../.." && pwd)"
# Machine paths out of the committed text (the test ignores .pos headers and the JSON "file").
for f in matrtklib_static.pos matrtklib_static.eval.json urban_short.pos urban_short.eval.json; do
  sed -e "s|$TMP/||g" -e "s|$ROOT/||g" "$TMP/$f" > "$HERE/$f"
done
echo "refresh.sh: rewrote tests/golden/{matrtklib_static,urban_short}.{pos,eval.json}; review git diff tests/golden"
