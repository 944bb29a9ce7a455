#!/usr/bin/env bash
# Installs the dependencies, builds lctrack and runs the main job:
# `lctrack demo` (synthesise a piston sequence, track it, evaluate it).
# Until every stage exists it runs the stages that do and says which are missing.
#   scripts/demo.sh [--out DIR]     (default DIR: demo-out)
set -euo pipefail
cd "$(dirname "$0")/.."
out=demo-out
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) echo "demo.sh: unknown argument '$1' (expected --out DIR)" >&2; exit 2 ;;
  esac
done

scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)"
lctrack="$BUILD_DIR/apps/lctrack"

if "$lctrack" demo --help >/dev/null 2>&1; then
  exec "$lctrack" demo --out "$out"
fi

echo "demo.sh: 'lctrack demo' does not exist yet; running the stages that do."
ran=0
if "$lctrack" dof --help >/dev/null 2>&1; then
  for s in scenarios/*/scenario.json; do
    [[ -f $s ]] || continue
    echo "== lctrack dof --scenario $s"
    "$lctrack" dof --scenario "$s"
    ran=1
  done
fi
if [[ $ran -eq 0 ]]; then
  echo "demo.sh: only the command line exists so far:"
  "$lctrack" --help
fi
