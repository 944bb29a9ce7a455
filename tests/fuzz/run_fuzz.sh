#!/usr/bin/env bash
# run_fuzz.sh HARNESS LIMIT WORKDIR SEED_GLOB...: runs one libFuzzer harness
# over a corpus seeded from the globs' files.
#   LIMIT: seconds (e.g. 60), or runs=N for a fixed number of executions
# WORKDIR/corpus keeps the corpus between runs; a finding is written to
# WORKDIR/crash-*, leak-*, timeout-* or oom-* and fails the run (exit != 0).
# Each execution may take 10 s and 4 GiB at most (a hang or a blow-up is a
# finding). libFuzzer's last lines give the execution count (stat::number_of_executed_units).
set -euo pipefail
harness=$1 limit=$2 work=$3
shift 3
mkdir -p "$work/corpus"
seeds=0
shopt -s nullglob
for g in "$@"; do
  for f in $g; do
    [[ -f $f ]] || continue
    cp -f "$f" "$work/corpus/seed-$(printf '%s' "$f" | md5sum | cut -c1-12)"
    seeds=$((seeds + 1))
  done
done
if [[ $seeds -eq 0 ]]; then echo "run_fuzz.sh: no seed file matched $*" >&2; exit 1; fi
case $limit in
  runs=*) stop=(-runs="${limit#runs=}") ;;
  *) stop=(-max_total_time="$limit") ;;
esac
# The harnesses write each input to a file: in memory (/dev/shm) when there
# is one, which is several times faster than a disk-backed /tmp.
if [[ -z ${TMPDIR:-} && -d /dev/shm && -w /dev/shm ]]; then export TMPDIR=/dev/shm; fi
echo "run_fuzz.sh: $(basename "$harness"), $seeds seed files, ${stop[*]}"
# Coverage counters only: the loaders print nothing, their errors are expected.
exec "$harness" "${stop[@]}" -timeout=10 -rss_limit_mb=4096 -malloc_limit_mb=4096 -print_final_stats=1 \
  -artifact_prefix="$work/" "$work/corpus"
