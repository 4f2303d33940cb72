#!/usr/bin/env bash
# The merger's matching, config/matching-regularized.txtpb, checked with
# fleetmap eval itself on the maps Channel-SLAM makes by default
# (docs/evaluation.md, "Regularized resampling by default"): on the four
# scenes of the selection study (the room's walks and tours, the office
# floor and its tours), seeds 1-3 (which the rule was chosen on, by
# replaying recorded candidates) and 4-7 (which it was not). Then
# scripts/slam_options_study.py writes docs/evaluation/regularized_check.md.
# Two runs at a time, 15-90 s each: about 12 minutes on 2 cores.
# Arguments are passed to every fleetmap eval run (SLAM options, e.g.
# --count-before-first-sighting); with any, the page goes to
# docs/evaluation/selection-slam-options/NAME/regularized_check.md instead,
# beside the selection study's pages of the same arguments (NAME as
# scripts/run-selection-study.sh makes it), its column named by them.
#   scripts/run-regularized-check.sh [FLEETMAP-EVAL-FLAG...]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/eval-jobs.sh
extra=("$@")
out=docs/evaluation/regularized_check.md
variant=defaults
variant_label=()
if ((${#extra[@]})); then
  name=$(flags_name "${extra[@]}")
  mkdir -p "docs/evaluation/selection-slam-options/$name"
  out=docs/evaluation/selection-slam-options/$name/regularized_check.md
  variant=$name
  variant_label=("--variant=$name=\`${extra[*]}\`")
fi
eval_workspace
scenes=(symmetric_room room_tours office_floor office_tours)
eval_jobs_total=$((${#scenes[@]} * 7))
args=()
for scene in "${scenes[@]}"; do
  for seed in 1 2 3 4 5 6 7; do
    group="$scene, seeds 4-7"
    ((seed <= 3)) && group="$scene, seeds 1-3"
    dir="$tmp/$scene-$seed"
    start_eval "$scene, seed $seed" "$dir" --scenario "config/scenarios/$scene.txtpb" \
      --seed "$seed" --config config/matching-regularized.txtpb "${extra[@]}"
    args+=("$group:$variant:regularized:$seed=$dir")
  done
done
wait_evals
write_page "$out" python3 scripts/slam_options_study.py --made-by="scripts/run-regularized-check.sh${extra[*]:+ ${extra[*]}}" \
  "${variant_label[@]}" "${args[@]}"
