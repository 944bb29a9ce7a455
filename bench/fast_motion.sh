#!/usr/bin/env bash
# Fast motion (issue 12, part 3): the piston's fast presets at 640x480, 60
# frames each, tracked with LP_NUM_THREADS=0 at the defaults, with the
# coarse-to-fine path off (--set pyramid_levels=0) and with the fast profile
# (--profile fast); eval gives the truth's
# image motion (ground_truth_motion_px: the largest frame-to-frame shift of
# a tracked link's vertex) and the errors. One line per track on stdout.
#   bench/fast_motion.sh [BUILD_DIR]
#   piston-fast        the crank at 66 deg per frame from rest
#   piston-swing-fast  +-165 deg every 15 frames, from rest at one end
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
source bench/lib.sh
bench_start fast_motion.sh "$build" fast
for preset in piston-fast piston-swing-fast; do
  "$L" synth --scenario scenarios/piston/scenario.json --preset "$preset" --out "$work/$preset" --size 640x480 \
    > /dev/null
  for variant in defaults no-pyramid fast; do
    args=()
    [[ $variant == no-pyramid ]] && args=(--set pyramid_levels=0)
    [[ $variant == fast ]] && args=(--profile fast)
    out="$work/$preset-$variant"
    LP_NUM_THREADS=0 "$L" track --sequence "$work/$preset" --out "$out" "${args[@]}" > /dev/null
    "$L" eval --sequence "$work/$preset" --track "$out/track.json" --out "$out/report.json" > /dev/null
    python3 - "$preset" "$variant" "$out" <<'PY'
import json, statistics, sys
preset, variant, out = sys.argv[1:4]
r = json.load(open(out + "/report.json"))
frames = json.load(open(out + "/track.json"))["frames"][1:]
cpu = [f["cpu_ms"] for f in frames]
joints = ", ".join("%s %.3f / %.2f" % (n, v["rms"], v["max"])
                   for n, v in r["joint_angle_error_deg"]["per_joint"].items())
m = r["ground_truth_motion_px"]
print("%-18s %-10s motion max %.1f px (median %.1f) | lost %d of %d | rms / max deg: %s | cpu_ms mean %.1f median %.1f"
      % (preset, variant, m["max"], m["median"], r["lost_frames"], r["evaluated_frames"], joints,
         statistics.mean(cpu), statistics.median(cpu)))
PY
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
