#!/usr/bin/env bash
# Replays selection rules of the check stage on recorded candidates
# (docs/evaluation.md, "Selection rules replayed on recorded candidates"):
# fleetmap eval --candidates on the symmetric room, its long tours, the
# office floor and its long tours, seeds 1-7, with the informative options
# plus association_margin 1.5 and duplicate_distance_m 3 (so that every
# candidate's unclear association is recorded); then
# scripts/selection_study.py sweeps two families of rules over seeds 1-3,
# replays the merger's rules of before (config/matching-informative.txtpb,
# until 2026-12-18; config/matching-separated-clear.txtpb, until
# 2026-12-24) and of now (config/matching-regularized.txtpb) and compares the
# last two per scene on seeds 1-3 and 4-7. Writes
# docs/evaluation/selection_study.md; then
# scripts/fleet_study.py replays rules that also use the fleet's
# compositions of transforms (docs/evaluation.md, "Fleet consistency") on
# the same candidates: docs/evaluation/fleet_study.md; and
# scripts/posterior_study.py replays a posterior over the listed placements
# (docs/evaluation.md, "Idea tried: a posterior over the listed
# placements"): docs/evaluation/posterior_study.md. Two runs at a time,
# ~40 s each, and about a minute for each script: about 10 minutes on 2 cores.
# Arguments are passed to every fleetmap eval run (SLAM options, e.g.
# --count-before-first-sighting); with any, the two pages go to
# docs/evaluation/selection-slam-options/NAME/ instead (NAME: the arguments
# without their leading dashes, joined by "-", e.g. transmitter-particles-200),
# with the arguments named at their top, so that the shipped pages stay
# those of the defaults.
#   scripts/run-selection-study.sh [FLEETMAP-EVAL-FLAG...]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/eval-jobs.sh
extra=("$@")
outdir=docs/evaluation
if ((${#extra[@]})); then
  name=$(flags_name "${extra[@]}")
  outdir=docs/evaluation/selection-slam-options/$name
  mkdir -p "$outdir"
fi
eval_workspace
scenes=(symmetric_room room_tours office_floor office_tours)
runs=()
for seed in 1 2 3 4 5 6 7; do
  for scene in "${scenes[@]}"; do runs+=("$seed $scene"); done
done
eval_jobs_total=${#runs[@]}
for run in "${runs[@]}"; do
  read -r seed scene <<<"$run"
  start_eval "$scene, seed $seed" "$tmp/$scene-$seed" --scenario "config/scenarios/$scene.txtpb" \
    --seed "$seed" --config config/matching-informative.txtpb --association-margin 1.5 \
    --duplicate-distance 3 --candidates "${extra[@]}"
done
wait_evals
args=()
for seed in 1 2 3 4 5 6 7; do
  set_name=check
  ((seed <= 3)) && set_name=train
  for scene in "${scenes[@]}"; do args+=("$set_name:$scene seed $seed=$tmp/$scene-$seed"); done
done
for page in selection_study fleet_study posterior_study; do
  out="$outdir/$page.md"
  {
    if ((${#extra[@]})); then
      printf 'Every `fleetmap eval` run of this page also had: `%s`.\n\n' "${extra[*]}"
    fi
    python3 "scripts/$page.py" "${args[@]}"
  } >"$out.tmp"
  mv "$out.tmp" "$out"
  echo "wrote $out" >&2
done
