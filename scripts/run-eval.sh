#!/usr/bin/env bash
# Regenerates the evaluation results in docs/evaluation/: the thesis' protocol
# (fleetmap eval) on the symmetric room, once with the default matching
# options (thesis-faithful), and with config/matching-strict.txtpb,
# matching-strict-best.txtpb and matching-informative.txtpb.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
build/tools/fleetmap eval --seed 1 -o docs/evaluation/defaults
build/tools/fleetmap eval --seed 1 --config config/matching-strict.txtpb -o docs/evaluation/strict
build/tools/fleetmap eval --seed 1 --config config/matching-strict-best.txtpb -o docs/evaluation/strict-best
build/tools/fleetmap eval --seed 1 --config config/matching-informative.txtpb -o docs/evaluation/informative
