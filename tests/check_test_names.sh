#!/usr/bin/env bash
# check_test_names.sh TESTS_DIR: fails when a Catch2 TEST_CASE name holds a
# ';'. catch_discover_tests passes names through a CMake list, which cuts
# them at ';': CTest then runs a filter that matches no test, and Catch
# exits 0, so the test never runs and still passes (11 did, until 2026-12).
set -euo pipefail
dir=$1
if grep -rnE --include='*.cpp' 'TEST_CASE\(\s*"[^"]*;' "$dir"; then
  echo "check_test_names.sh: the TEST_CASE names above hold ';' (CTest would never run them)" >&2
  exit 1
fi
