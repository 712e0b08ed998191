#!/usr/bin/env bash
# Starts a single-node Slurm on this machine for the cluster tests (tests/cli_slurm_sweep.sh):
# munged, slurmctld and slurmd on localhost, everything under one state folder, so nothing in
# /etc/slurm is touched. Needs root and Debian's slurm-wlm and munge (installed by setup.sh).
#   tests/slurm/start_slurm.sh STATE_DIR    -> prints the SLURM_CONF to export; rc 0 when the
#                                              node is up, 1 with the reason when it cannot start
#   tests/slurm/stop_slurm.sh STATE_DIR     -> stops what this started
set -u
state=${1:?usage: start_slurm.sh STATE_DIR}
mkdir -p "$state"/{ctld,spool,log}
state=$(cd "$state" && pwd)
why() { echo "start_slurm: $*" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || why "needs root (slurmd launches the jobs)"
for c in munged slurmctld slurmd sbatch scontrol; do command -v "$c" > /dev/null || why "$c not installed (apt-get install slurm-wlm munge)"; done

# munge: the credential service every Slurm message is signed with.
if ! munge -n > /dev/null 2>&1; then
  [[ -s /etc/munge/munge.key ]] || { mungekey --create > /dev/null 2>&1 || why "cannot create /etc/munge/munge.key"; }
  chown munge:munge /etc/munge/munge.key 2>/dev/null; chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge /var/log/munge /var/lib/munge && chown munge:munge /run/munge /var/log/munge /var/lib/munge
  runuser -u munge -- munged --force > "$state/log/munged.out" 2>&1 || why "munged did not start: $(cat "$state/log/munged.out")"
  for _ in $(seq 50); do munge -n > /dev/null 2>&1 && break; sleep 0.1; done
  munge -n > /dev/null 2>&1 || why "munged is not answering"
fi

node=$(hostname -s)
port=${SLURM_TEST_PORT:-$((20000 + $$ % 20000))}  # its own ports: another test Slurm may be running
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
cat > "$state/slurm.conf" <<CONF
ClusterName=silotest
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobRequeue=1
KillWait=20
MinJobAge=600
ReturnToService=2
MaxArraySize=100001
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
export SLURM_CONF=$state/slurm.conf
slurmctld -f "$SLURM_CONF" -i > "$state/log/slurmctld.out" 2>&1 || why "slurmctld did not start: $(tail -5 "$state/log/slurmctld.out" "$state/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" > "$state/log/slurmd.out" 2>&1 || why "slurmd did not start: $(tail -5 "$state/log/slurmd.out" "$state/log/slurmd.log" 2>/dev/null)"
for _ in $(seq 100); do
  st=$(sinfo -h -n "$node" -o %T 2>/dev/null)
  [[ $st == idle* || $st == mixed* ]] && { echo "$SLURM_CONF"; exit 0; }
  sleep 0.2
done
why "node $node did not come up (state '${st:-none}'): $(tail -5 "$state/log/slurmctld.log" "$state/log/slurmd.log" 2>/dev/null)"
