#!/usr/bin/env bash
# Visibility inferred along rays (docs/evaluation.md, "Idea tried:
# visibility inferred along rays"; MatchingOptions::ray_reach_m): the
# merger's matching, config/matching-regularized.txtpb, with the ray options
# of one set of variants, on the four scenes of the selection study, seeds
# 1-3 (which the merger's rule was chosen on) and 4-7. Then
# scripts/slam_options_study.py writes the set's page: per scene and seed
# set, the check-stage rows at 1 m (wrong merges, evidence bound, merged
# right) and the merges placed wrong, one column per variant. Two runs at a
# time, 15-90 s each: about 30 minutes on 2 cores per set (slack: about
# 20, since the rays are measured on the fused evaluator).
#   scripts/run-ray-study.sh          # docs/evaluation/ray_study.md: without
#       rays, --ray-reach 2 and 5 (seen towards the transmitter and not seen
#       behind), and each with --ray-seen-only (the seen half alone)
#   scripts/run-ray-study.sh halves   # docs/evaluation/ray_study_halves.md:
#       without rays, --ray-reach 2 with --ray-once-per-visit (every visit
#       compared once), with --ray-not-seen-only (the not-seen half alone)
#       at 2 and 5 m, and the separated selection's rivals counted whatever
#       they associate (--separation-association-slack 99) without rays and
#       with the not-seen half at 2 m
#   scripts/run-ray-study.sh slack    # docs/evaluation/ray_study_slack.md:
#       the not-seen half with the rivals counted whatever they associate
#       at 2 m (config/matching-rays.txtpb's until 2026-12-25), 3 m and 5 m
#   scripts/run-ray-study.sh observed # docs/evaluation/ray_study_observed.md:
#       the merger's (no rays), the not-seen half at 3 m with the rivals'
#       slack, and the same at 3 m and 5 m with --min-observed-common 3
#       (config/matching-rays.txtpb's since 2026-12-25), also on seeds 8-10,
#       which no rule was chosen on (about 30 minutes)
#   scripts/run-ray-study.sh observed-slack # docs/evaluation/ray_study_observed_slack.md:
#       the not-seen half at 3 m with --min-observed-common 3 and the
#       merger's slack (0), seeds 1-10 (about 9 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/eval-jobs.sh
eval_workspace
set=${1:-reach}
declare -A flags=([no-rays]="" [ray-2]="--ray-reach 2" [ray-5]="--ray-reach 5"
  [ray-2-seen]="--ray-reach 2 --ray-seen-only" [ray-5-seen]="--ray-reach 5 --ray-seen-only"
  [ray-2-once]="--ray-reach 2 --ray-once-per-visit"
  [ray-2-not-seen]="--ray-reach 2 --ray-not-seen-only"
  [ray-5-not-seen]="--ray-reach 5 --ray-not-seen-only"
  [slack-99]="--separation-association-slack 99"
  [ray-2-not-seen-slack-99]="--ray-reach 2 --ray-not-seen-only --separation-association-slack 99"
  [ray-3-not-seen-slack-99]="--ray-reach 3 --ray-not-seen-only --separation-association-slack 99"
  [ray-5-not-seen-slack-99]="--ray-reach 5 --ray-not-seen-only --separation-association-slack 99"
  [ray-3-not-seen-slack-99-observed-3]="--ray-reach 3 --ray-not-seen-only --separation-association-slack 99 --min-observed-common 3"
  [ray-5-not-seen-slack-99-observed-3]="--ray-reach 5 --ray-not-seen-only --separation-association-slack 99 --min-observed-common 3"
  [ray-3-not-seen-observed-3]="--ray-reach 3 --ray-not-seen-only --min-observed-common 3")
seeds=(1 2 3 4 5 6 7)
case $set in
  reach)
    names=(no-rays ray-2 ray-5 ray-2-seen ray-5-seen)
    out=docs/evaluation/ray_study.md
    ;;
  halves)
    names=(no-rays ray-2-once ray-2-not-seen ray-5-not-seen slack-99 ray-2-not-seen-slack-99)
    out=docs/evaluation/ray_study_halves.md
    ;;
  slack)
    names=(ray-2-not-seen-slack-99 ray-3-not-seen-slack-99 ray-5-not-seen-slack-99)
    out=docs/evaluation/ray_study_slack.md
    ;;
  observed)
    names=(no-rays ray-3-not-seen-slack-99 ray-3-not-seen-slack-99-observed-3
      ray-5-not-seen-slack-99-observed-3)
    out=docs/evaluation/ray_study_observed.md
    seeds+=(8 9 10)
    ;;
  observed-slack)
    names=(ray-3-not-seen-observed-3)
    out=docs/evaluation/ray_study_observed_slack.md
    seeds+=(8 9 10)
    ;;
  *)
    echo "run-ray-study.sh: unknown set '$set' (reach, halves, slack, observed or observed-slack)" >&2
    exit 2
    ;;
esac
labels=()
for name in "${names[@]}"; do
  label="\`${flags[$name]}\`"
  [[ -z ${flags[$name]} ]] && label="no rays (the merger's)"
  labels+=("--variant=$name=$label")
done
scenes=(symmetric_room room_tours office_floor office_tours)
eval_jobs_total=$((${#scenes[@]} * ${#seeds[@]} * ${#names[@]}))
args=()
for scene in "${scenes[@]}"; do
  for seed in "${seeds[@]}"; do
    group="$scene, seeds 4-7"
    ((seed <= 3)) && group="$scene, seeds 1-3"
    ((seed >= 8)) && group="$scene, seeds 8-10 (held out)"
    for name in "${names[@]}"; do
      dir="$tmp/$scene-$seed-$name"
      # shellcheck disable=SC2086  # the variant's flags are words
      start_eval "$scene, seed $seed, $name" "$dir" --scenario "config/scenarios/$scene.txtpb" \
        --seed "$seed" --config config/matching-regularized.txtpb ${flags[$name]}
      args+=("$group:$name:regularized:$seed=$dir")
    done
  done
done
wait_evals
made_by=scripts/run-ray-study.sh
[[ $set == reach ]] || made_by+=" $set"
write_page "$out" python3 scripts/slam_options_study.py --made-by="$made_by" \
  --title="visibility inferred along rays" --columns="the ray options of each column" \
  "${labels[@]}" "${args[@]}"
