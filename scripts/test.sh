#!/usr/bin/env bash
# Installs the dependencies, builds lctrack and runs the test suite:
#   1. Release (g++): every label but `long`;
#   2. ASan + UBSan (clang, RelWithDebInfo, with the libFuzzer harnesses):
#      every label but `long` and `gate`, the fuzz smoke runs included, then
#      the short gate gate.piston (docs/reliability.md).
#   scripts/test.sh                the CI suite (both stages)
#   scripts/test.sh --long         also the full-length paper sequences (label `long`, Release)
#   scripts/test.sh --no-sanitize  stage 1 only
# Environment: BUILD_DIR (default build), SAN_BUILD_DIR (default build-asan),
# JOBS (default: number of cores), LCTRACK_FUZZ_SECONDS (default 60 per harness).
set -euo pipefail
cd "$(dirname "$0")/.."

long=0 sanitize=1
for arg in "$@"; do
  case "$arg" in
    --long) long=1 ;;
    --no-sanitize) sanitize=0 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown argument '$arg' (expected --long or --no-sanitize)" >&2; exit 2 ;;
  esac
done

scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
SAN_BUILD_DIR=${SAN_BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}

stage() { echo "=== test.sh: $* ($(date -u +%H:%M:%S))"; }

stage "Release build"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"

stage "Release suite"
ctest_args=(--test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 900)
if [[ $long -eq 0 ]]; then
  ctest_args+=(-LE long)
fi
ctest "${ctest_args[@]}"

if [[ $sanitize -eq 1 ]]; then
  stage "ASan + UBSan build (clang)"
  CXX=clang++-14 cmake -S . -B "$SAN_BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLCTRACK_SANITIZE=address,undefined \
    -DLCTRACK_FUZZ=ON -DLCTRACK_BUILD_BENCH=OFF -DLCTRACK_FUZZ_SECONDS="${LCTRACK_FUZZ_SECONDS:-60}"
  cmake --build "$SAN_BUILD_DIR" -j "$JOBS"
  stage "ASan + UBSan suite"
  # Leaks inside Mesa's own libraries are suppressed (tests/sanitizers/lsan.supp),
  # never the project's; a UBSan finding aborts the test with a stack.
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:check_initialization_order=1"
  export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  ctest --test-dir "$SAN_BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 1800 -LE "long|gate"
  # One short gate end to end (synth, mesh-defects, track, eval) under the
  # sanitizers: the tracker's hot loops on real images, its thresholds unchanged.
  ctest --test-dir "$SAN_BUILD_DIR" --output-on-failure --timeout 1800 -R '^gate[.]piston$'
fi
stage "passed"
