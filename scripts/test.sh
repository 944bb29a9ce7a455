#!/usr/bin/env bash
# Installs the dependencies, builds lctrack (Release) and runs the test suite.
#   scripts/test.sh          the CI suite (every label but `long`)
#   scripts/test.sh --long   also the full-length paper sequences (label `long`)
# Environment: BUILD_DIR (default build), JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."

long=0
for arg in "$@"; do
  case "$arg" in
    --long) long=1 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown argument '$arg' (expected --long)" >&2; exit 2 ;;
  esac
done

scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"

ctest_args=(--test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 900)
if [[ $long -eq 0 ]]; then
  ctest_args+=(-LE long)
fi
ctest "${ctest_args[@]}"
