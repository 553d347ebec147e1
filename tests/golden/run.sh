#!/usr/bin/env bash
# The golden runs (CONVENTIONS 13): writes into OUT_DIR the .pos and the ldrn_eval --json of
#  (a) matrtklib_static: the bundled real excerpt (tests/data/matrtklib_static) through
#      `ldrn_rover rtk` with the default options, scored against the surveyed rover point;
#  (b) urban_short: `ldrn_sim run urban-core-drive --length short` (seed 7, 120 s at 5 Hz)
#      post-processed by `ldrn_rover rtk` against MAST with the default options plus the
#      stations' ANTEX entry (no rover PCV table), scored against the simulator's truth and
#      its true integers (P_F_integer).
# Used by golden_test (compares with the committed files) and refresh.sh (rewrites them).
#
#   tests/golden/run.sh BIN_DIR OUT_DIR
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: run.sh BIN_DIR OUT_DIR" >&2; exit 2; }
BIN="$1"; OUT="$2"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$OUT"

D="$ROOT/tests/data/matrtklib_static"
read -r BLAT BLON BH < "$D/base_position.txt" || true  # (no final newline)
read -r TLAT TLON TH < "$D/rover_position.txt" || true
[[ -n "${BH:-}" && -n "${TH:-}" ]] || { echo "run.sh: cannot read $D/{base,rover}_position.txt" >&2; exit 1; }
"$BIN/ldrn_rover" rtk --quiet --rover "$D/rover.obs" --base "$D/base.obs" --nav "$D/base.nav" \
  --base-llh "$BLAT,$BLON,$BH" --out "$OUT/matrtklib_static.pos"
"$BIN/ldrn_eval" --truth-llh "$TLAT,$TLON,$TH" --schedule "$D/rover.obs" --solution "$OUT/matrtklib_static.pos" \
  --label matrtklib_static --json "$OUT/matrtklib_static.eval.json" > /dev/null

SIM="$OUT/sim_urban_short"
"$BIN/ldrn_sim" run urban-core-drive --length short --seed 7 --out "$SIM" > /dev/null
"$BIN/ldrn_rover" rtk --quiet --rover "$SIM/rover.obs" --base "$SIM/MAST.obs" --nav "$SIM/nav.rnx" \
  --set antex_file="$ROOT/sim/data/trm57971_igs05.atx" --out "$OUT/urban_short.pos"
"$BIN/ldrn_eval" --truth "$SIM/truth.csv" --schedule "$SIM/rover.obs" --solution "$OUT/urban_short.pos" \
  --label urban_short --true-ambiguities "$SIM/ambiguities.csv" --ambiguity-base MAST \
  --fixed-integers "$OUT/urban_short.pos.fixed_dd.csv" --json "$OUT/urban_short.eval.json" > /dev/null
