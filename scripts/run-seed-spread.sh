#!/usr/bin/env bash
# The check-stage rows of thesis Tables 4.1 and 4.2 from one run of the
# protocol to the next (docs/evaluation.md, "From one run to the next"):
# fleetmap eval on the symmetric room's walks with seeds 1-12, with the
# merger's matching (config/matching-regularized.txtpb) and with the
# thesis' options, each row per seed beside the thesis' one run.
# Two runs at a time, about 20 s each: about 4 minutes on 2 cores. Writes
# docs/evaluation/seed_spread.md and its picture docs/images/seed_spread.svg.
#   scripts/run-seed-spread.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/eval-jobs.sh
out=docs/evaluation/seed_spread.md
seeds=$(seq 1 12)
configs=(regularized defaults)
scripts/build.sh build >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
eval_jobs_total=$((${#configs[@]} * 12))
args=()
for seed in $seeds; do
  for config in "${configs[@]}"; do
    set_matching "$config"
    dir="$tmp/$config-$seed"
    start_eval "$config, seed $seed" "$dir" --seed "$seed" "${matching[@]}"
    args+=("$config:$seed=$dir")
  done
done
wait_evals
python3 scripts/seed_spread.py --svg=docs/images/seed_spread.svg \
  "--label=regularized=The merger's matching, config/matching-regularized.txtpb" \
  "--label=defaults=The thesis' options, no --config" \
  "${args[@]}" >"$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out" >&2
