#!/usr/bin/env bash
# Regenerates the evaluation results in docs/evaluation/: the thesis' protocol
# (fleetmap eval) on the symmetric room, once with the default matching
# options (thesis-faithful), and with config/matching-strict.txtpb,
# matching-strict-best.txtpb and matching-informative.txtpb (seeds 1, 2 and 3);
# and on the office floor (config/scenarios/office_floor.txtpb, no symmetry)
# with the strict and the informative options, and the informative ones
# as shipped until 2026-12-17 (without the outsupported rule,
# outsupported_distance_m 0, and without informative_by_base_rate); and on that floor walked in long tours
# (config/scenarios/office_tours.txtpb) with the informative options and the
# separated selection; and on the symmetric room walked in long tours
# (config/scenarios/room_tours.txtpb) with the informative options, with and
# without informative_by_base_rate; and the merger's matching from
# 2026-12-18 (late) and the one since 2026-12-24 on the room's walks and
# tours; and the room at the thesis' scale
# (config/scenarios/symmetric_room_22m.txtpb) with the thesis' options and,
# on seeds 1-3, both of the merger's. Then the tables docs/evaluation.md
# quotes from these directories are spliced in (scripts/splice_tables.py).
# About 15 minutes on one core.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
build/tools/fleetmap eval --seed 1 -o docs/evaluation/defaults
build/tools/fleetmap eval --seed 1 --config config/matching-strict.txtpb -o docs/evaluation/strict
build/tools/fleetmap eval --seed 1 --config config/matching-strict-best.txtpb -o docs/evaluation/strict-best
build/tools/fleetmap eval --seed 1 --config config/matching-informative.txtpb -o docs/evaluation/informative
# The informative options (the merger's matching until 2026-12-18) on two
# more seeds (other SLAM noise, same tracks): how far their "no wrong merge"
# carries beyond the seed they were chosen on.
for seed in 2 3; do
  build/tools/fleetmap eval --seed "$seed" --config config/matching-informative.txtpb \
    -o "docs/evaluation/informative-seed$seed"
done
office=config/scenarios/office_floor.txtpb
build/tools/fleetmap eval --scenario "$office" --seed 1 --config config/matching-strict.txtpb \
  -o docs/evaluation/office-strict
build/tools/fleetmap eval --scenario "$office" --seed 1 --config config/matching-informative.txtpb \
  -o docs/evaluation/office-informative
build/tools/fleetmap eval --scenario "$office" --seed 1 --config config/matching-informative.txtpb \
  --outsupported-distance 0 --no-informative-by-base-rate \
  -o docs/evaluation/office-informative-no-outsupported
# The same floor walked in long tours (config/scenarios/office_tours.txtpb):
# the informative rule and the separated selection (docs/evaluation.md,
# "Long walks").
tours=config/scenarios/office_tours.txtpb
build/tools/fleetmap eval --scenario "$tours" --seed 1 --config config/matching-informative.txtpb \
  -o docs/evaluation/tours-informative
build/tools/fleetmap eval --scenario "$tours" --seed 1 --config config/matching-separated.txtpb \
  -o docs/evaluation/tours-separated
# The symmetric room walked in 14 long tours (config/scenarios/room_tours.txtpb):
# the informative options with and without informative_by_base_rate (shipped
# since 2026-12-18; docs/evaluation.md, "The room walked in long tours").
room_tours=config/scenarios/room_tours.txtpb
build/tools/fleetmap eval --scenario "$room_tours" --seed 1 --config config/matching-informative.txtpb \
  -o docs/evaluation/room-tours-informative
build/tools/fleetmap eval --scenario "$room_tours" --seed 1 --config config/matching-informative.txtpb \
  --no-informative-by-base-rate -o docs/evaluation/room-tours-informative-no-base-rate
# The merger's matching from 2026-12-18 (late) to 2026-12-24,
# config/matching-separated-clear.txtpb,
# on the room's walks and tours (docs/evaluation.md, "Selection rules
# replayed on recorded candidates").
build/tools/fleetmap eval --seed 1 --config config/matching-separated-clear.txtpb \
  -o docs/evaluation/separated-clear
build/tools/fleetmap eval --scenario "$room_tours" --seed 1 \
  --config config/matching-separated-clear.txtpb -o docs/evaluation/room-tours-separated-clear
# The merger's matching since 2026-12-24, config/matching-regularized.txtpb,
# on the room's walks and tours (docs/evaluation.md, "Regularized resampling
# by default").
build/tools/fleetmap eval --seed 1 --config config/matching-regularized.txtpb \
  -o docs/evaluation/regularized
build/tools/fleetmap eval --scenario "$room_tours" --seed 1 \
  --config config/matching-regularized.txtpb -o docs/evaluation/room-tours-regularized
# The room at the thesis' scale (about 40 hexagons of 2 m, thesis 4.2.2):
# the thesis' options, and the merger's (until 2026-12-24 and since) on
# seeds 1-3 (docs/evaluation.md, "The room at the thesis' scale").
room22=config/scenarios/symmetric_room_22m.txtpb
build/tools/fleetmap eval --scenario "$room22" --seed 1 -o docs/evaluation/room22m-defaults
for seed in 1 2 3; do
  build/tools/fleetmap eval --scenario "$room22" --seed "$seed" \
    --config config/matching-separated-clear.txtpb -o "docs/evaluation/room22m-separated-clear-seed$seed"
  build/tools/fleetmap eval --scenario "$room22" --seed "$seed" \
    --config config/matching-regularized.txtpb -o "docs/evaluation/room22m-regularized-seed$seed"
done
# The tables docs/evaluation.md quotes from these directories (each marked
# "<!-- table: FILE ... -->"): replaced by the new ones. The figures its
# prose quotes are not; read the diff.
python3 scripts/splice_tables.py docs/evaluation.md
