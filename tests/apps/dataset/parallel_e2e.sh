#!/usr/bin/env bash
# parallel_e2e.sh LCTRACK SOURCE_DIR WORK: `lctrack dataset plan` of 2
# sequences x 2 shards, run for real with the plan's run_parallel.sh (GNU
# parallel, local cores): status says all 4 jobs complete, track accepts the
# sequences (their manifests check out), and the sharded frames are those of
# an unsharded synth of the same command. Then one job's manifest is deleted
# (not started), one job's PNG deleted (damaged) and one job's synth killed
# with SIGKILL (in progress): status names each, --todo and --failed list
# them, and running run_parallel.sh again completes them to the same bytes
# as the first run.
set -uo pipefail
lctrack=$1 src=$2 work=$3
fail() { echo "parallel_e2e: FAIL: $*" >&2; exit 1; }
command -v parallel >/dev/null || fail "GNU parallel is not installed (scripts/install-deps.sh installs it)"
rm -rf "$work"
mkdir -p "$work"
cat >"$work/spec.json" <<JSON
{
  "format": "lctrack-dataset-spec/1",
  "name": "e2e",
  "scenarios": [{"scenario": "$src/scenarios/piston/scenario.json"}],
  "seeds": [7],
  "variations": [
    {"name": "clean", "synth_args": {"background": "plain", "distractors": 0, "size": "160x120"}},
    {"name": "clutter", "synth_args": {"background": "clutter", "distractors": 1, "noise": 2.5, "size": "160x120"}}
  ],
  "frames": 100,
  "shards": 2,
  "threads": 1
}
JSON
d=$work/plan
"$lctrack" dataset plan "$work/spec.json" --out "$d" || fail "dataset plan failed"
[[ $(wc -l <"$d/jobs.tsv") -eq 5 ]] || fail "jobs.tsv: expected a header and 4 jobs, got $(cat "$d/jobs.tsv")"
for f in plan.json run_job.sh run_parallel.sh run_slurm.sbatch; do [[ -s $d/$f ]] || fail "$d/$f not written"; done
out=$("$lctrack" dataset status "$d"); code=$?
echo "$out"
[[ $code -eq 4 ]] || fail "status before any run: expected exit 4, got $code"
grep -qx "0 of 4 jobs complete, 0 in progress, 4 not started, 0 damaged" <<<"$out" || fail "status before any run: wrong summary"

# The run, two jobs at a time on this machine.
"$d/run_parallel.sh" -j 2 >"$work/run1.out" 2>&1; code=$?
cat "$work/run1.out"
[[ $code -eq 0 ]] || fail "run_parallel.sh: exit $code"
out=$("$lctrack" dataset status "$d"); code=$?
echo "$out"
[[ $code -eq 0 ]] || fail "status after the run: expected exit 0, got $code"
grep -qx "4 of 4 jobs complete, 0 in progress, 0 not started, 0 damaged" <<<"$out" || fail "status after the run: wrong summary"
seqs=("$d/seqs/piston-clean-s7" "$d/seqs/piston-clutter-s7")
for s in "${seqs[@]}"; do
  [[ -f $s/manifest.shard-0-of-2.json && -f $s/manifest.shard-1-of-2.json ]] || fail "$s: shard manifests missing"
  [[ $(find "$s/cam0" -name '*.png' | wc -l) -eq 100 ]] || fail "$s/cam0: expected 100 frames"
done
# track reads the sequence only when its manifests check out (a few frames are enough to show it).
"$lctrack" track --sequence "${seqs[0]}" --out "$work/track" --decode-threads 1 >"$work/track.out" 2>&1 ||
  fail "track refused ${seqs[0]}: $(cat "$work/track.out")"
[[ -s $work/track/track.json ]] || fail "track wrote no track.json"
# The plan's command without --shard gives the same files as its two shards.
cmd=$(awk -F'\t' '$1 == 2 { print $4 }' "$d/jobs.tsv")
[[ $cmd == *"--shard 0/2"* ]] || fail "job 2's command has no --shard 0/2: $cmd"
whole=${cmd/ --shard 0\/2/}
whole=${whole/${seqs[1]}/$work/whole}
bash -c "$whole" >"$work/whole.out" 2>&1 || fail "unsharded synth failed: $(cat "$work/whole.out")"
diff -r -x 'manifest*.json' "${seqs[1]}" "$work/whole" || fail "the sharded sequence differs from the unsharded synth"

