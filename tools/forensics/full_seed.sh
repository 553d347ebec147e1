#!/usr/bin/env bash
# One urban-core-drive --length full seed through ldrn_sim, ldrn_rover rtk (epoch, persistent and
# --profile paper) and ldrn_eval; prints one line per run (issue 11 Show 3/4).
# Usage: tools/forensics/full_seed.sh SEED OUT [SCENARIO] [-- extra ldrn_rover --set args]
# B (bin dir) defaults to build/bin; SKIP_SIM=1 reuses OUT/sim; RUNS="epoch persistent paper".
set -euo pipefail
seed=$1; out=$2; shift 2
scen=urban-core-drive
if [[ $# -gt 0 && $1 != -- ]]; then scen=$1; shift; fi
[[ $# -gt 0 && $1 == -- ]] && shift
extra=("$@")
B=${B:-build/bin}
RUNS=${RUNS:-"epoch persistent paper"}
mkdir -p "$out"
if [[ -z ${SKIP_SIM:-} ]]; then
  nice -n 5 "$B/ldrn_sim" run "$scen" --length full --seed "$seed" --out "$out/sim" > "$out/sim.log" 2>&1
fi
s=$out/sim
for r in $RUNS; do
  args=(--set antex_file=sim/data/trm57971_igs05.atx --set rover_pcv_file=$s/rover_pcv.csv)
  case $r in
    epoch) ;;
    persistent) args+=(--set ambiguity_mode=persistent) ;;
    paper) args=(--profile paper "${args[@]}") ;;
  esac
  nice -n 5 "$B/ldrn_rover" rtk --quiet --rover $s/rover.obs --base $s/MAST.obs --nav $s/nav.rnx "${args[@]}" "${extra[@]}" \
    --out "$out/$r.pos" > "$out/$r.log" 2>&1
  "$B/ldrn_eval" --truth $s/truth.csv --schedule $s/rover.obs --solution "$out/$r.pos" --true-ambiguities $s/ambiguities.csv \
    --ambiguity-base MAST --fixed-integers "$out/$r.pos.fixed_dd.csv" --json "$out/$r.json" > "$out/$r.eval" 2>&1
  python3 - "$out/$r.json" "$seed" "$r" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))[0]
print(f"seed {sys.argv[2]:>3} {sys.argv[3]:<10} P_V {100*d['P_V']:6.2f} P_F {100*d['P_F']:6.2f} P_Fi {100*(d['P_F_integer'] or 0):6.2f} "
      f"d95 {100*d['d95_3d_m']:8.2f} cm runs {d['wrong_fix_runs']:4d} longest {d['wrong_fix_run_max_s']:6.1f} s fixed {d['fixed']}")
PY
done
