#!/usr/bin/env bash
# synth_kill_resume.sh LCTRACK SOURCE_DIR WORK: a synth killed with SIGKILL
# after a few frames leaves a directory that track and eval refuse (exit 2,
# naming the manifest and "in progress"); `synth --resume` of the same
# command completes it byte for byte as an uninterrupted run writes it, and
# track then accepts it. Fails (not passes) when the kill came too late to
# leave the run unfinished.
set -uo pipefail
lctrack=$1 src=$2 work=$3
fail() { echo "synth_kill_resume: FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
frames=200
synth=("$lctrack" synth --scenario "$src/scenarios/piston/scenario.json" --frames $frames --size 160x120 --threads 1)
seq=$work/killed

"${synth[@]}" --out "$seq" >"$work/killed.out" 2>&1 &
pid=$!
# Until frame 2 is in place (a test, no process started: the run is quick).
for _ in $(seq 6000); do  # at most 60 s
  [[ -e $seq/cam0/000002.png ]] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
code=$?
present=$(find "$seq/cam0" -name '[0-9]*.png' 2>/dev/null | wc -l)
echo "killed synth (exit $code) with $present of $frames cam0 frames present"
[[ $code -eq 137 ]] || fail "synth was not killed by SIGKILL (exit $code: it finished or failed first; $(cat "$work/killed.out"))"
grep -q '"status": "in_progress"' "$seq/manifest.json" || fail "$seq/manifest.json is not in progress after the kill"
[[ $present -lt $frames ]] || fail "all $frames frames were written before the kill: nothing to resume"

# track and eval refuse the unfinished directory.
"$lctrack" track --sequence "$seq" --out "$work/track_killed" --decode-threads 1 >"$work/track_killed.out" 2>&1
code=$?
cat "$work/track_killed.out"
[[ $code -eq 2 ]] || fail "track of the killed sequence: expected exit 2, got $code"
grep -qF "$seq/manifest.json: status: in progress: synth did not finish" "$work/track_killed.out" ||
  fail "track does not name the manifest and the unfinished run"
[[ ! -e $work/track_killed/track.json ]] || fail "track wrote a track.json of the killed sequence"
"$lctrack" eval --sequence "$seq" --track "$seq/gt.json" --out "$work/eval_killed/report.json" >"$work/eval_killed.out" 2>&1
code=$?
cat "$work/eval_killed.out"
[[ $code -eq 2 ]] || fail "eval of the killed sequence: expected exit 2, got $code"
grep -qF "$seq/manifest.json: status: in progress" "$work/eval_killed.out" || fail "eval does not name the unfinished manifest"

# --resume completes it; an uninterrupted run of the same command gives the same bytes.
"${synth[@]}" --out "$seq" --resume >"$work/resume.out" 2>&1 || fail "synth --resume failed: $(cat "$work/resume.out")"
cat "$work/resume.out"
grep -q "already present, skipped" "$work/resume.out" || fail "synth --resume skipped no frame"
"${synth[@]}" --out "$work/whole" >"$work/whole.out" 2>&1 || fail "the uninterrupted synth failed: $(cat "$work/whole.out")"
diff -r "$seq" "$work/whole" || fail "the resumed sequence differs from the uninterrupted run"
grep -q '"status": "complete"' "$seq/manifest.json" || fail "$seq/manifest.json is not complete after --resume"
if find "$seq" -name '*.tmp.*' | grep -q .; then fail "temporaries left after --resume"; fi

# A second --resume has nothing to do.
"${synth[@]}" --out "$seq" --resume >"$work/again.out" 2>&1 || fail "a second synth --resume failed"
grep -q "nothing to resume" "$work/again.out" || fail "a second --resume does not say there is nothing to do: $(cat "$work/again.out")"

"$lctrack" track --sequence "$seq" --out "$work/track" --decode-threads 1 >"$work/track.out" 2>&1 ||
  fail "track of the resumed sequence failed: $(cat "$work/track.out")"
[[ -s $work/track/track.json ]] || fail "no track.json of the resumed sequence"
echo "synth_kill_resume: ok"
