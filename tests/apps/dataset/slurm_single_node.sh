#!/usr/bin/env bash
# slurm_single_node.sh LCTRACK SOURCE_DIR WORK: a real Slurm run of a plan.
# Starts a throw-away single-node cluster in WORK (munged with its own key and
# socket, slurmctld and slurmd with their own slurm.conf, state and ports
# 16817/16818; Debian's slurm-wlm and munge, as root), submits the plan's
# run_slurm.sbatch with sbatch --wait, and checks that every job is complete
# (dataset status exit 0), that each task's log names its job, and that a
# second submission of --array=<the --todo list> after one shard's manifest
# is deleted redoes just that job. Stops the daemons it started (by their
# pid files). Exit 77 (ctest SKIP) saying why when no cluster can be started
# here: not root, slurm-wlm or munge not installed, or a daemon that does not
# come up.
set -uo pipefail
lctrack=$1 src=$2 work=$3
skip() { echo "slurm_single_node: SKIP: $*"; exit 77; }
fail() { echo "slurm_single_node: FAIL: $*" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || skip "not root (slurmd must run as root to start jobs as their user)"
for tool in munged mungekey slurmctld slurmd sbatch sinfo; do
  command -v "$tool" >/dev/null 2>&1 || skip "$tool not found (Debian: apt-get install slurm-wlm munge)"
done
plugins=$(dirname "$(dpkg -L slurm-wlm-basic-plugins 2>/dev/null | grep -m1 '/auth_munge.so$')")
[[ -f $plugins/auth_munge.so ]] || skip "Slurm's plugins (auth_munge.so) not found"
rm -rf "$work"
mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/log"
chmod 700 "$work/munge"
stop() {  # the daemons this test started, by their pid files; waits until they are gone
  local pids=() p
  for p in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    [[ -s $p ]] && pids+=("$(cat "$p")")
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for _ in $(seq 100); do  # at most 10 s
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [[ $alive -eq 0 ]] && return
    sleep 0.1
  done
  echo "slurm_single_node: daemons still running after 10 s: ${pids[*]}" >&2
}
trap stop EXIT
mungekey --create --keyfile="$work/munge/munge.key" >/dev/null 2>&1 || skip "mungekey failed"
munged --force --socket="$work/munge/munge.sock" --key-file="$work/munge/munge.key" --log-file="$work/log/munged.log" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/seed" >/dev/null 2>&1 ||
  skip "munged did not start: $(tail -3 "$work/log/munged.log" 2>/dev/null)"
host=$(hostname -s)
cat >"$work/slurm.conf" <<CONF
ClusterName=lctracktest
SlurmctldHost=$host
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
PluginDir=$plugins
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF" || skip "slurmctld did not start: $(tail -3 "$work/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" || skip "slurmd did not start: $(tail -3 "$work/log/slurmd.log" 2>/dev/null)"
up=0
for _ in $(seq 100); do  # at most 20 s
  [[ $(sinfo -h -o %t 2>/dev/null) == idle ]] && { up=1; break; }
  sleep 0.2
done
[[ $up -eq 1 ]] || skip "the node did not come up idle: $(sinfo 2>&1 | tail -2); $(tail -3 "$work/log/slurmd.log" 2>/dev/null)"
echo "single-node Slurm up: $(sinfo -h 2>&1)"

cat >"$work/spec.json" <<JSON
{"format": "lctrack-dataset-spec/1", "name": "slurm-node",
 "scenarios": [{"scenario": "$src/scenarios/piston/scenario.json"}],
 "seeds": [1, 2],
 "variations": [{"name": "plain", "synth_args": {"background": "plain", "size": "160x120"}}],
 "frames": 6, "shards": 2, "threads": 1}
JSON
d=$work/plan
"$lctrack" dataset plan "$work/spec.json" --out "$d" >/dev/null || fail "dataset plan failed"
timeout 240 sbatch --wait "$d/run_slurm.sbatch" >"$work/sbatch1.out" 2>&1; code=$?
cat "$work/sbatch1.out"
[[ $code -eq 0 ]] || fail "sbatch --wait: exit $code; logs: $(cat "$d"/logs/slurm-*.out 2>/dev/null)"
"$lctrack" dataset status "$d" || fail "not every job is complete after the Slurm run"
for id in 0 1 2 3; do
  grep -q "^job $id: not_started: " "$d"/logs/slurm-*_"$id".out || fail "task $id's log does not name job $id"
done
rm "$d/seqs/piston-plain-s2/manifest.shard-1-of-2.json"
todo=$("$lctrack" dataset status "$d" --todo 2>/dev/null | paste -sd,)
[[ $todo == 3 ]] || fail "--todo after deleting job 3's manifest: '$todo', expected 3"
rm -f "$d"/logs/slurm-*.out
timeout 240 sbatch --wait --array="$todo" "$d/run_slurm.sbatch" >"$work/sbatch2.out" 2>&1 || fail "second sbatch failed: $(cat "$work/sbatch2.out")"
[[ $(ls "$d"/logs | paste -sd' ') == slurm-*_3.out ]] || fail "the second submission ran other tasks: $(ls "$d/logs")"
"$lctrack" dataset status "$d" || fail "job 3 not complete after the second submission"
echo "slurm_single_node: ok"
