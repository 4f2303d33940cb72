#!/usr/bin/env bash
# Regenerates the evaluation results in docs/evaluation/: the thesis' protocol
# (fleetmap eval) on the symmetric room, once with the default matching
# options (thesis-faithful), and with config/matching-strict.txtpb,
# matching-strict-best.txtpb and matching-informative.txtpb (seeds 1, 2 and 3).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
build/tools/fleetmap eval --seed 1 -o docs/evaluation/defaults
build/tools/fleetmap eval --seed 1 --config config/matching-strict.txtpb -o docs/evaluation/strict
build/tools/fleetmap eval --seed 1 --config config/matching-strict-best.txtpb -o docs/evaluation/strict-best
build/tools/fleetmap eval --seed 1 --config config/matching-informative.txtpb -o docs/evaluation/informative
# The merger's matching on two more seeds (other SLAM noise, same tracks):
# how far its "no wrong merge" carries beyond the seed it was chosen on.
for seed in 2 3; do
  build/tools/fleetmap eval --seed "$seed" --config config/matching-informative.txtpb \
    -o "docs/evaluation/informative-seed$seed"
done
