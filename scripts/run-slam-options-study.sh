#!/usr/bin/env bash
# How the check stage's rows depend on Channel-SLAM's options (docs/evaluation.md,
# "Counting before the first sighting"): fleetmap eval on the symmetric
# room's walks, seeds 1-3 and 4-6, with the thesis' options (no --config)
# and the merger's (config/matching-separated-clear.txtpb), each with the
# SLAM defaults, with the defaults before 2026-12-24
# (--no-count-before-first-sighting) and with --transmitter-particles-per-m 30;
# then scripts/slam_options_study.py writes docs/evaluation/slam_options_study.md.
# Two runs at a time, 13-20 s each: about 5 minutes on 2 cores.
#   scripts/run-slam-options-study.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A variant_flags=([defaults]="" [before]="--no-count-before-first-sighting"
  [30-per-m]="--transmitter-particles-per-m 30")
runs=()
for group in 1-3 4-6; do
  for variant in defaults before 30-per-m; do
    for config in defaults separated-clear; do
      for seed in $(seq "${group%-*}" "${group#*-}"); do
        runs+=("$group $variant $config $seed")
      done
    done
  done
done
source scripts/eval-jobs.sh
eval_jobs_total=${#runs[@]}
args=()
for run in "${runs[@]}"; do
  read -r group variant config seed <<<"$run"
  matching=()
  [[ $config != defaults ]] && matching=(--config "config/matching-$config.txtpb")
  dir="$tmp/$variant-$config-$seed"
  # shellcheck disable=SC2086  # the variant's flags are words
  start_eval "$variant, $config, seed $seed" "$dir" --seed "$seed" "${matching[@]}" \
    ${variant_flags[$variant]}
  args+=("$group:$variant:$config:$seed=$dir")
done
wait_evals
out=docs/evaluation/slam_options_study.md
python3 scripts/slam_options_study.py "${args[@]}" >"$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out" >&2
