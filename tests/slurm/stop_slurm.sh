#!/usr/bin/env bash
# Stops the Slurm daemons tests/slurm/start_slurm.sh STATE_DIR started (munged is left running:
# other users of the machine may rely on it).
state=${1:?usage: stop_slurm.sh STATE_DIR}
for d in slurmd slurmctld; do
  pidfile=$state/$d.pid
  [[ -s $pidfile ]] && kill "$(cat "$pidfile")" 2> /dev/null
done
for _ in $(seq 50); do
  alive=0
  for d in slurmd slurmctld; do [[ -s $state/$d.pid ]] && kill -0 "$(cat "$state/$d.pid")" 2> /dev/null && alive=1; done
  [[ $alive == 0 ]] && exit 0
  sleep 0.1
done
for d in slurmd slurmctld; do [[ -s $state/$d.pid ]] && kill -9 "$(cat "$state/$d.pid")" 2> /dev/null; done
exit 0
