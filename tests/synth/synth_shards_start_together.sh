#!/usr/bin/env bash
# synth_shards_start_together.sh LCTRACK SOURCE_DIR WORK: two shards of one
# sequence started at the same moment into one folder (GNU parallel, a Slurm
# array). The second finds the first "starting": its in-progress manifest
# written, its scenario.json not yet. It waits for that scenario.json and
# then runs (it used to refuse the folder as "holds no shard of this
# sequence"); with the manifest older than 60 s (a shard killed then) it
# refuses at once. --resume keeps the temporary common files of a process
# still running and removes those of a dead one.
set -uo pipefail
lctrack=$1 src=$2 work=$3
fail() { echo "synth_shards_start_together: FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
synth=("$lctrack" synth --scenario "$src/scenarios/piston/scenario.json" --frames 6 --size 160x120 --threads 1)
"${synth[@]}" --out "$work/ref" --shard 0/2 >/dev/null || fail "reference shard 0/2 failed"
starting() {  # the in-progress manifest shard 0/2 writes first, alone in a new folder
  mkdir -p "$1"
  printf '{\n  "format": "lctrack-manifest/1",\n  "status": "in_progress",\n  "frames_total": 6,\n  "shard": {"index": 0, "count": 2},\n  "frames_in_shard": 3,\n  "files": []\n}\n' \
    >"$1/manifest.shard-0-of-2.json"
}

# Shard 1 waits while shard 0 is "starting", and runs once its scenario.json is there.
starting "$work/d"
"${synth[@]}" --out "$work/d" --shard 1/2 >"$work/d.out" 2>&1 &
pid=$!
sleep 1.5
kill -0 "$pid" 2>/dev/null || fail "shard 1 did not wait for the starting shard: $(cat "$work/d.out")"
[[ ! -e $work/d/manifest.shard-1-of-2.json ]] || fail "shard 1 wrote before the starting shard's scenario.json was there"
cp -r "$work/ref/meshes" "$work/ref/scenario.json" "$work/d/"
wait "$pid"; code=$?
cat "$work/d.out"
[[ $code -eq 0 ]] || fail "shard 1 failed after the scenario.json appeared (exit $code)"
grep -q '"status": "complete"' "$work/d/manifest.shard-1-of-2.json" || fail "shard 1 is not complete"

# A starting manifest from two minutes ago is a killed shard: refused at once.
starting "$work/old"
touch -d '2 minutes ago' "$work/old/manifest.shard-0-of-2.json"
start=$(date +%s)
"${synth[@]}" --out "$work/old" --shard 1/2 >"$work/old.out" 2>&1; code=$?
cat "$work/old.out"
[[ $code -eq 2 ]] || fail "shard 1 beside a stale starting manifest: expected exit 2, got $code"
grep -qF "is not empty and holds no shard of this sequence" "$work/old.out" || fail "not the refusal expected"
(( $(date +%s) - start < 10 )) || fail "shard 1 waited for a stale manifest"

# --resume of shard 0: a live process's temporary gt.json stays, a dead one's goes.
cp -r "$work/ref" "$work/r"
sed -i 's/"status": "complete"/"status": "in_progress"/' "$work/r/manifest.shard-0-of-2.json"
rm "$work/r/cam0/000004.png"
sleep 30 & live=$!
bash -c 'exit 0' & dead=$!
wait "$dead"
touch "$work/r/gt.json.tmp.$live.0" "$work/r/gt.json.tmp.$dead.0"
"${synth[@]}" --out "$work/r" --shard 0/2 --resume >"$work/r.out" 2>&1 || fail "--resume failed: $(cat "$work/r.out")"
[[ -e $work/r/gt.json.tmp.$live.0 ]] || fail "--resume removed the temporary of a running process"
[[ ! -e $work/r/gt.json.tmp.$dead.0 ]] || fail "--resume kept the temporary of a dead process"
kill "$live"
cmp "$work/r/cam0/000004.png" "$work/ref/cam0/000004.png" || fail "the resumed frame differs"
echo "synth_shards_start_together: ok"
