#!/usr/bin/env bash
# Start from far (the loss issue, part 3): synth short sequences, give
# track a minimal init (--init) (lctrack-init/1: the base and some or none of
# the joints, hand-written as a user would), track with the defaults, and
# print frame 0's largest joint error (wrapped, deg), its base translation
# error, whether frame 0's search chose the state, and eval's figures over
# frames 1.. (the tracker never sees gt.json).
#   bench/init_from_far.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
source bench/lib.sh
bench_start init_from_far.sh "$build" init

first_joints() {  # FILE: frame 0's joint values (rad), space-separated
  awk '/"frames"/ { f = 1 } f && /"joints": \[/ { s = $0; sub(/.*\[/, "", s); sub(/\].*/, "", s); gsub(/,/, " ", s); print s; exit }' "$1"
}
first_base_t() {  # FILE: frame 0's base translation (m), from T_world_base
  awk '/"frames"/ { f = 1 } f && /"T_world_base": \[/ { s = $0; sub(/.*\[/, "", s); sub(/\].*/, "", s); n = split(s, a, ",");
       print a[4], a[8], a[12]; exit }' "$1"
}
frame0() {  # SEQ TRACK_DIR: "frame 0: max joint error, base error, searched"
  local g t
  g=$(first_joints "$1/gt.json"); t=$(first_joints "$2/track.json")
  local e b
  e=$(awk -v g="$g" -v t="$t" 'BEGIN { n = split(g, a, " "); split(t, b, " "); m = 0
        for (i = 1; i <= n; ++i) { d = (b[i] - a[i]) * 180 / 3.141592653589793; d = d - 360 * int(d / 360);
          if (d > 180) d -= 360; if (d < -180) d += 360; if (d < 0) d = -d; if (d > m) m = d } printf "%.2f", m }')
  b=$(awk -v g="$(first_base_t "$1/gt.json")" -v t="$(first_base_t "$2/track.json")" \
        'BEGIN { split(g, a, " "); split(t, b, " "); printf "%.1f", 1000 * sqrt((a[1]-b[1])^2 + (a[2]-b[2])^2 + (a[3]-b[3])^2) }')
  local searched
  searched=$(awk '/"redetected"/ { print ($2 ~ /true/) ? "searched" : "init kept"; exit }' "$2/track.json")
  echo "frame 0: joints off by ${e} deg, base ${b} mm, ${searched}"
}
run() {  # NAME SEQ INIT_JSON: track SEQ from INIT_JSON (track --init; the sequence's own init.json stays as synth wrote it)
  echo "$3" > "$work/init.json"
  "$L" track --sequence "$2" --init "$work/init.json" --out "$work/t" > /dev/null
  "$L" eval --sequence "$2" --track "$work/t/track.json" --out "$work/r.json" > "$work/e.txt"
  printf '%-34s %s | frames 1..: %s, %s\n' "$1" "$(frame0 "$2" "$work/t")" \
    "$(grep -E "^ *joint angle error" "$work/e.txt" | sed 's/^ *joint angle error *//; s/  */ /g')" \
    "$(head -1 "$work/e.txt" | sed 's/.*given), //')"
  grep -o '"cpu_recover_ms": [0-9.e+-]*' "$work/t/track.json" | head -1 | sed 's/^/    frame 0 search /'
}
deg() { awk -v r="$1" -v o="$2" 'BEGIN { printf "%.6f", r * 180 / 3.141592653589793 + o }'; }

dress=(--background clutter --distractors 2 --noise 3)
for sc in piston crank3 fourbar; do
  "$L" synth --scenario scenarios/$sc/scenario.json --out "$work/$sc" --frames 12 --size 320x240 --seed 5 "${dress[@]}" > /dev/null
  c0=$(first_joints "$work/$sc/gt.json" | cut -d' ' -f1)
  base=$(grep -o '"base": {"pose": {[^}]*}' scenarios/$sc/scenario.json | sed 's/"base": {"pose": /"base": /')
  run "$sc: base only" "$work/$sc" "{\"format\": \"lctrack-init/1\", $base}"
  for off in 30 90 180; do
    run "$sc: crank ${off} deg off" "$work/$sc" \
      "{\"format\": \"lctrack-init/1\", $base, \"joints_deg\": {\"crank\": $(deg "$c0" $off)}}"
  done
done

# Free base: the pantograph-free preset, its base 2 cm and 10 deg off.
"$L" synth --scenario scenarios/pantograph/scenario.json --preset pantograph-free --out "$work/pf" --frames 12 \
  --size 320x240 --seed 5 --background clutter --noise 3 > /dev/null
a0=$(first_joints "$work/pf/gt.json" | cut -d' ' -f1)
pf_true=$pf_base_true
pf_off=$pf_base_off
run "pantograph-free: base only" "$work/pf" "{\"format\": \"lctrack-init/1\", $pf_true}"
run "pantograph-free: a0 30 deg off" "$work/pf" \
  "{\"format\": \"lctrack-init/1\", $pf_true, \"joints_deg\": {\"a0\": $(deg "$a0" 30)}}"
run "pantograph-free: base 2 cm/10 deg off" "$work/pf" \
  "{\"format\": \"lctrack-init/1\", $pf_off, \"joints_deg\": {\"a0\": $(deg "$a0" 0)}}"
run "pantograph-free: base off, a0 30 off" "$work/pf" \
  "{\"format\": \"lctrack-init/1\", $pf_off, \"joints_deg\": {\"a0\": $(deg "$a0" 30)}}"
run "pantograph-free: base off only" "$work/pf" "{\"format\": \"lctrack-init/1\", $pf_off}"
# The same sequence with depth images (synth --depth, the default noise):
# the depth modality sees the tilt the silhouettes hardly do.
"$L" synth --scenario scenarios/pantograph/scenario.json --preset pantograph-free --out "$work/pfd" --frames 12 \
  --size 320x240 --seed 5 --background clutter --noise 3 --depth > /dev/null
run "pantograph-free + depth: base 2 cm/10 deg off" "$work/pfd" \
  "{\"format\": \"lctrack-init/1\", $pf_off, \"joints_deg\": {\"a0\": $(deg "$a0" 0)}}"
run "pantograph-free + depth: base off, a0 30 off" "$work/pfd" \
  "{\"format\": \"lctrack-init/1\", $pf_off, \"joints_deg\": {\"a0\": $(deg "$a0" 30)}}"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
