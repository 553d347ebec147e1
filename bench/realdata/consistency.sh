#!/usr/bin/env bash
# Bench step (issue 11): are the engine's test statistics distributed as its model says on real
# data? For each real pair with a surveyed rover position (matrtklib_static: mm truth;
# cssrlib_2021078: truth good to 3-4 cm, so fixed-correct = within 0.10 m there), clean and under
# the bench's street-canyon blockage (seeds below), `ldrn_rover consistency --open-tests` collects the
# float NIS (~χ²(dof)), every code w-test value (~N(0,1)) and the integer-fit statistic q(ň₁)
# (~χ²(n)) on fixed-correct epochs, for the defaults and the RTKLIB-equivalent config, each with the
# configured σ and with the noise model `ldrn_rover calibrate-noise` fits to the same clean file
# (in-sample: the model is judged on the data it was fitted to; the blockage seeds are other epochs
# of the same receivers only in part). consistency.py writes the quantile table and a Q-Q PNG.
#
#   bench/realdata/consistency.sh [--out DIR] [--seeds "1 2"] [--datasets "matrtklib_static cssrlib_2021078"]
#                                 [--models "configured calibrated online"]
#
# Models: configured (the config's σ), calibrated (the calibrate-noise file, in-sample), online
# (the configured σ scaled by the engine's online variance factors, `--set variance_factor=true`:
# out of sample by construction, the factors are estimated from the run's own past epochs),
# unfloored (the same with the factors' floors at 1e-4: the estimator alone).
#
# Outputs in DIR (default a new /tmp/ldrn_consistency.XXXXXX): consistency.md (table),
# consistency.csv, consistency.png (normal-score Q-Q per statistic), runs/<dataset>/<scenario>/…
# Needs build/bin/{ldrn_rover,ldrn_rinex_degrade}, python3, gnuplot. Exit 77 without ../shared/data.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
SHARED=${LDRN_SHARED_DATA:-$ROOT/../shared/data}
OUT=; SEEDS="1 2"; DATASETS="matrtklib_static cssrlib_2021078"; MODELS="configured calibrated online"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --datasets) DATASETS=$2; shift 2 ;;
    --models) MODELS=$2; shift 2 ;;
    -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
    *) echo "consistency.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -d "$SHARED" ] || { echo "consistency.sh: $SHARED absent: no real data, skipped" >&2; exit 77; }
[ -n "$OUT" ] || OUT=$(mktemp -d /tmp/ldrn_consistency.XXXXXX)
mkdir -p "$OUT/runs"
RC=$ROOT/deploy/configs/rtklib_equivalent.toml
for ds in $DATASETS; do
  case "$ds" in
    matrtklib_static)
      D=$SHARED/matrtklib_static; read -r BLAT BLON BH < "$D/base_position.txt" || true
      read -r TLAT TLON TH < "$D/rover_position.txt" || true
      ROVER=$D/rover.obs; BASE=$D/base.obs; NAVS=("$D/base.nav"); MAXERR=0.05
      BASE_ARG="--base-llh=$BLAT,$BLON,$BH"; KNOWN="--rover-llh=$TLAT,$TLON,$TH"; RX="--rx-llh=$TLAT,$TLON,$TH" ;;
    cssrlib_2021078)
      D=$SHARED/cssrlib_2021078; ROVER=$D/SEPT078M1.21O; BASE=$D/3034078M1.21O; NAVS=("$D/SEPT078M.21P"); MAXERR=0.10
      BASE_ARG="--base-ecef=-3959400.631,3385704.533,3667523.111"
      KNOWN="--rover-ecef=-3962108.673,3381309.574,3668678.638"; RX="--rx-ecef=-3962108.673,3381309.574,3668678.638" ;;
    *) echo "consistency.sh: no surveyed rover position for $ds" >&2; exit 2 ;;
  esac
  W=$OUT/runs/$ds; mkdir -p "$W"
  # The noise models, fitted on the clean file with each config's signals.
  for cfg in default rtklib_cfg; do
    C=(); [ $cfg = rtklib_cfg ] && C=(--config "$RC")
    "$BIN/ldrn_rover" calibrate-noise "${C[@]}" --rover "$ROVER" --base "$BASE" "${NAVS[@]/#/--nav=}" "$BASE_ARG" "$KNOWN" \
      --max-fix-error-m $MAXERR --out "$W/noise_$cfg.csv" 2> "$W/noise_$cfg.log"
  done
  for sc in clean $SEEDS; do
    S=$W/$sc; mkdir -p "$S"; R=$ROVER
    if [ "$sc" != clean ]; then
      "$BIN/ldrn_rinex_degrade" --obs "$ROVER" "${NAVS[@]/#/--nav=}" "$RX" --seed "$sc" --out "$S/rover.obs" \
        --report "$S/degrade.json" 2> "$S/degrade.log"
      R=$S/rover.obs
    fi
    for cfg in default rtklib_cfg; do
      C=(); [ $cfg = rtklib_cfg ] && C=(--config "$RC")
      for model in $MODELS; do
        M=()
        case $model in
          calibrated) M=(--set "noise_model_file=$W/noise_$cfg.csv") ;;
          online) M=(--set variance_factor=true) ;;  # the configured σ scaled by the online variance factors
          unfloored) M=(--set variance_factor=true --set variance_factor_code_min=1e-4 --set variance_factor_phase_min=1e-4) ;;
        esac
        "$BIN/ldrn_rover" consistency --open-tests "${C[@]}" "${M[@]}" --rover "$R" --base "$BASE" "${NAVS[@]/#/--nav=}" \
          "$BASE_ARG" "$KNOWN" --max-fix-error-m $MAXERR --out "$S/${cfg}_$model" > "$S/${cfg}_$model.txt" 2> "$S/${cfg}_$model.log" \
          || echo "consistency $ds $sc $cfg $model: exit $? (no fixed-correct epoch?)" >> "$S/${cfg}_$model.log"
      done
    done
    echo "  $ds $sc done"
  done
done
python3 "$ROOT/bench/realdata/consistency.py" "$OUT"
echo "table: $OUT/consistency.md, $OUT/consistency.csv, $OUT/consistency.png"
