#!/usr/bin/env bash
# gate_run.sh LCTRACK WORK SCENARIO PRESET FRAMES SIZE [SYNTH FLAGS...] [--track TRACK FLAGS...]
# One CI accuracy gate: synth (reduced length and size, the given dressing)
# -> mesh-defects model -> track soft with --compare-hard -> track off ->
# eval --gate --compare. Exits with eval's code (3: a threshold missed).
# TRACK FLAGS (after --track) go to both tracks, e.g. --profile fast.
# WORK is a scratch folder under the build tree, kept for inspection
# (WORK/report.json, WORK/plots/).
set -euo pipefail
lctrack=$1 work=$2 scenario=$3 preset=$4 frames=$5 size=$6
shift 6
synth_args=() track_args=()
while [[ $# -gt 0 && $1 != --track ]]; do synth_args+=("$1"); shift; done
[[ $# -gt 0 ]] && { shift; track_args=("$@"); }
rm -rf "$work"
mkdir -p "$work"
preset_args=()
[[ -n $preset && $preset != - ]] && preset_args=(--preset "$preset")
"$lctrack" synth --scenario "$scenario" "${preset_args[@]}" --out "$work/seq" --frames "$frames" --size "$size" "${synth_args[@]}"
"$lctrack" mesh-defects --scenario "$work/seq/scenario.json" --out "$work/model/mechanism.json"
"$lctrack" track --sequence "$work/seq" --out "$work/soft" --model "$work/model/mechanism.json" --compare-hard "${track_args[@]}"
"$lctrack" track --sequence "$work/seq" --out "$work/off" --model "$work/model/mechanism.json" --constraints off "${track_args[@]}"
exec "$lctrack" eval --sequence "$work/seq" --track "$work/soft/track.json" --compare "$work/off/track.json" \
  --out "$work/report.json" --plots "$work/plots" --gate
