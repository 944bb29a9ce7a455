#!/usr/bin/env bash
# Retries that confirm the track (speed and depth issues): each sequence
# tracked with confirmation off (--set retry_confirm_px=0, as before) and at
# the defaults (a retry that ends within retry_confirm_px of the track it
# retried confirms it: the next frames are retried only for gaps above
# retry_confirmed_ratio x the confirmed ones). Sequences, at 640x480, each
# tracked with LP_NUM_THREADS=0 and evaluated against the truth:
#   pantograph-free with depth, 250 frames: --modalities silhouette and the
#     default on such a sequence (silhouette, region, depth)
#   pantograph-plane with depth, 585 frames: the same two
#   piston-swing (the loss reproducer whose doubtful frames the retries
#     catch, some degrees off) and 60 frames of piston-swing-fast: default
# One line per track on stdout (bench/track_line.py).
#   bench/retry_confirm.sh [BUILD_DIR] [FRAMES]   (FRAMES >= 2: fewer than each preset's)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
frames=${2:-}
source bench/lib.sh
bench_start retry_confirm.sh "$build" retry
frame_args=()
[[ -n $frames ]] && frame_args=(--frames "$frames")
synth_pantograph_depth "${frame_args[@]}"
swing=()
[[ -n $frames ]] && swing=(--frames "$(( frames < 48 ? frames : 48 ))")
"$L" synth --scenario scenarios/piston/scenario.json --preset piston-swing --out "$work/piston-swing" --size 640x480 \
  "${swing[@]}" > /dev/null
swing=(--frames 60)
[[ -n $frames ]] && swing=(--frames "$(( frames < 60 ? frames : 60 ))")
"$L" synth --scenario scenarios/piston/scenario.json --preset piston-swing-fast --out "$work/piston-swing-fast" \
  --size 640x480 "${swing[@]}" > /dev/null
source bench/ab_tracks.sh
for run in pantograph-free:silhouette pantograph-free:default pantograph-plane:silhouette pantograph-plane:default \
           piston-swing:default piston-swing-fast:default; do
  ab_track "${run%%:*}" "${run#*:}" --set retry_confirm_px=0
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
