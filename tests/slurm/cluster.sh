#!/usr/bin/env bash
# A one-node Slurm cluster for the tests, from Debian's slurm-wlm and munge, in folder $1:
# munged, slurmctld and slurmd started in the background, their PIDs in $1/pids, and the node
# waited for until it is idle. `cluster.sh stop DIR` stops every daemon it started.
# Needs root (the daemons run as root, munged as the munge user).
set -euo pipefail

if [ "${1:-}" = "stop" ]; then
    dir="$2"
    if [ -f "$dir/pids" ]; then
        while read -r pid; do kill "$pid" 2>/dev/null || true; done < "$dir/pids"
        sleep 1
        while read -r pid; do kill -9 "$pid" 2>/dev/null || true; done < "$dir/pids"
    fi
    exit 0
fi

dir="$1"
mkdir -p "$dir"/{state,spool,log,munge}
host="$(hostname -s)"
cpus="$(nproc)"
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))

# munge: its own key, socket and state under $dir, owned by the munge user.
chown munge:munge "$dir/munge"
chmod 700 "$dir/munge"
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chown munge:munge "$dir/munge/munge.key"
chmod 400 "$dir/munge/munge.key"
socket="$dir/munge/munge.socket"
setpriv --reuid=munge --regid=munge --clear-groups \
    /usr/sbin/munged -F --force --key-file="$dir/munge/munge.key" --socket="$socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
    --seed-file="$dir/munge/munge.seed" > "$dir/log/munged.out" 2>&1 &
echo $! > "$dir/pids"

cat > "$dir/slurm.conf" <<CONF
ClusterName=drivelanes-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"

for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || { echo "munged did not start:"; cat "$dir/log/munged.log" "$dir/log/munged.out" 2>/dev/null; exit 1; }

/usr/sbin/slurmctld -D -f "$SLURM_CONF" > "$dir/log/slurmctld.out" 2>&1 &
echo $! >> "$dir/pids"
/usr/sbin/slurmd -D -f "$SLURM_CONF" > "$dir/log/slurmd.out" 2>&1 &
echo $! >> "$dir/pids"

for _ in $(seq 120); do
    state="$(sinfo -h -n "$host" -o %T 2>/dev/null || true)"
    [ "$state" = "idle" ] && { echo "slurm node $host idle"; exit 0; }
    sleep 0.5
done
echo "the slurm node did not become idle (state: ${state:-none})"
tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" "$dir/log/slurmctld.out" "$dir/log/slurmd.out" 2>/dev/null
exit 1
