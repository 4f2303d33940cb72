#!/usr/bin/env bash
# Which transmitters are reliable enough to match (reliable_max_std_m, 3.3.1:
# a transmitter's position standard deviation at most this; 1 m by default)
# against the check-stage rows: the merger's matching,
# config/matching-regularized.txtpb, with each threshold, on the room's
# walks, seeds 1-3 and 4-7 (docs/evaluation.md, "The reliability
# threshold"). A smaller threshold leaves more maps with too few reliable
# transmitters, so the page also counts the pairs each row could match.
# Two runs at a time, about 20 s each: about 6 minutes on 2 cores. Writes
# docs/evaluation/reliability_sweep.md.
#   scripts/run-reliability-sweep.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/eval-jobs.sh
out=docs/evaluation/reliability_sweep.md
thresholds=(0.5 1 1.5 2 3)
eval_workspace
eval_jobs_total=$((${#thresholds[@]} * 7))
args=()
labels=()
for t in "${thresholds[@]}"; do
  config=config/matching-regularized.txtpb
  label="\`reliable_max_std_m: $t\`"
  if [[ $t == 1 ]]; then
    label="$label (the merger's)"
  else
    config=$tmp/matching-$t.txtpb
    { cat config/matching-regularized.txtpb; echo "reliable_max_std_m: $t"; } >"$config"
  fi
  labels+=("--variant=std-$t=$label")
  for seed in 1 2 3 4 5 6 7; do
    group="symmetric_room, seeds 4-7"
    ((seed <= 3)) && group="symmetric_room, seeds 1-3"
    dir="$tmp/$t-$seed"
    start_eval "reliable_max_std_m $t, seed $seed" "$dir" --seed "$seed" --config "$config"
    args+=("$group:std-$t:regularized:$seed=$dir")
  done
done
wait_evals
write_page "$out" python3 scripts/slam_options_study.py --made-by=scripts/run-reliability-sweep.sh \
  "--title=the reliability threshold of the transmitters" \
  "--columns=the merger's matching and the reliable_max_std_m of each column" --totals \
  "${labels[@]}" "${args[@]}"
