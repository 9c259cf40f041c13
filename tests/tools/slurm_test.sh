#!/usr/bin/env bash
# tools/slurm/ on a real single-node Slurm: munged, slurmctld and slurmd started here on loopback
# (host localhost, random free ports), with their own key, socket, config and state in a temporary
# directory, and stopped on the way out whatever happens. A 4-shard sweep goes through
# tools/slurm/submit (sbatch job array, then the merge job); its merged sweep.csv must equal the
# unsharded sweep's, wall-time columns aside; shards that fail cancel the merge. Exit 77 (skipped) when a Slurm or munge binary is absent.
#
#   tests/tools/slurm_test.sh path/to/uvswarm
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: slurm_test.sh UVSWARM" >&2; exit 2; }
uvswarm=$(realpath "$1")
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
export PATH="$PATH:/usr/sbin:/sbin"

for b in munged slurmctld slurmd sbatch sinfo squeue scancel; do
  if ! command -v "$b" >/dev/null; then
    echo "slurm_test: skipped: $b not found (scripts/install-deps.sh installs slurm-wlm and munge)"
    exit 77
  fi
done
user=$(id -un)  # The daemons and the jobs run as whoever runs the test (root in CI).

tmp=$(mktemp -d /tmp/uvswarm-slurm-test.XXXXXX)
chmod 711 "$tmp"
pids=()
cleanup() {
  local status=$?
  set +e
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then
    scancel --quiet --full --user="$user" 2>/dev/null
    for _ in $(seq 50); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; --i)); do  # slurmd, slurmctld, then munged
    kill "${pids[i]}" 2>/dev/null
    wait "${pids[i]}" 2>/dev/null
  done
  if [ "$status" -ne 0 ]; then
    for f in "$tmp"/slurmctld.log "$tmp"/slurmd.log "$tmp"/munge/munged.log "$tmp"/work/*.shards/logs/*; do
      [ -f "$f" ] && { echo "--- $f (last lines)"; tail -n 15 "$f"; }
    done
  fi
  rm -rf "$tmp"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Two free TCP ports on loopback: nothing answers there.
free_port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 40000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then echo "$p"; return; fi
  done
  echo "slurm_test: no free port found" >&2
  exit 1
}
ctld_port=$(free_port)
slurmd_port=$(free_port)
[ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))

# munge: a key of its own, its socket in the temporary directory.
mkdir -m 711 "$tmp/munge"
head -c 1024 /dev/urandom >"$tmp/munge/munge.key"
chmod 400 "$tmp/munge/munge.key"
munged --foreground --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" --seed-file="$tmp/munge/seed" \
  >"$tmp/munge/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$tmp/munge/socket" ] && break; sleep 0.1; done
[ -S "$tmp/munge/socket" ] || { echo "slurm_test: munged did not start"; exit 1; }

mkdir -p "$tmp/state" "$tmp/spool" "$tmp/work"
cpus=$(nproc)
cat >"$tmp/slurm.conf" <<EOF
ClusterName=uvswarmtest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=10 State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -c -i >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost >"$tmp/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 150); do [ "$(sinfo -h -o %t 2>/dev/null)" = idle ] && break; sleep 0.2; done
[ "$(sinfo -h -o %t 2>/dev/null)" = idle ] || { echo "slurm_test: the node did not come up"; sinfo; exit 1; }
echo "slurm_test: slurmctld on 127.0.0.1:$ctld_port, slurmd on :$slurmd_port, node idle"

# The sweep: 8 short runs of the cheap levels; the lidar half adds columns.
args=(sweep "$src/scenarios/open_4.yaml" --seeds 1..2 --grid "perception.obstacles.model=known,lidar"
  --grid "swarm.count=2,3" --set duration=4 --set perception.neighbors.model=ideal --set flight.model=kinematic)
cd "$tmp/work"
"$uvswarm" "${args[@]}" --quiet --out whole
UVSWARM="$uvswarm" timeout 120 "$src/tools/slurm/submit" --wait --cpus 1 4 merged "${args[@]}"

# The merged directory is what the unsharded sweep wrote: sweep.csv, equal but for the wall time.
[ "$(ls merged)" = sweep.csv ] || { echo "slurm_test: merged/ holds: $(ls merged)"; exit 1; }
for i in 0 1 2 3; do
  [ -f "merged.shards/shard-$i/shard.json" ] || { echo "slurm_test: shard $i's output is missing"; exit 1; }
done
blank_wall_time() {
  awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "wall_time_s" || $i == "realtime_factor") w[i] = 1
                              if (length(w) != 2) { print "no wall-time columns" > "/dev/stderr"; exit 1 } }
                    NR > 1 { for (i in w) $i = "-" } { print }' "$1"
}
blank_wall_time whole/sweep.csv >whole.txt
blank_wall_time merged/sweep.csv >merged.txt
[ "$(wc -l <whole.txt)" -eq 9 ] || { echo "slurm_test: the unsharded sweep.csv has $(wc -l <whole.txt) lines, not 9"; exit 1; }
if ! diff whole.txt merged.txt; then
  echo "slurm_test: FAILED: the merged sweep.csv differs from the unsharded one (above)"
  exit 1
fi

# Shards that fail (a misspelt key) cancel the merge: submit --wait fails and writes no result.
if UVSWARM="$uvswarm" timeout 90 "$src/tools/slurm/submit" --wait 2 bad sweep "$src/scenarios/open_4.yaml" \
  --seeds 1..2 --set swarm.cuont=3 2>submit_bad.err; then
  echo "slurm_test: FAILED: submit --wait succeeded with failing shards"
  exit 1
fi
[ ! -e bad ] || { echo "slurm_test: FAILED: bad/ was written"; exit 1; }
grep -q "unknown key 'swarm.cuont'" bad.shards/logs/shard-0.out ||
  { echo "slurm_test: FAILED: the shard's log lacks its error:"; cat bad.shards/logs/shard-0.out; exit 1; }
echo "slurm_test: passed: 4 shards through sbatch, merged sweep.csv equal to the unsharded one (wall time aside);"
echo "  failing shards cancel the merge"
