#!/usr/bin/env python3
"""One line for a track against its truth, for the bench scripts:
   bench/track_line.py LABEL OUT   (OUT: the folder with track.json and eval's report.json)
Base rms, joint rms / max, lost frames, the frames tracked coarse to fine
(track.json coarse_levels > 0), retried, retries kept and retries that
confirmed their track, and cpu_ms mean and median over the frames after
frame 0."""
import json
import statistics
import sys

label, out = sys.argv[1:3]
r = json.load(open(out + "/report.json"))
frames = json.load(open(out + "/track.json"))["frames"][1:]
if not frames:
    sys.exit("track_line.py: %s/track.json has no frame after frame 0" % out)
cpu = [f["cpu_ms"] for f in frames]
count = lambda key: sum(1 for f in frames if f.get(key))
coarse = sum(1 for f in frames if f.get("coarse_levels", 0) > 0)
base = r.get("base_translation_error_mm")
base_text = "base rms %.2f mm" % base["rms"] if base else "fixed base"
j = r["joint_angle_error_deg"]
print("%-36s %s | joints rms %.3f max %.2f deg | lost %d of %d | coarse to fine %d, retried %d, kept %d, confirmed %d"
      " | cpu_ms mean %.1f median %.1f"
      % (label, base_text, j["rms"], j["max"], r["lost_frames"], r["evaluated_frames"], coarse, count("retried"),
         count("retry_kept"), count("retry_confirmed"), statistics.mean(cpu), statistics.median(cpu)))
