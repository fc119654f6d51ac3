#!/usr/bin/env bash
# A campaign on a real Slurm: a one-node cluster on this machine (munged with a fresh key, then
# slurmctld and slurmd with a generated slurm.conf naming this host, its cores and memory, state
# and spool in a temporary folder, on free ports), a small campaign submitted through
# scripts/campaign-slurm.sh (an array of 3 shards, then the merge after them), and the merged
# summary checked against the same campaign run with --jobs. Stops the daemons it started.
# Skips (exit status 77, the reason printed) when it cannot start them: not root, or Slurm and
# MUNGE not installed (scripts/install-deps.sh installs slurm-wlm and munge).
#
#   tests/eval/slurm_campaign_test.sh BUILD/bin/sleipnir SOURCE_DIR
set -euo pipefail
bin="$1"
src="$2"

skip() { echo "SKIPPED: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not root (uid $(id -u)): slurmd and munged must start as root here; CI runs as root"
for b in munged munge slurmctld slurmd sbatch scontrol sinfo; do
  command -v "$b" >/dev/null || skip "no '$b' on PATH: install Debian's slurm-wlm and munge (scripts/install-deps.sh)"
done
command -v python3 >/dev/null || skip "no python3 to compare the summaries"

tmp=$(mktemp -d /tmp/sleipnir-slurm.XXXXXX)
chmod 755 "$tmp"  # munged wants its socket's folder searchable by all
pids=()
cleanup() {
  local rc=$?
  # The daemons this test started, by their pids, newest first; then wait for each to end.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[$i]}" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for log in slurmctld.log slurmd.log munged.log campaign/slurm/shard-0.out campaign/slurm/merge.out; do
      [ -f "$tmp/$log" ] && { echo "--- $log (last lines)"; tail -n 20 "$tmp/$log"; }
    done
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
# Polls `what` (a command) until it succeeds, every 0.5 s, at most `limit` seconds.
wait_for() {
  local limit=$1 what=$2 i
  for ((i = 0; i < limit * 2; i++)); do
    if eval "$what" >/dev/null 2>&1; then return 0; fi
    sleep 0.5
  done
  echo "FAILED: '$what' not true after ${limit} s"
  return 1
}

# MUNGE: a fresh key, its own socket.
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge.socket" --pid-file="$tmp/munged.pid" \
       --log-file="$tmp/munged.log" --seed-file="$tmp/munged.seed" &
pids+=($!)
wait_for 30 "munge -S '$tmp/munge.socket' -n | unmunge -S '$tmp/munge.socket'" || skip "munged did not start (see above)"

# Slurm: this host with the cores and memory slurmd finds, state and spool here, free ports.
host=$(hostname -s)
node=$(slurmd -C | head -n 1 | sed 's/ UpTime=.*//')
mkdir -p "$tmp/state" "$tmp/spool"
cat >"$tmp/slurm.conf" <<CONF
ClusterName=sleipnirtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge.socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
MinJobAge=600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=campaign Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -f "$SLURM_CONF" &
pids+=($!)
wait_for 60 "scontrol ping | grep -q UP"
slurmd -D -f "$SLURM_CONF" -N "$host" &
pids+=($!)
wait_for 60 "[ \"\$(sinfo -h -n '$host' -o %t)\" = idle ]"
echo "slurm: one node '$host' ($node) up"

# The campaign through the script, and the same campaign on this machine's threads.
campaign=(--trials 6 --seed 31 --cans 2 --perception none)
timeout 300 "$src/scripts/campaign-slurm.sh" --bin "$bin" --shards 3 --dir "$tmp/campaign" --out "$tmp/merged" --wait \
  -- "${campaign[@]}"
for k in 0 1 2; do
  grep -q '"state": "finished"' "$tmp/campaign/progress-shard-$k-of-3.json" || { echo "FAILED: shard $k did not finish"; exit 1; }
done
set +e
"$bin" sim "${campaign[@]}" --jobs 2 --quiet --out "$tmp/local"
rc=$?
set -e
[ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || { echo "FAILED: the local campaign exited $rc"; exit 1; }

python3 - "$tmp/merged/summary.json" "$tmp/local/summary.json" <<'PY'
import json, sys
def comparable(path):
    s = json.load(open(path))
    s.pop("cost")
    s["campaign"].pop("folders")
    for t in s["per_trial"]:
        for k in ("wall_s", "cpu_s", "host", "perception_ms_mean"):
            t.pop(k, None)
    for g in s["gallery"]:
        g.pop("command")
    return s
merged, local = comparable(sys.argv[1]), comparable(sys.argv[2])
assert merged["trials"] == 6 and not merged["partial"], (merged["trials"], merged["partial"])
if merged != local:
    for k in sorted(set(merged) | set(local)):
        if merged.get(k) != local.get(k):
            print("FAILED: summary key", k, "differs:", merged.get(k), "vs", local.get(k))
    sys.exit(1)
print("merged summary from Slurm == the campaign run with --jobs: %d trials, %d succeeded, %d collisions"
      % (merged["trials"], merged["succeeded"], merged["collisions"]))
PY
echo "PASSED"
