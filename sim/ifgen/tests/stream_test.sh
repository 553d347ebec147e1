#!/usr/bin/env bash
# Streaming mode: `ldrn_ifgen --out -` writes exactly duration * rate * 2 bytes (ci8) to stdout.
set -euo pipefail
IFGEN=$1
NAV=sim/data/SEPT1890.23P  # bundled (cwd = source dir)
[ -f "$NAV" ] || { echo "SKIP: $NAV absent"; exit 77; }
n=$("$IFGEN" --nav "$NAV" --start-week 2269 --start-tow 534600 --duration 0.02 --out - 2>/dev/null | wc -c)
echo "bytes: $n"
[ "$n" -eq 200000 ]
n16=$("$IFGEN" --nav "$NAV" --start-week 2269 --start-tow 534600 --duration 0.01 --format ci16 --out - 2>/dev/null | wc -c)
echo "bytes ci16: $n16"
[ "$n16" -eq 200000 ]
