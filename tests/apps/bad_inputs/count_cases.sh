#!/usr/bin/env bash
# count_cases.sh CASES N: fails unless CASES holds exactly N case lines, the
# number of tests CMake registered from it (a case CMake dropped never runs,
# yet nothing would fail).
set -eu
n=$(grep -cP '^[^#\t][^\t]*\t' "$1" || true)
if [[ $n -ne $2 ]]; then
  echo "$1: $n case lines, but CMake registered $2 bad_inputs tests (a line CMake could not split?)" >&2
  exit 1
fi
echo "$1: $n cases, all registered"
