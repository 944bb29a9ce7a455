#!/usr/bin/env bash
# e2e_piston_meshes.sh LCTRACK SOURCE_DIR WORK: the piston with meshes from
# other tools (convert_piston.py: the rod a binary PLY in mm with
# "mesh_transform": {"scale": 0.001}, the piston a .gltf with an external
# .bin) -> synth a short sequence -> track it -> eval. Fails unless the
# sequence is self-contained (its meshes/ holds the .gltf and its .bin, its
# scenario.json keeps the transform), track exits 0, no frame is lost, and
# the joint angle errors match, within 0.05 deg rms and 0.2 deg max, those of
# the same run on the piston's own .glb meshes (the geometry is the same; only
# the PLY's and the glTF's computed normals shade differently).
set -euo pipefail
lctrack=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
python3 "$src/tests/apps/meshes/convert_piston.py" "$src/scenarios/piston" "$work/in"
"$lctrack" synth --scenario "$work/in/scenario.json" --out "$work/seq" --frames 12 --size 320x240 --threads 2
# Self-contained: the glTF and its buffer under their relative names, the PLY copied, the transform kept.
for f in meshes/piston/piston.gltf meshes/piston/bin/piston.bin meshes/rod_ROD_MM.PLY; do
  [[ -f $work/seq/$f ]] || { echo "missing $work/seq/$f" >&2; exit 1; }
done
grep -q '"mesh_transform"' "$work/seq/scenario.json" || { echo "scenario.json lost the mesh_transform" >&2; exit 1; }
# The source meshes are gone: the sequence must not need them.
rm -rf "$work/in"
"$lctrack" track --sequence "$work/seq" --out "$work/track"
"$lctrack" eval --sequence "$work/seq" --track "$work/track/track.json" --out "$work/report.json"
# The same run on the piston's own meshes.
"$lctrack" synth --scenario "$src/scenarios/piston/scenario.json" --out "$work/base_seq" --frames 12 --size 320x240 --threads 2
"$lctrack" track --sequence "$work/base_seq" --out "$work/base_track"
"$lctrack" eval --sequence "$work/base_seq" --track "$work/base_track/track.json" --out "$work/base_report.json"
python3 - "$work/report.json" "$work/base_report.json" <<'PY'
import json, sys
def find(j, key):
    if isinstance(j, dict):
        if key in j:
            return j[key]
        for v in j.values():
            f = find(v, key)
            if f is not None:
                return f
    return None
r, b = (json.load(open(f)) for f in sys.argv[1:3])
e, be = find(r, "joint_angle_error_deg"), find(b, "joint_angle_error_deg")
lost = find(r, "lost_frames")
print("joint angle error deg: PLY mm + glTF .bin rms %.4f max %.4f (lost frames %s); piston's .glb rms %.4f max %.4f"
      % (e["rms"], e["max"], lost, be["rms"], be["max"]))
sys.exit(0 if abs(e["rms"] - be["rms"]) < 0.05 and abs(e["max"] - be["max"]) < 0.2 and lost == 0 else 1)
PY
