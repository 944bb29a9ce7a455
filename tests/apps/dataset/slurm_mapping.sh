#!/usr/bin/env bash
# slurm_mapping.sh LCTRACK SOURCE_DIR WORK: the plan's run_slurm.sbatch
# without a cluster. Run by bash with SLURM_ARRAY_TASK_ID set, task T runs
# exactly job T of jobs.tsv (its command, and only its shard's files appear);
# LCTRACK_JOB_OFFSET shifts the mapping; an id out of range, a task id that
# is no number and a missing SLURM_ARRAY_TASK_ID fail with exit 2 and a
# message, running nothing. The #SBATCH array spans exactly the jobs.
set -uo pipefail
lctrack=$1 src=$2 work=$3
fail() { echo "slurm_mapping: FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
cat >"$work/spec.json" <<JSON
{"format": "lctrack-dataset-spec/1", "name": "slurm-map",
 "scenarios": [{"scenario": "$src/scenarios/piston/scenario.json"}],
 "seeds": {"from": 3, "count": 1},
 "variations": [{"name": "plain", "synth_args": {"background": "plain", "size": "160x120"}}],
 "frames": 8, "shards": 4, "threads": 1}
JSON
d=$work/plan
"$lctrack" dataset plan "$work/spec.json" --out "$d" >/dev/null || fail "dataset plan failed"
s=$d/run_slurm.sbatch
grep -qx '#SBATCH --array=0-3' "$s" || fail "run_slurm.sbatch: expected #SBATCH --array=0-3: $(grep SBATCH "$s")"
grep -qx "#SBATCH --output=$d/logs/slurm-%A_%a.out" "$s" || fail "run_slurm.sbatch: no --output into $d/logs"
seq=$d/seqs/piston-plain-s3
manifests() { (cd "$seq" 2>/dev/null && ls manifest*.json 2>/dev/null | paste -sd' '); }

SLURM_ARRAY_TASK_ID=2 bash "$s" >"$work/t2.out" 2>&1 || fail "task 2 failed: $(cat "$work/t2.out")"
cat "$work/t2.out"
cmd=$(awk -F'\t' '$1 == 2 { print $4 }' "$d/jobs.tsv")
grep -qxF "job 2: not_started: $cmd" "$work/t2.out" || fail "task 2 did not run job 2's command ($cmd)"
[[ $(manifests) == "manifest.shard-2-of-4.json" ]] || fail "task 2 wrote the manifests '$(manifests)', expected only shard 2's"
[[ $(ls "$seq/cam0" | paste -sd' ') == "000002.png 000006.png" ]] || fail "task 2 wrote the frames $(ls "$seq/cam0"), expected 2 and 6"
[[ $("$lctrack" dataset status "$d" --todo 2>/dev/null | paste -sd,) == 0,1,3 ]] || fail "after task 2: --todo is not 0,1,3"

# Task 0 with an offset of 3 is job 3.
SLURM_ARRAY_TASK_ID=0 LCTRACK_JOB_OFFSET=3 bash "$s" >"$work/t0.out" 2>&1 || fail "task 0 + offset 3 failed: $(cat "$work/t0.out")"
grep -q "^job 3: not_started: " "$work/t0.out" || fail "task 0 + offset 3 did not run job 3: $(cat "$work/t0.out")"
[[ $(manifests) == "manifest.shard-2-of-4.json manifest.shard-3-of-4.json" ]] || fail "after job 3: manifests '$(manifests)'"
# Task 2 again: complete, nothing run.
SLURM_ARRAY_TASK_ID=2 bash "$s" >"$work/t2b.out" 2>&1 || fail "task 2 again failed"
grep -qx "job 2: complete, nothing to do" "$work/t2b.out" || fail "task 2 again: $(cat "$work/t2b.out")"

# Out of range, not a number, unset: exit 2, nothing written.
before=$(find "$seq" | sort | sha256sum)
check_refused() {  # check_refused NAME WORDS ENV...
  local name=$1 words=$2; shift 2
  env "$@" bash "$s" >"$work/$name.out" 2>&1; local code=$?
  cat "$work/$name.out"
  [[ $code -eq 2 ]] || fail "$name: expected exit 2, got $code"
  grep -qF -- "$words" "$work/$name.out" || fail "$name: the message lacks '$words'"
  [[ $(find "$seq" | sort | sha256sum) == "$before" ]] || fail "$name: the sequence changed"
}
check_refused out_of_range "run_job.sh: job id '4': expected 0..3 ($d/jobs.tsv has 4 jobs)" SLURM_ARRAY_TASK_ID=4
check_refused offset_out_of_range "job id '5': expected 0..3" SLURM_ARRAY_TASK_ID=1 LCTRACK_JOB_OFFSET=4
check_refused not_a_number "SLURM_ARRAY_TASK_ID 'x' + LCTRACK_JOB_OFFSET '0': expected non-negative integers" SLURM_ARRAY_TASK_ID=x
check_refused unset "SLURM_ARRAY_TASK_ID is not set" -u SLURM_ARRAY_TASK_ID
echo "slurm_mapping: ok"
