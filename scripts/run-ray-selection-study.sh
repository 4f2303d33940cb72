#!/usr/bin/env bash
# Replays the separated selection's parameters on candidates recorded with
# the rays (docs/evaluation.md, "The rays' selection replayed"): fleetmap
# eval --config config/matching-rays-observed.txtpb --candidates on the
# symmetric room, its long tours, the office floor and its long tours, seeds
# 1-12; then scripts/ray_selection_study.py checks that the config's rule
# replayed picks what the check stage picked, sweeps the rule's parameters
# on seeds 1-7 and replays the rules it chooses on seeds 8-12. Writes
# docs/evaluation/ray_selection_study.md. Two runs at a time, about 35 s each,
# and two minutes for the script: about 30 minutes on 2 cores.
#   scripts/run-ray-selection-study.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/eval-jobs.sh
eval_workspace
scenes=(symmetric_room room_tours office_floor office_tours)
eval_jobs_total=$((12 * ${#scenes[@]}))
args=()
for seed in $(seq 1 12); do
  set_name=check
  ((seed <= 7)) && set_name=train
  for scene in "${scenes[@]}"; do
    start_eval "$scene, seed $seed" "$tmp/$scene-$seed" --scenario "config/scenarios/$scene.txtpb" \
      --seed "$seed" --config config/matching-rays-observed.txtpb --candidates
    args+=("$set_name:$scene seed $seed=$tmp/$scene-$seed")
  done
done
wait_evals
out=docs/evaluation/ray_selection_study.md
write_page "$out" python3 scripts/ray_selection_study.py "${args[@]}"
