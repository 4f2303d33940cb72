#!/usr/bin/env bash
# Regenerates the GNSS mapper's accuracy on the simulated city block
# (config/gnss/city_block.txtpb) in docs/evaluation/gnss/: the paper's
# settings (prior 0.5, R_th 1e-3, at most 60 iterations), the same without
# the early stop, and with a prior of 0.3. A few seconds each.
#   scripts/run-gnss-eval.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
scene=config/gnss/city_block.txtpb
build/tools/fleetmap gnss eval "$scene" -o docs/evaluation/gnss/paper-settings
build/tools/fleetmap gnss eval "$scene" --residual-threshold 0 -o docs/evaluation/gnss/no-early-stop
build/tools/fleetmap gnss eval "$scene" --residual-threshold 0 --prior 0.3 \
  -o docs/evaluation/gnss/prior-0.3
