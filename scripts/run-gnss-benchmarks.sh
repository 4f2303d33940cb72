#!/usr/bin/env bash
# Builds fleetmap in Release and runs the GNSS SNR mapper's benchmarks
# (issue 5): ray tracing against OctoMap's computeRayKeys, and loopy BP at
# the paper's problem size. Raw results go to docs/benchmarks/{ray_tracing,loopy_bp}.json.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLEETMAP_BUILD_TESTS=OFF >/dev/null
cmake --build build-release -j2 --target ray_tracing_benchmark loopy_bp_benchmark >/dev/null
mkdir -p docs/benchmarks
echo "running bench/ray_tracing_benchmark ..." >&2
./build-release/bench/ray_tracing_benchmark --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true \
  --benchmark_out=docs/benchmarks/ray_tracing.json --benchmark_out_format=json
# Loopy BP at the paper's and the patent's sizes, on 1 and 2 threads; medians
# of 3 repetitions (this VM's timings vary by up to 1.5x between runs).
echo "running bench/loopy_bp_benchmark (about 1 minute) ..." >&2
./build-release/bench/loopy_bp_benchmark --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true \
  --benchmark_out=docs/benchmarks/loopy_bp.json --benchmark_out_format=json
