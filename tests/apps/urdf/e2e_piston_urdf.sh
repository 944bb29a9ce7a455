#!/usr/bin/env bash
# e2e_piston_urdf.sh LCTRACK SOURCE_DIR WORK: the piston as a hand-written URDF
# (scenarios/urdf/lctrack_piston: rotated link frames, rpy origins,
# package:// and relative mesh names, PLY meshes in mm with scale 0.001,
# fixed links, the loop in piston.extras.json) -> import-urdf -> track a
# synthetic piston sequence with it, and with the piston's own mechanism.
# Fails unless every joint's rms error of the two tracks is within 0.01 deg
# (issue 15) and neither loses a frame.
set -euo pipefail
lctrack=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
pkg=$src/scenarios/urdf/lctrack_piston
# The package is found above the URDF (no --package, no ROS_PACKAGE_PATH).
env -u ROS_PACKAGE_PATH "$lctrack" import-urdf "$pkg/urdf/piston.urdf" --extras "$pkg/urdf/piston.extras.json" --out "$work/model/piston.json"
"$lctrack" synth --scenario "$src/scenarios/piston/scenario.json" --out "$work/seq" --frames 24 --size 320x240 --threads 2
"$lctrack" track --sequence "$work/seq" --out "$work/native"
"$lctrack" track --sequence "$work/seq" --out "$work/urdf" --model "$work/model/piston.json"
"$lctrack" eval --sequence "$work/seq" --track "$work/native/track.json" --out "$work/native/report.json"
"$lctrack" eval --sequence "$work/seq" --track "$work/urdf/track.json" --out "$work/urdf/report.json"
python3 - "$work/native/report.json" "$work/urdf/report.json" <<'PY'
import json, sys
native, urdf = (json.load(open(f)) for f in sys.argv[1:3])
ok = native["lost_frames"] == 0 and urdf["lost_frames"] == 0
for joint, n in native["joint_angle_error_deg"]["per_joint"].items():
    u = urdf["joint_angle_error_deg"]["per_joint"][joint]
    d = abs(u["rms"] - n["rms"])
    ok = ok and d <= 0.01
    print("%-7s rms native %.5f deg, URDF %.5f deg, difference %.6f deg (at most 0.01)" % (joint, n["rms"], u["rms"], d))
print("lost frames: native %d, URDF %d" % (native["lost_frames"], urdf["lost_frames"]))
sys.exit(0 if ok else 1)
PY
