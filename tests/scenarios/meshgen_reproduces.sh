#!/usr/bin/env bash
# The generated files of a seed mechanism (meshes/*.glb and, for the
# parametric kinds, mechanism.json) are what lctrack-meshgen writes from the
# dimension file beside them (NAME.dims.json or NAME.parts.json), byte for
# byte: a changed generator or a hand-edited output fails here.
#   meshgen_reproduces.sh MESHGEN SCENARIO_DIR SCRATCH_DIR
set -euo pipefail
meshgen=$1 dir=$2 tmp=$3
shopt -s nullglob
inputs=("$dir"/*.dims.json "$dir"/*.parts.json)
[[ ${#inputs[@]} -gt 0 ]] || { echo "$dir: no *.dims.json or *.parts.json" >&2; exit 1; }
rm -rf "$tmp" && mkdir -p "$tmp"
cp "${inputs[@]}" "$tmp/"
for d in "${inputs[@]}"; do "$meshgen" "$tmp/$(basename "$d")" > /dev/null; done
n=0
while IFS= read -r f; do
  cmp -s "$tmp/$f" "$dir/$f" || { echo "$dir/$f differs from what lctrack-meshgen writes ($tmp/$f)" >&2; exit 1; }
  n=$((n + 1))
done < <(cd "$tmp" && find . -type f ! -name '*.dims.json' ! -name '*.parts.json' | sed 's|^\./||' | sort)
[[ $n -gt 0 ]] || { echo "$dir: lctrack-meshgen wrote nothing" >&2; exit 1; }
echo "$dir: $n generated files reproduced"
