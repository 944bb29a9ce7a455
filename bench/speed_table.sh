#!/usr/bin/env bash
# The speed table (issue 12, "Benchmark"): for each case synth a sequence,
# track it with LP_NUM_THREADS=0 (llvmpipe renders on the calling thread, so
# its work is counted in cpu_ms), eval it, and print one markdown row: mean
# and median over frames 1..N-1 of cpu_ms and time_ms, the medians of the
# render / segment / correspond / solve times and of the rounds (iterations),
# the lost frames, and eval's rms / max error per joint (and the base's when
# it is free). The load average before and after and the commit go with it.
#   bench/speed_table.sh [BUILD_DIR] [--frames-scale F] [--cases LIST] [--profiles LIST] [-- TRACK_ARGS...]
# BUILD_DIR defaults to build; F multiplies every case's frames (at least 3);
# LIST is comma-separated (default: all cases; profiles: paper); each case's
# sequence is tracked once per profile (`track --profile P`, one row each);
# TRACK_ARGS go to every `lctrack track`, e.g. -- --set segmentation.iterations=10.
# Cases (all with --background clutter --distractors 2 --noise 3):
#   piston640        scenarios/piston, 640x480, 200 frames (the issue's reference sequence)
#   piston1280       the same at 1280x960, 60 frames
#   piston640-1cam   piston640 seen by cam0 only (preset piston-1cam)
#   pantograph-free  scenarios/pantograph, preset pantograph-free, 640x480, 60 frames
#   pantograph-free-4stage  the same with 4 crossing stages instead of 2
#                    (preset pantograph-free-4stage: 12 bars instead of 8)
# The table goes to stdout, progress and errors to stderr.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
if [[ $# -gt 0 && $1 != --* ]]; then build=$1; shift; fi
scale=1
profiles=paper
cases=piston640,piston1280,piston640-1cam,pantograph-free,pantograph-free-4stage
track_args=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --frames-scale) scale=${2:?--frames-scale needs a number}; shift 2 ;;
    --cases) cases=${2:?--cases needs a list}; shift 2 ;;
    --profiles) profiles=${2:?--profiles needs a list}; shift 2 ;;
    --) shift; track_args=("$@"); break ;;
    *) echo "speed_table.sh: unknown argument '$1' (usage: $0 [BUILD_DIR] [--frames-scale F] [--cases LIST] [--profiles LIST] [-- TRACK_ARGS...])" >&2; exit 2 ;;
  esac
done
[[ $scale =~ ^[0-9]*\.?[0-9]+$ ]] || { echo "speed_table.sh: --frames-scale expects a positive number, got '$scale'" >&2; exit 2; }
L="$build/apps/lctrack"
[[ -x $L ]] || { echo "speed_table.sh: no lctrack at $L" >&2; exit 2; }
IFS=, read -r -a case_list <<< "$cases"
IFS=, read -r -a profile_list <<< "$profiles"
for p in "${profile_list[@]}"; do
  case $p in paper|fast) ;;
    *) echo "speed_table.sh: unknown profile '$p' (paper, fast)" >&2; exit 2 ;;
  esac
done
for c in "${case_list[@]}"; do
  case $c in piston640|piston1280|piston640-1cam|pantograph-free|pantograph-free-4stage) ;;
    *) echo "speed_table.sh: unknown case '$c' (piston640, piston1280, piston640-1cam, pantograph-free, pantograph-free-4stage)" >&2; exit 2 ;;
  esac
done
work=$(mktemp -d /tmp/lctrack-speed.XXXXXX)
trap 'rm -rf "$work"' EXIT
dress=(--background clutter --distractors 2 --noise 3)
piston=scenarios/piston/scenario.json
args_label=${track_args[*]:-defaults}

frames() { awk -v n="$1" -v s="$scale" 'BEGIN { f = int(n * s + 0.5); print (f < 3) ? 3 : f }'; }

