#!/usr/bin/env bash
# A one-node Slurm cluster on loopback, for tests (docs/cluster.md, "The test on a real cluster").
#
#   tools/slurm-local.sh start DIR   writes DIR/slurm.conf (state, spool, logs and pids in DIR,
#                                    unused ports), starts munged (unless one runs), slurmctld
#                                    and slurmd, waits until the node is idle; prints
#                                    "SLURM_CONF=DIR/slurm.conf" on its last line.
#   tools/slurm-local.sh stop DIR    stops the daemons this script started, by their pids.
#
# Needs Debian's slurm-wlm and munge (tools/debian-packages.txt) and root (SlurmUser=root), or a
# user that may run munged and the Slurm daemons. Exit status 3: Slurm is not installed.
set -euo pipefail

usage() {
  echo "usage: $0 start|stop DIR" >&2
  exit 2
}
[ $# -eq 2 ] || usage
action=$1
dir=$2

log() { echo "slurm-local: $*" >&2; }

# A TCP port nothing listens on, from the range above the usual ephemeral start.
free_port() {
  local port
  for port in $(seq "$1" 1 $(($1 + 400))); do
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
      if ! grep -q ":$(printf '%04X' "$port") " /proc/net/tcp /proc/net/tcp6 2>/dev/null; then
        echo "$port"
        return 0
      fi
    fi
  done
  log "no free port in $1..$(($1 + 400))"
  return 1
}

stop_pidfile() {
  local file=$1 pid
  [ -f "$file" ] || return 0
  pid=$(cat "$file")
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 1 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$file"
}

do_stop() {
  # Our own pid files (written by this script from $!), then munged only when we started it.
  stop_pidfile "$dir/slurmd.started.pid"
  stop_pidfile "$dir/slurmctld.started.pid"
  stop_pidfile "$dir/munged.started.pid"
  log "stopped the daemons started in $dir"
}

do_start() {
  for tool in slurmctld slurmd munged sinfo sbatch; do
    if ! command -v "$tool" >/dev/null && [ ! -x "/usr/sbin/$tool" ]; then
      log "$tool not found: install Debian's slurm-wlm and munge"
      exit 3
    fi
  done
  export PATH="$PATH:/usr/sbin"
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/run"

  # munge: one daemon per machine; start ours only if none answers.
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    [ -f /etc/munge/munge.key ] || mungekey -c >/dev/null
    mkdir -p /run/munge
    munged --force -F >"$dir/log/munged.log" 2>&1 &
    echo $! >"$dir/munged.started.pid"
    for _ in $(seq 1 50); do
      munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
      sleep 0.1
    done
    if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
      log "munged did not start (see $dir/log/munged.log)"
      do_stop
      exit 1
    fi
  fi

  local host cpus mem_mib ctld_port slurmd_port
  host=$(hostname -s)
  cpus=$(nproc)
  mem_mib=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
  ctld_port=$(free_port 16817)
  slurmd_port=$(free_port $((ctld_port + 1)))
  cat >"$dir/slurm.conf.tmp" <<EOF
# Written by tools/slurm-local.sh: a one-node cluster on this machine, for tests.
ClusterName=pdmlocal
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mib State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$dir/slurm.conf.tmp" "$dir/slurm.conf"
  export SLURM_CONF="$dir/slurm.conf"

  slurmctld -f "$SLURM_CONF" -D -i >"$dir/log/slurmctld.out" 2>&1 &
  echo $! >"$dir/slurmctld.started.pid"
  slurmd -f "$SLURM_CONF" -D -N "$host" >"$dir/log/slurmd.out" 2>&1 &
  echo $! >"$dir/slurmd.started.pid"

  local state=""
  for _ in $(seq 1 300); do
    state=$(sinfo -h -N -n "$host" -o '%T' 2>/dev/null | head -n1 || true)
    [ "$state" = "idle" ] && break
    for d in slurmctld slurmd; do
      if ! kill -0 "$(cat "$dir/$d.started.pid")" 2>/dev/null; then
        log "$d exited: $(tail -n 3 "$dir/log/$d.out" "$dir/log/$d.log" 2>/dev/null | tr '\n' ' ')"
        do_stop
        exit 1
      fi
    done
    sleep 0.2
  done
  if [ "$state" != "idle" ]; then
    log "node $host not idle after 60 s (state '$state'; logs in $dir/log)"
    do_stop
    exit 1
  fi
  log "node $host idle (slurmctld port $ctld_port, slurmd port $slurmd_port)"
  echo "SLURM_CONF=$SLURM_CONF"
}

case "$action" in
  start) do_start ;;
  stop) do_stop ;;
  *) usage ;;
esac
