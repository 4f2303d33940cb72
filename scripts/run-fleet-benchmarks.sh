#!/usr/bin/env bash
# Builds fleetmap in Release and runs the fleet benchmarks (issue 4): the
# merger's own cost per update (bench/merger_benchmark) and end-to-end
# latency and throughput over DDS on loopback (bench/fleet_benchmark, a real
# fleetmap-merger process). Raw results go to docs/benchmarks/{merger,fleet}.json;
# the tables of docs/BENCHMARKS.md are printed.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLEETMAP_BUILD_TESTS=OFF >/dev/null
cmake --build build-release -j2 --target merger_benchmark fleet_benchmark fleetmap-merger >/dev/null
mkdir -p docs/benchmarks
echo "running bench/merger_benchmark ..." >&2
./build-release/bench/merger_benchmark --benchmark_min_time=0.5 \
  --benchmark_out=docs/benchmarks/merger.json --benchmark_out_format=json >&2
echo "running bench/fleet_benchmark (a real merger over DDS on loopback) ..." >&2
./build-release/bench/fleet_benchmark \
  --benchmark_out=docs/benchmarks/fleet.json --benchmark_out_format=json >&2
python3 scripts/benchmark_table.py --fleet docs/benchmarks/merger.json docs/benchmarks/fleet.json
