#!/usr/bin/env bash
# own_mechanism.sh [WORK]: the README's walkthrough "Your own mechanism", end
# to end: PLY scans in millimetres and a hand-written URDF
# (scenarios/urdf/lctrack_piston) -> import-urdf -> a tracking model -> a
# stereo recording tracked with it. The recording is a synthetic stand-in
# (synth's images and calibration without its ground truth), so that the
# last step can score the track. WORK defaults to own/; LCTRACK to
# build/apps/lctrack. CI runs it (test walkthrough.own_mechanism).
set -euo pipefail
cd "$(dirname "$0")/.."
L=${LCTRACK:-build/apps/lctrack}
W=${1:-own}
P=scenarios/urdf/lctrack_piston
rm -rf "$W" && mkdir -p "$W/model"

# 1. Scans: PLY in millimetres, as a scanner writes them. The package's
#    meshes/ were made from the piston's parts this way:
$L mesh-convert scenarios/piston/meshes/crank.glb "$W/crank.ply" --scale 1000
cmp "$W/crank.ply" "$P/meshes/crank.ply"

# 2. The URDF names them package://lctrack_piston/meshes/*.ply with scale
#    0.001; the loop (the piston on the bore's axis), the block's role and the
#    assembly guess go in the extras file.
$L import-urdf "$P/urdf/piston.urdf" --extras "$P/urdf/piston.extras.json" --out "$W/model/piston.json"

# 3. A tracking model: the mechanism and the tracker's options.
cat > "$W/model/model.json" <<'JSON'
{"format": "lctrack-model/1", "mechanism": "piston.json",
 "tracker": {"constraints": "soft", "constraint_weight": 100, "fix_base": true,
             "segmentation": {"lambda": 0.05, "window_px": 31, "iterations": 20}}}
JSON

# 4. The recording: one PNG folder per camera, the stereo calibration
#    (calib.yaml, or OpenCV stereo_calib's intrinsics.yml + extrinsics.yml,
#    with --calib-unit mm when T is in mm) and a rough init.json: the base
#    pose and the crank 8 deg off.
$L synth --scenario scenarios/piston/scenario.json --out "$W/truth" --frames 60
mkdir -p "$W/rec" && cp -r "$W/truth/cam0" "$W/truth/cam1" "$W/truth/calib.yaml" "$W/rec/"
cat > "$W/rec/init.json" <<'JSON'
{"format": "lctrack-init/1", "base": {"position_m": [0, 0, 0.048], "rpy_deg": [0, 0, 0]},
 "joints_deg": {"crank": 8}}
JSON

# 5. Track it (overlays in debug/), then score it against the truth synth kept.
$L track --sequence "$W/rec" --model "$W/model/model.json" --out "$W/track" --debug-dir "$W/debug"
$L eval --sequence "$W/truth" --track "$W/track/track.json" --out "$W/report.json" --plots "$W/plots"
