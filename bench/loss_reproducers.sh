#!/usr/bin/env bash
# The lost flag's honesty (the loss issue): synth sequences, track each with
# the defaults, eval against the truth (the tracker never sees gt.json), and
# print eval's "lost flag" line: frames off by > 5 deg at some joint and how
# many of them track.json flags lost; frames within 2 deg and how many are
# flagged. Totals per set at the end.
#   bench/loss_reproducers.sh [BUILD_DIR] [calibration|heldout|all] [-- TRACK_ARGS...]   (default: build all)
# TRACK_ARGS go to every `lctrack track`, e.g. -- --profile fast.
# calibration: the sequences the lost_* defaults were chosen on
#   (scenarios/tracker_options.hpp), with the four CI gates (ctest -L gate,
#   their track.json's lost count): piston-swing (seed 7, 640x480) and the
#   same at seed 11, 320x240; and base17: the piston (seed 17) from an
#   init.json whose base is 2 cm off (x), with the base fixed as the
#   scenario says (a frame 0 that never fits: what made a lost frame 0 leave
#   the frames after it to lost_gap_px); and pfstart: the pantograph-free
#   (seed 6, 320x240) from a minimal init whose free base is 2 cm / 10 deg
#   off, which comes in by frame 4 (why that rule is for a fixed base only).
# heldout: sequences never used to choose them:
#   swing23    piston-swing, seed 23
#   c3swing    crank3-swing, seed 4, 320x240
#   c3init     crank3 in clutter, init.json's crank 45 deg off (seed 8)
#   pinit      the piston in clutter, init.json's crank 60 deg off (seed 5)
#   distortion the 640x480 piston with barrel distortion, tracked with the
#              distortion zeroed in calib.yaml
#   piston, fourbar, pantograph-free: ordinary tracking (seeds 13, 6, 9)
#   ptoofast, ptoofast320, c3toofast, fbtoofast: the presets piston-too-fast
#              (seed 31, and seed 32 at 320x240), crank3-too-fast (seed 12)
#              and fourbar-too-fast (seed 14, 320x240), beyond the motion
#              the tracker is built for
#   pbase, c3base, fbbase: init.json's base off with the base fixed: the
#              piston (seed 19) 3 cm along -x, crank3 (seed 21) 2 cm along
#              y, the fourbar (seed 22, 320x240) 1.5 cm along z
set -euo pipefail
cd "$(dirname "$0")/.."
positional=()
track_args=()
while [[ $# -gt 0 ]]; do
  if [[ $1 == -- ]]; then shift; track_args=("$@"); break; fi
  positional+=("$1"); shift
done
build=${positional[0]:-build}
which=${positional[1]:-all}
source bench/lib.sh
bench_start loss_reproducers.sh "$build" loss
echo "track args: ${track_args[*]:-(defaults)}"
dress=(--background clutter --distractors 2 --noise 3)

report() {  # SET NAME: track $work/NAME with the defaults (from $work/NAME-init.json when there is one), eval, print and total the figures
  local init=()
  [[ -f $work/$2-init.json ]] && init=(--init "$work/$2-init.json")
  "$L" track --sequence "$work/$2" "${init[@]}" --out "$work/$2-track" "${track_args[@]}" > "$work/$2-track.txt"
  "$L" eval --sequence "$work/$2" --track "$work/$2-track/track.json" --out "$work/$2-report.json" > "$work/$2-eval.txt"
  local line
  line=$(grep "lost flag" "$work/$2-eval.txt")
  printf '%-12s %-11s %s | %s\n' "$1" "$2" "$(echo "$line" | sed 's/^ *lost flag *//')" \
    "$(grep -E "^ *joint angle error" "$work/$2-eval.txt" | sed 's/^ *joint angle error *//')"
  echo "$1 $line" >> "$work/totals.txt"
}

offset_crank() {  # SEQ DEG: SEQ-init.json, SEQ's init.json with the first joint of frame 0 (the crank, radians) + DEG
  # (beside the sequence, for track --init: the manifest keeps SEQ/init.json as synth wrote it)
  awk -v deg="$2" '!done && /"joints": \[[-0-9.eE]/ {
         match($0, /\[[^,]*/); v = substr($0, RSTART + 1, RLENGTH - 1) + deg * 3.141592653589793 / 180
         sub(/\[[^,]*/, "[" sprintf("%.17g", v)); done = 1 }
       { print }' "$1/init.json" > "$1-init.json"
}

offset_base() {  # SEQ DX DY DZ: SEQ-init.json, SEQ's init.json with frame 0's base and every link moved by (DX, DY, DZ) m
  python3 - "$@" <<'PY'
import json, sys
seq, d = sys.argv[1], [float(v) for v in sys.argv[2:5]]
state = json.load(open(seq + "/init.json"))
frame = state["frames"][0]
for T in [frame["T_world_base"]] + list(frame["T_world_link"].values()):  # row-major 4x4
    for i in range(3):
        T[4 * i + 3] += d[i]
json.dump(state, open(seq + "-init.json", "w"))
PY
}

synth() { "$L" synth "$@" > /dev/null; }
piston=scenarios/piston/scenario.json
crank3=scenarios/crank3/scenario.json

if [[ $which == calibration || $which == all ]]; then
  synth --scenario $piston --preset piston-swing --out "$work/swing"
  report calibration swing
  synth --scenario $piston --preset piston-swing --seed 11 --size 320x240 --out "$work/swing320"
  report calibration swing320
  synth --scenario $piston --out "$work/base17" --frames 48 --seed 17 "${dress[@]}"
  offset_base "$work/base17" 0.02 0 0
  report calibration base17
  synth --scenario scenarios/pantograph/scenario.json --preset pantograph-free --out "$work/pfstart" --frames 48 \
    --seed 6 --size 320x240 --background clutter --noise 3
  a0=$(python3 -c 'import json, math, sys; print(json.load(open(sys.argv[1]))["frames"][0]["joints"][0] * 180 / math.pi)' \
    "$work/pfstart/gt.json")
  echo "{\"format\": \"lctrack-init/1\", $pf_base_off, \"joints_deg\": {\"a0\": $a0}}" > "$work/pfstart-init.json"
  report calibration pfstart
fi

if [[ $which == heldout || $which == all ]]; then
  synth --scenario $piston --preset piston-swing --seed 23 --out "$work/swing23"
  report heldout swing23
  synth --scenario $crank3 --preset crank3-swing --seed 4 --size 320x240 --out "$work/c3swing"
  report heldout c3swing
  synth --scenario $crank3 --out "$work/c3init" --frames 48 --seed 8 "${dress[@]}"
  offset_crank "$work/c3init" 45
  report heldout c3init
  synth --scenario $piston --out "$work/pinit" --frames 48 --seed 5 "${dress[@]}"
  offset_crank "$work/pinit" 60
  report heldout pinit
  synth --scenario $piston --out "$work/distortion" --frames 48 "${dress[@]}" --distortion=-0.8,0.5,0,0,0
  # Zero every camera's distortion in calib.yaml (D_i's data, which may span lines).
  awk '/^D_[0-9]+:/ { in_d = 1 }
       in_d && /data:/ { print "   data: [ 0., 0., 0., 0., 0. ]"; skip = ($0 !~ /\]/); in_d = 0; next }
       skip { if ($0 ~ /\]/) skip = 0; next }
       { print }' "$work/distortion/calib.yaml" > "$work/calib.yaml"
  mv "$work/calib.yaml" "$work/distortion/calib.yaml"
  # Changed after synth, the sequence is no longer synth's: without its
  # manifest (which records calib.yaml's size) track reads it as a recording.
  rm "$work/distortion/manifest.json"
  report heldout distortion
  synth --scenario $piston --out "$work/piston" --frames 60 --seed 13 "${dress[@]}"
  report heldout piston
  synth --scenario scenarios/fourbar/scenario.json --out "$work/fourbar" --frames 60 --seed 6 --size 320x240 \
    --background clutter --noise 3
  report heldout fourbar
  synth --scenario scenarios/pantograph/scenario.json --preset pantograph-free --out "$work/pantograph" --frames 60 \
    --seed 9 --size 320x240 --background clutter --noise 3
  report heldout pantograph
  synth --scenario $piston --preset piston-too-fast --seed 31 --out "$work/ptoofast"
  report heldout ptoofast
  synth --scenario $piston --preset piston-too-fast --seed 32 --size 320x240 --out "$work/ptoofast320"
  report heldout ptoofast320
  synth --scenario $crank3 --preset crank3-too-fast --seed 12 --out "$work/c3toofast"
  report heldout c3toofast
  synth --scenario scenarios/fourbar/scenario.json --preset fourbar-too-fast --seed 14 --size 320x240 \
    --out "$work/fbtoofast"
  report heldout fbtoofast
  synth --scenario $piston --out "$work/pbase" --frames 48 --seed 19 "${dress[@]}"
  offset_base "$work/pbase" -0.03 0 0
  report heldout pbase
  synth --scenario $crank3 --out "$work/c3base" --frames 48 --seed 21 "${dress[@]}"
  offset_base "$work/c3base" 0 0.02 0
  report heldout c3base
  synth --scenario scenarios/fourbar/scenario.json --out "$work/fbbase" --frames 48 --seed 22 --size 320x240 \
    --background clutter --noise 3
  offset_base "$work/fbbase" 0 0 0.015
  report heldout fbbase
fi

# "lost flag  A of B frames off by > 5 deg flagged, C of D within 2 deg flagged"
# (the first two "of"s of each line: a note after them may hold more)
awk '{ set = $1; n = 0; for (i = 1; i <= NF && n < 2; ++i) if ($i == "of") { n++; if (n == 1) { a[set] += $(i - 1); b[set] += $(i + 1) }
                                                                 else { c[set] += $(i - 1); d[set] += $(i + 1) } } }
     END { for (s in a) printf "%-12s total: %d of %d frames off by > 5 deg flagged (%.0f%%), %d of %d within 2 deg flagged (%.1f%%)\n",
                           s, a[s], b[s], b[s] ? 100 * a[s] / b[s] : 0, c[s], d[s], d[s] ? 100 * c[s] / d[s] : 0 }' \
  "$work/totals.txt"
