#!/usr/bin/env bash
# The check-stage rows of thesis Tables 4.1 and 4.2 from one run of the
# protocol to the next (docs/evaluation.md, "From one run to the next"):
# fleetmap eval with seeds 1-12 on the symmetric room's walks, with the
# merger's matching (config/matching-regularized.txtpb) and with the
# thesis' options, each row per seed beside the thesis' one run; and the
# merger's matching on the three other shipped scenes (the room's tours, the
# office floor and its tours), seeds 1-12: does a rule that merged nothing
# wrongly on the seeds it was chosen and checked on (1-7) do so on 8-12?
# Two runs at a time, 20-40 s each: about 15 minutes on 2 cores. Writes
# docs/evaluation/seed_spread.md and its picture docs/images/seed_spread.svg.
# With "rays": the four scenes with config/matching-rays.txtpb instead
# (docs/evaluation.md, "Idea tried: the rays' halves, every visit once, and
# rivals whatever they associate"), about
# 15 minutes: docs/evaluation/seed_spread_rays.md and
# docs/images/seed_spread_rays.svg. With "rays-observed" the same with
# config/matching-rays-observed.txtpb (docs/evaluation.md, "Idea tried: an
# observed overlap for the rays"): docs/evaluation/seed_spread_rays_observed.md
# and docs/images/seed_spread_rays_observed.svg.
#   scripts/run-seed-spread.sh [rays | rays-observed]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/eval-jobs.sh
set=${1:-merger}
name=seed_spread
# scene:matching, in the page's order.
runs=(symmetric_room:regularized symmetric_room:defaults room_tours:regularized
  office_floor:regularized office_tours:regularized)
if [[ $set == rays ]]; then
  name=seed_spread_rays
  runs=(symmetric_room:rays room_tours:rays office_floor:rays office_tours:rays)
elif [[ $set == rays-observed ]]; then
  name=seed_spread_rays_observed
  runs=(symmetric_room:rays-observed room_tours:rays-observed office_floor:rays-observed
    office_tours:rays-observed)
elif [[ $set != merger ]]; then
  echo "run-seed-spread.sh: unknown set '$set' (rays, rays-observed, or none)" >&2
  exit 2
fi
out=docs/evaluation/$name.md
eval_workspace
eval_jobs_total=$((${#runs[@]} * 12))
args=()
for run in "${runs[@]}"; do
  scene=${run%%:*}
  config=${run#*:}
  set_matching "$config"
  for seed in $(seq 1 12); do
    dir="$tmp/$scene-$config-$seed"
    start_eval "$scene, $config, seed $seed" "$dir" \
      --scenario "config/scenarios/$scene.txtpb" --seed "$seed" "${matching[@]}"
    args+=("$scene-$config:$seed=$dir")
  done
done
wait_evals
merger="the merger's matching, config/matching-regularized.txtpb"
rays="rays behind not-seen hexagons, config/matching-rays.txtpb"
observed="rays 3 m behind not-seen hexagons and an observed overlap, config/matching-rays-observed.txtpb"
made_by=scripts/run-seed-spread.sh
[[ $set == merger ]] || made_by+=" $set"
write_page "$out" python3 scripts/seed_spread.py --svg="docs/images/$name.svg" --made-by="$made_by" \
  "--label=symmetric_room-regularized=symmetric_room, $merger" \
  "--label=symmetric_room-defaults=symmetric_room, the thesis' options, no --config" \
  "--label=room_tours-regularized=room_tours, $merger" \
  "--label=office_floor-regularized=office_floor, $merger" \
  "--label=office_tours-regularized=office_tours, $merger" \
  "--label=symmetric_room-rays=symmetric_room, $rays" \
  "--label=room_tours-rays=room_tours, $rays" \
  "--label=office_floor-rays=office_floor, $rays" \
  "--label=office_tours-rays=office_tours, $rays" \
  "--label=symmetric_room-rays-observed=symmetric_room, $observed" \
  "--label=room_tours-rays-observed=room_tours, $observed" \
  "--label=office_floor-rays-observed=office_floor, $observed" \
  "--label=office_tours-rays-observed=office_tours, $observed" \
  "${args[@]}"
