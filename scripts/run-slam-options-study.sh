#!/usr/bin/env bash
# How the check stage's rows depend on Channel-SLAM's options (docs/evaluation.md,
# "Idea tried: counting before the first sighting", "Idea tried: regularized
# resampling", "Regularized resampling by default" and "Counting before the
# first sighting by default"): fleetmap eval with the SLAM defaults
# (regularized resampling 0.5, 100 particles per new transmitter, counting
# before a transmitter's first sighting), with the first defaults
# (--regularization 0 --transmitter-particles 200
# --no-count-before-first-sighting), with each of those three changes alone
# (--regularization 0; --transmitter-particles 200;
# --no-count-before-first-sighting), on the symmetric room's walks (seeds 1-3
# and 4-6; the thesis' options, no --config, and the merger's,
# config/matching-regularized.txtpb); the defaults against the first ones
# and --no-count-before-first-sighting with the merger's options on
# the office floor and on the room's long tours (seeds 1-3); and the
# defaults against the first ones with the merger's options on the
# room at the thesis' scale (seeds 1-3). Then scripts/slam_options_study.py
# writes docs/evaluation/slam_options_study.md. Two runs at a time, 13-60 s
# each: about 20 minutes on 2 cores.
#   scripts/run-slam-options-study.sh
set -euo pipefail
cd "$(dirname "$0")/.."
eval_workspace
declare -A variant_flags=([defaults]="" [no-count-before]="--no-count-before-first-sighting"
  [until-2026-12-24]="--regularization 0 --transmitter-particles 200 --no-count-before-first-sighting"
  [no-reg]="--regularization 0" [200-particles]="--transmitter-particles 200")
runs=()  # scene, first and last seed, variants, configurations
for seeds in 1-3 4-6; do
  runs+=("symmetric_room $seeds defaults,until-2026-12-24,no-reg,200-particles,no-count-before defaults,regularized")
done
for scene in office_floor room_tours; do
  runs+=("$scene 1-3 defaults,until-2026-12-24,no-count-before regularized")
done
runs+=("symmetric_room_22m 1-3 defaults,until-2026-12-24 regularized")
jobs_list=()
for run in "${runs[@]}"; do
  read -r scene seeds variants configs <<<"$run"
  for variant in ${variants//,/ }; do
    for config in ${configs//,/ }; do
      for seed in $(seq "${seeds%-*}" "${seeds#*-}"); do
        jobs_list+=("$scene|$scene, seeds $seeds|$variant|$config|$seed")
      done
    done
  done
done
source scripts/eval-jobs.sh
eval_jobs_total=${#jobs_list[@]}
args=()
for job in "${jobs_list[@]}"; do
  IFS='|' read -r scene group variant config seed <<<"$job"
  set_matching "$config"
  dir="$tmp/$scene-$variant-$config-$seed"
  # shellcheck disable=SC2086  # the variant's flags are words
  start_eval "$scene, $variant, $config, seed $seed" "$dir" \
    --scenario "config/scenarios/$scene.txtpb" --seed "$seed" "${matching[@]}" \
    ${variant_flags[$variant]}
  args+=("$group:$variant:$config:$seed=$dir")
done
wait_evals
out=docs/evaluation/slam_options_study.md
write_page "$out" python3 scripts/slam_options_study.py "${args[@]}"