row() {  # NAME PROFILE FRAMES TRACK_JSON REPORT_JSON: one markdown row; the cpu_ms mean to $work/cpu.NAME.PROFILE
  python3 - "$@" "$args_label" "$work" <<'EOF'
import json, statistics, sys
name, profile, nframes, track, report, label, work = sys.argv[1:]
frames = json.load(open(track))["frames"]
rest = frames[1:]
def col(key): return [f[key] for f in rest if f.get(key) is not None]
def mean(key): return statistics.fmean(col(key)) if col(key) else float("nan")
def med(key): return statistics.median(col(key)) if col(key) else float("nan")
r = json.load(open(report))
joints = ", ".join(f"{j} {e['rms']:.3f}/{e['max']:.3f}"
                   for j, e in r["joint_angle_error_deg"]["per_joint"].items())
bt, br = r["base_translation_error_mm"]["rms"], r["base_rotation_error_deg"]["rms"]
base = f"{bt:.2f} mm / {br:.3f}°" if bt or br else "fixed"
lost = sum(1 for f in frames if f.get("lost"))
print(f"| {name} | {profile} | {label} | {nframes} | {mean('cpu_ms'):.1f} | {med('cpu_ms'):.1f} | {mean('time_ms'):.1f} | "
      f"{med('time_ms'):.1f} | {med('time_render_ms'):.2f} | {med('time_segment_ms'):.2f} | "
      f"{med('time_correspond_ms'):.2f} | {med('time_solve_ms'):.2f} | {med('iterations'):g} | {lost} | "
      f"{joints} | {base} |")
open(f"{work}/cpu.{name}.{profile}", "w").write(f"{mean('cpu_ms')}\n")
EOF
}

run_case() {  # NAME FRAMES SYNTH_ARGS...: synth, then per profile track, eval, print the row
  local name=$1 n=$2; shift 2
  local seq="$work/$name"
  echo "$name: synth $n frames" >&2
  "$L" synth "$@" --out "$seq" --frames "$n" "${dress[@]}" >&2
  for p in "${profile_list[@]}"; do
    echo "$name: track --profile $p ${track_args[*]:-(defaults)}" >&2
    LP_NUM_THREADS=0 "$L" track --sequence "$seq" --out "$seq-$p" --profile "$p" "${track_args[@]}" >&2
    "$L" eval --sequence "$seq" --track "$seq-$p/track.json" --out "$seq-$p-report.json" > "$seq-$p-eval.txt"
    row "$name" "$p" "$n" "$seq-$p/track.json" "$seq-$p-report.json"
  done
}

echo "commit: $(bench/build_commit.sh "$build")"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| case | profile | track args | frames | cpu_ms mean | cpu_ms median | time_ms mean | time_ms median | render | segment | correspond | solve | rounds | lost | joint error rms/max (deg) | base rms |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for c in "${case_list[@]}"; do
  case $c in
    piston640) run_case $c "$(frames 200)" --scenario $piston --size 640x480 ;;
    piston1280) run_case $c "$(frames 60)" --scenario $piston --size 1280x960 ;;
    piston640-1cam) run_case $c "$(frames 200)" --scenario $piston --preset piston-1cam --size 640x480 ;;
    pantograph-free|pantograph-free-4stage)
      run_case $c "$(frames 60)" --scenario scenarios/pantograph/scenario.json --preset $c --size 640x480 ;;
  esac
done
echo
ratio() {  # A B TEXT: per profile, cpu_ms mean of A over B's, when both ran
  for p in "${profile_list[@]}"; do
    [[ -f $work/cpu.$1.$p && -f $work/cpu.$2.$p ]] &&
      awk -v a="$(cat "$work/cpu.$1.$p")" -v b="$(cat "$work/cpu.$2.$p")" -v t="$3 ($p)" 'BEGIN { printf "%s: %.2f\n", t, a / b }'
  done
  return 0
}
ratio piston1280 piston640 "cpu_ms mean, piston 1280x960 / 640x480"
ratio pantograph-free-4stage pantograph-free "cpu_ms mean, pantograph-free 4 stages / 2 stages"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
