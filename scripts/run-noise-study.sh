#!/usr/bin/env bash
# How the check stage's rows depend on the sensors' noise (docs/evaluation.md,
# "The sensors' noise" and "The room at the thesis' scale"): fleetmap eval on
# the symmetric room's walks, its long tours and the room at the thesis'
# scale (symmetric_room_22m), seeds 1-3, with the thesis' options (no --config) and the
# merger's (config/matching-regularized.txtpb), every sensor noise scaled
# by 1, 0.5, 0.25 and 0 (--noise-scale; the filter keeps its defaults); then
# scripts/noise_study.py writes docs/evaluation/noise_study.md. Two runs at a
# time, 15-60 s each: about 18 minutes on 2 cores.
#   scripts/run-noise-study.sh
set -euo pipefail
cd "$(dirname "$0")/.."
eval_workspace
runs=()
for scene in symmetric_room room_tours symmetric_room_22m; do
  for factor in 1 0.5 0.25 0; do
    for config in defaults regularized; do
      for seed in 1 2 3; do runs+=("$scene $factor $config $seed"); done
    done
  done
done
source scripts/eval-jobs.sh
eval_jobs_total=${#runs[@]}
args=()
for run in "${runs[@]}"; do
  read -r scene factor config seed <<<"$run"
  set_matching "$config"
  dir="$tmp/$scene-$factor-$config-$seed"
  start_eval "$scene, noise x$factor, $config, seed $seed" "$dir" \
    --scenario "config/scenarios/$scene.txtpb" --seed "$seed" "${matching[@]}" \
    --noise-scale "$factor"
  args+=("$scene:$factor:$config:$seed=$dir")
done
wait_evals
out=docs/evaluation/noise_study.md
write_page "$out" python3 scripts/noise_study.py "${args[@]}"
