#!/usr/bin/env bash
# Builds fleetmap in Release and runs the benchmarks, writing the raw results
# to docs/benchmarks/*.json and printing the tables of docs/BENCHMARKS.md
# (check stage: medians of 5 interleaved repetitions per candidate and the
# speed-up over the thesis' nested loops, as a ratio from the same run;
# Channel-SLAM: real-time factors).
#   scripts/run-benchmarks.sh [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."
min_time=0.5
[ "${1:-}" = "--quick" ] && min_time=0.05

cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLEETMAP_BUILD_TESTS=OFF >/dev/null
cmake --build build-release -j2 --target check_stage_benchmark slam_benchmark >/dev/null
mkdir -p docs/benchmarks
echo "running bench/check_stage_benchmark (min time ${min_time}s per case) ..." >&2
# Repetitions of all cases interleaved in random order: the VM's speed drifts
# by up to 2x over seconds, and a ratio of two medians is only fair when both
# were taken over the same stretch of time.
./build-release/bench/check_stage_benchmark --benchmark_min_time="$min_time" \
  --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=true \
  --benchmark_out=docs/benchmarks/check_stage.json --benchmark_out_format=json >&2
python3 scripts/benchmark_table.py docs/benchmarks/check_stage.json
echo "running bench/slam_benchmark ..." >&2
# Interleaved too: the variants of one track are compared as ratios.
./build-release/bench/slam_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_enable_random_interleaving=true \
  --benchmark_out=docs/benchmarks/slam.json --benchmark_out_format=json >&2
python3 scripts/benchmark_table.py --slam docs/benchmarks/slam.json
