#!/usr/bin/env bash
# Coarse levels the model is too thin for (speed and depth issues): the
# coarse-to-fine frames with every pyramid level (--set
# pyramid_min_width_px=0, as before) and at the defaults (a level where the
# tracked model's silhouette would be narrower than pyramid_min_width_px is
# left out). Sequences, each tracked with LP_NUM_THREADS=0 and evaluated
# against the truth:
#   pantograph-free 640x480 with depth, 250 frames (its model 17.8 px wide:
#     2.2 px at the eighth-size level): --modalities silhouette and the
#     default on such a sequence (silhouette, region, depth); coarse to fine
#     on the frames retried as doubtful
#   piston-swing-fast 640x480, 60 frames (30-35 px wide: every level kept,
#     so the same track): coarse to fine on most frames
# One line per track on stdout (bench/track_line.py): base rms, joint rms /
# max, lost frames, frames tracked coarse to fine (track.json coarse_levels
# > 0; retried, retries kept, retries that confirmed), cpu_ms mean and median.
#   bench/coarse_levels.sh [BUILD_DIR] [FRAMES]   (FRAMES >= 2: fewer than the pantograph's 250)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
frames=${2:-}
source bench/lib.sh
bench_start coarse_levels.sh "$build" coarse
frame_args=()
[[ -n $frames ]] && frame_args=(--frames "$frames")
"$L" synth --scenario scenarios/pantograph/scenario.json --preset pantograph-free --out "$work/pantograph-free" \
  --size 640x480 --depth "${frame_args[@]}" > /dev/null
swing=(--frames 60)
[[ -n $frames ]] && swing=(--frames "$(( frames < 60 ? frames : 60 ))")
"$L" synth --scenario scenarios/piston/scenario.json --preset piston-swing-fast --out "$work/piston-swing-fast" \
  --size 640x480 "${swing[@]}" > /dev/null
source bench/ab_tracks.sh
for run in pantograph-free:silhouette pantograph-free:default piston-swing-fast:default; do
  ab_track "${run%%:*}" "${run#*:}" --set pyramid_min_width_px=0
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
