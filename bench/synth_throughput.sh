#!/usr/bin/env bash
# End-to-end benchmark of `lctrack synth`: the noisy cluttered stereo piston at
# 640x480, with wall time, the time split and the peak memory (GNU time).
#   bench/synth_throughput.sh [FRAMES] [BUILD_DIR]     (defaults: 730, build)
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-730}
build=${2:-build}
out=$(mktemp -d /tmp/lctrack-synth-bench.XXXXXX)
trap 'rm -rf "$out"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
command -v /usr/bin/time >/dev/null || { echo "needs GNU time: apt-get install time" >&2; exit 1; }
/usr/bin/time -f "peak RSS %M KiB, wall %e s, CPU %P" \
  "$build/apps/lctrack" synth --scenario scenarios/piston/scenario.json --out "$out/seq" --force \
  --frames "$frames" --size 640x480 --background clutter --distractors 2 --noise 3
echo "disk: $(du -sh "$out/seq" | cut -f1) for $frames stereo frames"
