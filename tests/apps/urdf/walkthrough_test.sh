#!/usr/bin/env bash
# walkthrough_test.sh LCTRACK SOURCE_DIR WORK: runs the README's walkthrough
# (scripts/own_mechanism.sh) as written, then fails unless its track lost no
# frame and its joint-angle rms is within the piston's CI gate
# (scenarios/piston/scenario.json "gates": joint_angle_rms_deg).
set -euo pipefail
lctrack=$1 src=$2 work=$3
LCTRACK=$lctrack "$src/scripts/own_mechanism.sh" "$work"
python3 - "$work/report.json" "$src/scenarios/piston/scenario.json" <<'PY'
import json, re, sys
report = json.load(open(sys.argv[1]))
text = re.sub(r"//[^\n]*", "", open(sys.argv[2]).read())  # the scenario's comments
gate = json.loads(text)["gates"]["joint_angle_rms_deg"]
rms = report["joint_angle_error_deg"]["rms"]
print("walkthrough: %d lost frames, joint angle rms %.4f deg (the piston gate: %.2f)" % (report["lost_frames"], rms, gate))
sys.exit(0 if report["lost_frames"] == 0 and rms <= gate else 1)
PY
