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
# A diagnostic: the same scene with exact fixes (HDOP 0.01), to tell the
# model's limit from the position errors' (docs/gnss.md).
exact=$(mktemp --suffix=.txtpb)
trap 'rm -f "$exact"' EXIT
sed 's/fix { hdop: 1.0 uere_m: 5.0 }/fix { hdop: 0.01 uere_m: 5.0 }/' "$scene" > "$exact"
build/tools/fleetmap gnss eval "$exact" --residual-threshold 0 --particles 5 \
  -o docs/evaluation/gnss/exact-fixes
sed -i "s|$exact|$scene with HDOP 0.01, from scripts/run-gnss-eval.sh|g" \
  docs/evaluation/gnss/exact-fixes/accuracy.md
