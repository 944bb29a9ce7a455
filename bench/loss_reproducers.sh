#!/usr/bin/env bash
# Reproducers of silent track loss (the loss issue): for each, synth a
# sequence, track it with the defaults, eval it against the truth, and print
# eval's "lost flag" line (frames off by > 5 deg at some joint and how many
# of them track.json flags lost; frames within 2 deg and how many are
# flagged). The tracker never sees gt.json.
#   bench/loss_reproducers.sh [BUILD_DIR]      (default: build)
# 1. swing:      the piston preset piston-swing (the crank swings +-120 deg
#                every 24 frames, up to 31 deg per frame, with reversals).
# 2. distortion: a 640x480 piston synthesized with barrel distortion, tracked
#                with a calib.yaml whose distortion was zeroed.
# 3. rough init: the piston with init.json's crank 60 deg off (the other
#                joints left where they were).
# Measured at the commit that added this script (load 3):
#   swing:      0 lost; 0 of 31 frames off by > 5 deg flagged (rms 38.6 deg)
#   distortion: 0 lost; 0 frames off by > 5 deg (rms 0.70 deg): with k1 = -0.8
#               the centred piston stays within 2 deg; this case does not
#               reproduce the loss issue's 4.6 deg on this mechanism
#   rough init: 0 lost; 0 of 23 frames off by > 5 deg flagged (rms 51.4 deg)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
L="$build/apps/lctrack"
scenario=scenarios/piston/scenario.json
work=$(mktemp -d /tmp/lctrack-loss.XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

report() {  # NAME SEQ: track with the defaults, eval, print the figures
  "$L" track --sequence "$2" --out "$work/$1-track" > "$work/$1-track.txt"
  "$L" eval --sequence "$2" --track "$work/$1-track/track.json" --out "$work/$1-report.json" > "$work/$1-eval.txt"
  echo "== $1: $(head -1 "$work/$1-track.txt" | cut -d'(' -f1)"
  grep -E "lost flag|joint angle" "$work/$1-eval.txt" | head -3
}

"$L" synth --scenario "$scenario" --preset piston-swing --out "$work/swing" > /dev/null
report swing "$work/swing"

"$L" synth --scenario "$scenario" --out "$work/dist" --frames 48 --background clutter --distractors 2 --noise 3 \
  --distortion=-0.8,0.5,0,0,0 > /dev/null
# Zero every camera's distortion in calib.yaml (D_i's data, which may span lines).
awk '/^D_[0-9]+:/ { in_d = 1 }
     in_d && /data:/ { print "   data: [ 0., 0., 0., 0., 0. ]"; skip = ($0 !~ /\]/); in_d = 0; next }
     skip { if ($0 ~ /\]/) skip = 0; next }
     { print }' "$work/dist/calib.yaml" > "$work/calib.yaml"
mv "$work/calib.yaml" "$work/dist/calib.yaml"
report distortion "$work/dist"

"$L" synth --scenario "$scenario" --out "$work/init" --frames 48 --background clutter --distractors 2 --noise 3 > /dev/null
# The first "joints" array of a frame is [crank, rod, piston] in radians: crank + 60 deg.
awk '!done && /"joints": \[[-0-9.eE]/ {
       match($0, /\[[^,]*/); v = substr($0, RSTART + 1, RLENGTH - 1) + 60 * 3.141592653589793 / 180
       sub(/\[[^,]*/, "[" sprintf("%.17g", v)); done = 1 }
     { print }' "$work/init/init.json" > "$work/init.json"
mv "$work/init.json" "$work/init/init.json"
report rough-init "$work/init"
