#!/usr/bin/env bash
# Re-detection's CPU (the loss issue, part 2): cpu_recover_ms of track.json,
# the CPU of Tracker::recover on a lost frame (hypothesis scoring and the
# candidates' tracks), with LP_NUM_THREADS=0 so llvmpipe's rendering counts.
#   bench/redetection.sh [BUILD_DIR] [SEEDS]      (default: build, "1 2 3 4")
# leave-return  the preset piston-leave-return at 640x480 (out of view on
#               frames 10-29, back with the crank 120 deg further; recovery
#               on), per seed, with the scenario's meshes and with the
#               mesh-defects model (a scan-like 42k triangles, as the CI
#               gate tracks it): the median over the frames away, and the
#               return frame's
# swing         piston-swing (seed 7) with recovery on and pyramid_levels=0,
#               so that re-detection finds the crank on most frames (with
#               the pyramid no frame is lost): the median over them
# Each line also gives eval's lost-flag figures and the angle rms of the
# frames not lost (the tracker never reads gt.json).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
seeds=${2:-1 2 3 4}
source bench/lib.sh
bench_start redetection.sh "$build" redetect

report() {  # NAME SEQ OUT: one line
  "$L" eval --sequence "$2" --track "$3/track.json" --out "$3/report.json" > /dev/null
  python3 - "$1" "$3" <<'PY'
import json, statistics, sys
name, out = sys.argv[1:3]
r = json.load(open(out + "/report.json"))
frames = json.load(open(out + "/track.json"))["frames"][1:]
ran = [f for f in frames if f.get("hypotheses", 0) > 0]
none = [f["cpu_recover_ms"] for f in ran if f.get("candidates", 0) == 0]
some = [f["cpu_recover_ms"] for f in ran if f.get("candidates", 0) > 0]
med = lambda v: "%.1f" % statistics.median(v) if v else "-"
d = r["lost_flag"]
t = r.get("tracked_joint_angle_error_deg", {})
print("%-26s re-detections %2d | cpu_recover_ms median: none tracked %s (n %d), candidates tracked %s (n %d, max %s)"
      " | lost %d, recovered %d | off>5 or out of view: %d of %d flagged, good: %d of %d flagged | not lost rms %s deg"
      % (name, len(ran), med(none), len(none), med(some), len(some), "%.0f" % max(some) if some else "-",
         r["lost_frames"], r["recovered"], d["off_5deg_flagged"], d["off_5deg_frames"], d["within_2deg_flagged"],
         d["within_2deg_frames"], "%.3f" % t["rms"] if t else "-"))
PY
}

for seed in $seeds; do
  seq="$work/lr$seed"
  "$L" synth --scenario scenarios/piston/scenario.json --preset piston-leave-return --seed "$seed" --out "$seq" \
    > /dev/null
  "$L" mesh-defects --scenario "$seq/scenario.json" --out "$work/model$seed/mechanism.json" > /dev/null
  LP_NUM_THREADS=0 "$L" track --sequence "$seq" --out "$seq-own" > /dev/null
  report "leave-return seed $seed" "$seq" "$seq-own"
  LP_NUM_THREADS=0 "$L" track --sequence "$seq" --out "$seq-scan" --model "$work/model$seed/mechanism.json" > /dev/null
  report "  mesh-defects model" "$seq" "$seq-scan"
done
"$L" synth --scenario scenarios/piston/scenario.json --preset piston-swing --out "$work/swing" > /dev/null
LP_NUM_THREADS=0 "$L" track --sequence "$work/swing" --out "$work/swing-t" --set recovery=true --set pyramid_levels=0 \
  > /dev/null
report "swing, no pyramid" "$work/swing" "$work/swing-t"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
