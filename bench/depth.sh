#!/usr/bin/env bash
# Depth (issue 16): the pantograph presets at 640x480 synthesised with
# --depth (the default depth noise), each tracked with LP_NUM_THREADS=0 with
# silhouettes alone (--modalities silhouette) and with depth
# (--modalities silhouette,depth; silhouette,region,depth, the default on
# such a sequence), and the same with the fast profile (--profile fast:
# region, region,depth); eval against the truth. One line
# per track on stdout (PROFILE:MODALITIES): base translation rms, joint rms
# and max, ground-plane deviation, lost frames, cpu_ms.
#   bench/depth.sh [BUILD_DIR] [FRAMES]   (FRAMES: fewer than the presets' 250 and 585)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
frames=${2:-}
source bench/lib.sh
bench_start depth.sh "$build" depth
frame_args=()
[[ -n $frames ]] && frame_args=(--frames "$frames")
synth_pantograph_depth "${frame_args[@]}"
for preset in pantograph-free pantograph-plane; do
  for variant in paper:silhouette paper:silhouette,depth paper:silhouette,region,depth fast:region fast:region,depth; do
    profile=${variant%%:*} modalities=${variant#*:}
    out="$work/$preset-$profile-$modalities"
    LP_NUM_THREADS=0 "$L" track --sequence "$work/$preset" --out "$out" --profile "$profile" --modalities "$modalities" \
      > /dev/null
    "$L" eval --sequence "$work/$preset" --track "$out/track.json" --out "$out/report.json" > /dev/null
    python3 - "$preset" "$profile:$modalities" "$out" <<'PY'
import json, statistics, sys
preset, modalities, out = sys.argv[1:4]
r = json.load(open(out + "/report.json"))
frames = json.load(open(out + "/track.json"))["frames"][1:]
cpu = [f["cpu_ms"] for f in frames]
j = r["joint_angle_error_deg"]
plane = r.get("ground_plane_deviation_mm")
plane_text = "plane mean %.2f mm" % plane["mean"] if plane else "no plane"
print("%-16s %-30s base rms %.2f mm, %.2f deg | joints rms %.3f max %.2f deg | %s | lost %d of %d | cpu_ms mean %.1f median %.1f"
      % (preset, modalities, r["base_translation_error_mm"]["rms"], r["base_rotation_error_deg"]["rms"], j["rms"], j["max"],
         plane_text, r["lost_frames"], r["evaluated_frames"], statistics.mean(cpu), statistics.median(cpu)))
PY
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
