#!/usr/bin/env bash
# The merger's matching, config/matching-regularized.txtpb, checked with
# fleetmap eval itself on the maps Channel-SLAM makes by default
# (docs/evaluation.md, "Regularized resampling by default"): on the four
# scenes of the selection study (the room's walks and tours, the office
# floor and its tours), seeds 1-3 (which the rule was chosen on, by
# replaying recorded candidates) and 4-7 (which it was not). Then
# scripts/slam_options_study.py writes docs/evaluation/regularized_check.md.
# Two runs at a time, 15-90 s each: about 12 minutes on 2 cores.
#   scripts/run-regularized-check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source scripts/eval-jobs.sh
scenes=(symmetric_room room_tours office_floor office_tours)
eval_jobs_total=$((${#scenes[@]} * 7))
args=()
for scene in "${scenes[@]}"; do
  for seed in 1 2 3 4 5 6 7; do
    group="$scene, seeds 4-7"
    ((seed <= 3)) && group="$scene, seeds 1-3"
    dir="$tmp/$scene-$seed"
    start_eval "$scene, seed $seed" "$dir" --scenario "config/scenarios/$scene.txtpb" \
      --seed "$seed" --config config/matching-regularized.txtpb
    args+=("$group:defaults:regularized:$seed=$dir")
  done
done
wait_evals
out=docs/evaluation/regularized_check.md
python3 scripts/slam_options_study.py --made-by=scripts/run-regularized-check.sh "${args[@]}" >"$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out" >&2
