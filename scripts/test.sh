#!/usr/bin/env bash
# Builds fleetmap and runs every test: first a RelWithDebInfo build in build/,
# then an AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/.
#   scripts/test.sh            # both builds
#   scripts/test.sh --no-asan  # the plain build only
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${FLEETMAP_JOBS:-2}

echo "== build and test (RelWithDebInfo, build/) $(date +%T)"
plain_flags=()
if [ -n "${CI:-}" ]; then
  # On CI (a fresh clone nobody debugs) line tables only: -g1 instead of -g
  # generates the same code and cuts this build's compile and link time, and
  # CI must stay within 30 minutes on a 2-core machine.
  plain_flags=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG")
fi
scripts/build.sh build "${plain_flags[@]}"
ctest --test-dir build -j "$jobs" --output-on-failure --timeout 300

if [ "${1:-}" != "--no-asan" ]; then
  echo "== build and test (ASan + UBSan, build-asan/) $(date +%T)"
  # Benchmarks are not built here: their baseline's test runs in build/.
  # -O1 -g1 (line tables, enough for the sanitizers' stack traces) instead of
  # RelWithDebInfo's -O2 -g halves the compile time of this build, which is
  # most of CI's time on a 2-core machine.
  scripts/build.sh build-asan -DFLEETMAP_SANITIZE=ON -DFLEETMAP_BUILD_BENCHMARKS=OFF \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0" \
    ctest --test-dir build-asan -j "$jobs" --output-on-failure --timeout 600
fi
echo "== done $(date +%T)"
