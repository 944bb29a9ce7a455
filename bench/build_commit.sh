#!/usr/bin/env bash
# Prints the commit a build directory was configured from (its CMakeCache's
# source directory), with "+changes" when that tree differs from the commit,
# or "unknown": what the bench scripts report beside their figures, so that a
# table of an older build (bench/X.sh OLD_BUILD) names that build's commit.
#   bench/build_commit.sh BUILD_DIR
set -uo pipefail
build=${1:?usage: bench/build_commit.sh BUILD_DIR}
src=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt" 2>/dev/null)
[[ -n $src ]] || { echo unknown; exit 0; }
commit=$(git -C "$src" rev-parse --short HEAD 2>/dev/null) || { echo unknown; exit 0; }
if ! git -C "$src" diff --quiet HEAD -- 2>/dev/null; then commit="$commit+changes"; fi
echo "$commit"
