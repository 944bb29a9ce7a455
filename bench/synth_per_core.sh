#!/usr/bin/env bash
# CPU cost of `lctrack synth` per stereo frame, and bytes per frame, for one
# flag set: RUNS runs (default 3) each of N = FRAMES and N = 1 frames,
# alternating, one encoder thread (--threads 1), 640x480 stereo. Per frame =
# (N = FRAMES - N = 1) / (FRAMES - 1), so start-up (GL context, ground
# truth, scenario load) is left out; medians over the runs. CPU = user + sys
# of the whole process (GNU time), so frames/s per core = 1000 / CPU ms.
#   bench/synth_per_core.sh [FRAMES] [RUNS] [BUILD_DIR] -- [SYNTH FLAGS...]
#   bench/synth_per_core.sh 60 3 build -- --background clutter --distractors 2 --noise 3
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-60} runs=${2:-3} build=${3:-build}
shift $(( $# >= 3 ? 3 : $# ))
[[ ${1:-} == -- ]] && shift
command -v /usr/bin/time >/dev/null || { echo "needs GNU time: apt-get install time" >&2; exit 1; }
out=$(mktemp -d /tmp/lctrack-synth-core.XXXXXX)
trap 'rm -rf "$out"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
run() {  # run N FLAGS... -> "cpu_s wall_s bytes"
  local n=$1
  shift
  /usr/bin/time -f "%U %S %e" -o "$out/time" "$build/apps/lctrack" synth --scenario scenarios/piston/scenario.json \
    --out "$out/seq" --force --frames "$n" --size 640x480 --threads 1 "$@" >/dev/null 2>&1 || { echo "synth failed" >&2; exit 1; }
  read -r u s e <"$out/time"
  local bytes
  bytes=$(find "$out/seq" -path '*/cam*/*.png' -o -path '*/mask*/*.png' -o -path '*/depth*/*.png' | xargs stat -c %s | awk '{s += $1} END {print s}')
  echo "$(echo "$u + $s" | bc -l) $e $bytes"
}
shift_args=("$@")
cpu=() wall=() bytes=()
for _ in $(seq "$runs"); do
  read -r c1 w1 b1 < <(run 1 "${shift_args[@]}")
  read -r cn wn bn < <(run "$frames" "${shift_args[@]}")
  cpu+=("$(echo "1000 * ($cn - $c1) / ($frames - 1)" | bc -l)")
  wall+=("$(echo "1000 * ($wn - $w1) / ($frames - 1)" | bc -l)")
  bytes+=("$(echo "($bn - $b1) / ($frames - 1)" | bc -l)")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
printf 'flags: %s\n' "${shift_args[*]:-(none: the piston scenario as it is)}"
printf 'per stereo frame: CPU %.1f ms (runs: %s), wall %.1f ms, %.0f bytes; frames/s per core %.1f\n' \
  "$(median "${cpu[@]}")" "$(printf '%.1f ' "${cpu[@]}")" "$(median "${wall[@]}")" "$(median "${bytes[@]}")" \
  "$(echo "1000 / $(median "${cpu[@]}")" | bc -l)"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
