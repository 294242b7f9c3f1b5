#!/usr/bin/env bash
# A private single-node Slurm cluster on this machine, for trying and testing
# scripts/suite-slurm.sh without a real cluster (Debian 12's slurm-wlm and
# munge; must run as root):
#
#   scripts/slurm-single-node.sh start DIR   # config, state and logs in DIR
#   export SLURM_CONF=DIR/slurm.conf         # then sbatch, squeue, sinfo use it
#   scripts/slurm-single-node.sh stop DIR    # stops what start started
#
# The cluster is one node (this host, all its CPUs) and one partition, on
# ports 16817/16818 so it does not meet a system Slurm. munged is started if
# no munge daemon answers, and then stopped again by `stop`.
set -euo pipefail

[ $# -eq 2 ] || { sed -n '2,13p' "$0" >&2; exit 2; }
action=$1
dir=$(realpath -m "$2")

stop() {
  for daemon in slurmd slurmctld munged; do
    if [ -f "$dir/$daemon.started-pid" ]; then
      kill "$(cat "$dir/$daemon.started-pid")" 2>/dev/null || true
      rm -f "$dir/$daemon.started-pid"
    fi
  done
}

case $action in
  stop) stop; exit 0 ;;
  start) ;;
  *) echo "slurm-single-node.sh: start or stop" >&2; exit 2 ;;
esac

[ "$(id -u)" -eq 0 ] || { echo "slurm-single-node.sh: must run as root" >&2; exit 1; }
for program in munged slurmctld slurmd sinfo; do
  command -v "$program" >/dev/null || [ -x "/usr/sbin/$program" ] ||
    { echo "slurm-single-node.sh: $program missing (apt-get install slurm-wlm munge)" >&2; exit 1; }
done
mkdir -p "$dir/state" "$dir/spool"
host=$(hostname)
cpus=$(nproc)
cat > "$dir/slurm.conf" <<CONF
ClusterName=rassl
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

# munge: the one that runs, else our own.
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  mkdir -p /run/munge
  chown munge:munge /run/munge
  su -s /bin/sh munge -c /usr/sbin/munged
  sleep 1
  pgrep -n -u munge munged > "$dir/munged.started-pid"
fi

# The controller and the node daemon, in the foreground of their own sessions.
export SLURM_CONF="$dir/slurm.conf"
setsid /usr/sbin/slurmctld -D -f "$SLURM_CONF" > "$dir/slurmctld.out" 2>&1 &
echo $! > "$dir/slurmctld.started-pid"
sleep 1
setsid /usr/sbin/slurmd -D -f "$SLURM_CONF" > "$dir/slurmd.out" 2>&1 &
echo $! > "$dir/slurmd.started-pid"

# Ready when the node is idle (at most 30 s).
for _ in $(seq 1 30); do
  if sinfo -h -o %T 2>/dev/null | grep -q idle; then
    echo "export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 1
done
echo "slurm-single-node.sh: the node did not come up; see $dir/slurmctld.log and $dir/slurmd.log" >&2
stop
exit 1