sums() { (cd "$d/seqs" && find . -type f ! -name 'manifest*' -print0 | sort -z | xargs -0 sha256sum); }
sums >"$work/sums1"

# Damage: job 1's manifest deleted, one PNG of job 2 deleted, job 3 killed mid-run.
rm "${seqs[0]}/manifest.shard-1-of-2.json"
rm "${seqs[1]}/mask1/000004.png"
cmd3=$(awk -F'\t' '$1 == 3 { print $4 }' "$d/jobs.tsv")
# Job 3 (the odd frames of the clutter sequence, whose even ones are job 2's)
# started over and killed after a few of its frames.
rm "${seqs[1]}/manifest.shard-1-of-2.json"
find "${seqs[1]}" -regex '.*/\(cam\|mask\)[01]/[0-9]*[13579]\.png' -delete
[[ ! -e ${seqs[1]}/cam0/000005.png && -e ${seqs[1]}/cam0/000006.png ]] || fail "the odd frames were not deleted"
bash -c "exec $cmd3" >"$work/killed.out" 2>&1 &
pid=$!
for _ in $(seq 6000); do
  grep -q '"in_progress"' "${seqs[1]}/manifest.shard-1-of-2.json" 2>/dev/null && [[ -e ${seqs[1]}/cam1/000005.png ]] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null; code=$?
[[ $code -eq 137 ]] || fail "job 3's synth was not killed mid-run (exit $code: $(cat "$work/killed.out"))"
out=$("$lctrack" dataset status "$d"); code=$?
echo "$out"
[[ $code -eq 4 ]] || fail "status after the damage: expected exit 4, got $code"
grep -qx "1 of 4 jobs complete, 1 in progress, 1 not started, 1 damaged" <<<"$out" || fail "status after the damage: wrong summary"
grep -qP '^1\tnot_started\t1/2\tseqs/piston-clean-s7$' <<<"$out" || fail "job 1 not reported not started"
grep -qP '^2\tdamaged\t0/2\tseqs/piston-clutter-s7\t\(.*mask1/000004.png: missing' <<<"$out" || fail "job 2 not reported damaged, naming the file"
grep -qP '^3\tin_progress\t1/2\t' <<<"$out" || fail "job 3 not reported in progress"
[[ $("$lctrack" dataset status "$d" --todo 2>/dev/null | paste -sd,) == 1,2,3 ]] || fail "--todo: expected 1,2,3"
[[ $("$lctrack" dataset status "$d" --failed 2>/dev/null | paste -sd,) == 2,3 ]] || fail "--failed: expected 2,3"
"$lctrack" track --sequence "${seqs[1]}" --out "$work/track2" --decode-threads 1 >"$work/track2.out" 2>&1
[[ $? -eq 2 ]] || fail "track accepted the damaged sequence"

# Running the script again redoes exactly the three jobs, to the same bytes.
"$d/run_parallel.sh" -j 2 >"$work/run2.out" 2>&1; code=$?
cat "$work/run2.out"
[[ $code -eq 0 ]] || fail "second run_parallel.sh: exit $code"
grep -q "job 1: not_started:" "$work/run2.out" || fail "job 1 was not started"
grep -q "job 2: damaged: .* --force" "$work/run2.out" || fail "job 2 was not started over with --force"
grep -q "job 3: in_progress: .* --resume" "$work/run2.out" || fail "job 3 was not resumed"
grep -q "already present, skipped" "$work/run2.out" || fail "the resumed job kept no frame"
if grep -q "job 0:" "$work/run2.out"; then fail "job 0 (complete) was run again"; fi
out=$("$lctrack" dataset status "$d"); code=$?
echo "$out"
[[ $code -eq 0 ]] || fail "status after the second run: expected exit 0, got $code"
sums >"$work/sums2"
diff "$work/sums1" "$work/sums2" || fail "the re-run sequences differ from the first run"
if find "$d/seqs" -name '*.tmp.*' | grep -q .; then fail "temporaries left"; fi
"$lctrack" track --sequence "${seqs[1]}" --out "$work/track3" --decode-threads 1 >"$work/track3.out" 2>&1 ||
  fail "track refused the completed sequence: $(cat "$work/track3.out")"
# A third run has nothing to do.
"$d/run_parallel.sh" >"$work/run3.out" 2>&1 || fail "third run_parallel.sh failed"
if grep -q "job " "$work/run3.out"; then fail "the third run ran a job: $(cat "$work/run3.out")"; fi
echo "parallel_e2e: ok"
