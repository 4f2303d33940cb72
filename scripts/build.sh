#!/usr/bin/env bash
# Configures and builds fleetmap into a build directory.
#   scripts/build.sh [BUILD_DIR] [extra cmake arguments...]
# BUILD_DIR defaults to build/. Uses Ninja and 2 jobs (the project machine
# has 2 cores); override with FLEETMAP_JOBS.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
shift || true
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
cmake --build "$build_dir" -j "${FLEETMAP_JOBS:-2}"
