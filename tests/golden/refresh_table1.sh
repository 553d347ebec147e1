#!/usr/bin/env bash
# Rewrites the committed Table 1 golden CSV from the current build (issue 10, Show 3), after a
# deliberate change of results:
#
#   tests/golden/refresh_table1.sh [BUILD_DIR] [short|full]     (default ./build, short)
#
# runs `deploy/experiment.sh table1 urban-core-drive --length L` and copies its table1.csv to
# tests/golden/table1_urban_L.csv; then review `git diff tests/golden` and docs/table1.md.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="${1:-$ROOT/build}"
LENGTH="${2:-short}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
# --no-rtklib: the golden is table1.csv alone (rnx2rtkp's rows, rtklib.csv, are checked by the test).
LDRN_BIN="$BUILD/bin" "$ROOT/deploy/experiment.sh" table1 urban-core-drive --length "$LENGTH" --no-rtklib --out "$TMP"
cp "$TMP/table1.csv" "$HERE/table1_urban_$LENGTH.csv"
echo "refresh_table1.sh: rewrote tests/golden/table1_urban_$LENGTH.csv; review git diff tests/golden"
