# Sourced by the bench scripts that track a sequence before and after a
# change of the tracker's defaults, from the repository's root (they cd
# there). Needs L (the lctrack binary) and work (the scratch folder holding
# the sequences).
#   ab_track SEQ MODALITIES BEFORE_ARGS...
# tracks $work/SEQ with LP_NUM_THREADS=0 twice, with BEFORE_ARGS (e.g.
# --set retry_confirm_px=0) and at the defaults (MODALITIES "default": the
# sequence's own, else --modalities MODALITIES), evaluates each against the
# truth and prints one line for each (bench/track_line.py).
ab_track() {
  local seq=$1 modalities=$2 variant out
  shift 2
  for variant in before now; do
    local args=()
    [[ $modalities != default ]] && args+=(--modalities "$modalities")
    [[ $variant == before ]] && args+=("$@")
    out="$work/$seq-$modalities-$variant"
    LP_NUM_THREADS=0 "$L" track --sequence "$work/$seq" --out "$out" "${args[@]}" > /dev/null
    "$L" eval --sequence "$work/$seq" --track "$out/track.json" --out "$out/report.json" > /dev/null
    bench/track_line.py "$(printf '%-17s %-10s %s' "$seq" "$modalities" "$variant")" "$out"
  done
}
