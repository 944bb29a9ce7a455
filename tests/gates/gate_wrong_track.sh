#!/usr/bin/env bash
# gate_wrong_track.sh LCTRACK OFFSET_JOINT WORK SCENARIO
# Shows that a gate can fail: the ground truth itself passes the angle gates,
# the ground truth with the crank 10 degrees off makes `eval --gate` exit 3
# naming the angle figures; bad input (a track of the wrong length, a missing
# or malformed file, --gate without the scenario's thresholds) exits 2.
set -uo pipefail
lctrack=$1 offset_joint=$2 work=$3 scenario=$4
fail() { echo "gate_wrong_track: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
"$lctrack" synth --scenario "$scenario" --out "$work/seq" --frames 6 --size 160x120 >/dev/null || fail "synth failed"
seq=$work/seq

"$offset_joint" "$seq/scenario.json" "$seq/gt.json" "$work/wrong.json" crank 10 || fail "offset_joint failed"
"$lctrack" eval --sequence "$seq" --track "$work/wrong.json" --out "$work/wrong_report.json" --gate \
  >"$work/wrong.out" 2>"$work/wrong.err"
code=$?
cat "$work/wrong.out" "$work/wrong.err"
[[ $code -eq 3 ]] || fail "wrong track: expected exit 3, got $code"
grep -q "joint_angle_error_deg.rms" "$work/wrong.err" || fail "the miss does not name joint_angle_error_deg.rms"
grep -q "joint_angle_error_deg.max" "$work/wrong.err" || fail "the miss does not name joint_angle_error_deg.max"
grep -q "MISS joint_angle_error_deg.rms" "$work/wrong.out" || fail "the table does not show the MISS"

# The truth as a track: no angle error, no constraint deviation; it still
# misses soft_hard_deg (absent) and off_soft_ratio (no --compare).
"$lctrack" eval --sequence "$seq" --track "$seq/gt.json" --out "$work/gt_report.json" --gate >"$work/gt.out" 2>&1
code=$?
cat "$work/gt.out"
[[ $code -eq 3 ]] || fail "gt without --compare-hard data: expected exit 3, got $code"
grep -q "PASS joint_angle_error_deg.rms" "$work/gt.out" || fail "the truth does not pass the angle rms gate"
grep -q "PASS constraint_deviation_mm.mean" "$work/gt.out" || fail "the truth does not pass the deviation gate"
grep -q "MISS off_soft_ratio" "$work/gt.out" || fail "off_soft_ratio without --compare is not a miss"

# Bad input: a track with fewer frames than gt.json -> exit 2 naming the file.
"$lctrack" synth --scenario "$scenario" --out "$work/seq5" --frames 5 --size 160x120 >/dev/null || fail "synth failed"
"$lctrack" eval --sequence "$seq" --track "$work/seq5/gt.json" --out "$work/bad_report.json" >"$work/bad.out" 2>&1
code=$?
cat "$work/bad.out"
[[ $code -eq 2 ]] || fail "short track: expected exit 2, got $code"
grep -q "seq5/gt.json" "$work/bad.out" || fail "the error does not name the file"
grep -q "'frames'" "$work/bad.out" || fail "the error does not name the field"
[[ ! -e $work/bad_report.json ]] || fail "a report was written for bad input"
# Bad input: a missing track and malformed JSON -> exit 2 naming the file.
"$lctrack" eval --sequence "$seq" --track "$work/missing.json" >"$work/missing.out" 2>&1
code=$?
[[ $code -eq 2 ]] || fail "missing track: expected exit 2, got $code"
grep -q "missing.json" "$work/missing.out" || fail "the error does not name the missing file"
printf '{"format": "lctrack-state/1", ' >"$work/malformed.json"
"$lctrack" eval --sequence "$seq" --track "$work/malformed.json" >"$work/malformed.out" 2>&1
code=$?
[[ $code -eq 2 ]] || fail "malformed track: expected exit 2, got $code"
grep -q "malformed.json" "$work/malformed.out" || fail "the error does not name the malformed file"
# --gate on a folder without scenario.json (no thresholds) -> exit 2.
mkdir -p "$work/empty"
"$lctrack" eval --sequence "$work/empty" --track "$seq/gt.json" --model "$seq/scenario.json" --out "$work/empty/report.json" \
  --gate >"$work/empty.out" 2>&1
code=$?
[[ $code -eq 2 ]] || fail "--gate without scenario.json: expected exit 2, got $code"
echo "gate_wrong_track: ok"
