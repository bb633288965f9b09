#!/bin/sh
# tests/slurm-single-node.sh -- a throw-away single-node Slurm for tests:
#   sh tests/slurm-single-node.sh start DIR   munged, slurmctld and slurmd with every
#                                              file under DIR; prints nothing on success
#   . DIR/env                                  SLURM_CONF for sbatch, squeue, scontrol ...
#   sh tests/slurm-single-node.sh stop DIR    cancels what is left and stops the three
#                                              daemons by their pid files
# Needs root (slurmd runs the jobs) and the Debian packages slurm-wlm and
# munge (.ci/install-deps slurm). Nothing outside DIR is written: munged gets
# its own key and socket, slurm.conf points at that socket, and the ports are
# free ones chosen at start. Without cgroups or systemd: proctrack/linuxproc,
# task/none, no accounting. A start that fails says which daemon and shows
# its log, and exits 1.
set -u

# Seconds to wait for the node to come up / for a daemon to exit.
UP_TIMEOUT_S=60
STOP_TIMEOUT_S=20
# Ports are tried from here on (above the usual ephemeral-free range).
PORT_BASE=26817

die() { echo "slurm-single-node: $*" >&2; exit 1; }

[ $# = 2 ] || die "usage: $0 start|stop DIR"
cmd=$1
dir=$2

# Whether something listens on TCP port $1 (IPv4 or IPv6).
port_busy() {
  hex=$(printf '%04X' "$1")
  cat /proc/net/tcp /proc/net/tcp6 2>/dev/null | awk -v p=":$hex" '$2 ~ p"$" && $4 == "0A" { f = 1 } END { exit !f }'
}

free_port() {
  p=$1
  while port_busy "$p" || port_busy $((p + 1)); do p=$((p + 2)); done
  echo "$p"
}

show_log() {
  [ -f "$1" ] && { echo "--- $1 (last lines)" >&2; tail -n 20 "$1" >&2; }
}

pid_alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }

stop_pidfile() {
  [ -f "$1" ] || return 0
  pid=$(cat "$1" 2>/dev/null)
  pid_alive "$pid" || return 0
  kill "$pid" 2>/dev/null
  t=0
  while pid_alive "$pid" && [ $t -lt $((STOP_TIMEOUT_S * 10)) ]; do sleep 0.1; t=$((t + 1)); done
  if pid_alive "$pid"; then
    echo "slurm-single-node: $1: pid $pid did not stop on TERM; killing it" >&2
    kill -9 "$pid" 2>/dev/null
  fi
}

case "$cmd" in
start)
  [ "$(id -u)" = 0 ] || die "needs root: slurmd runs jobs as their user and munged's key must be private"
  for c in munged munge slurmctld slurmd sbatch sinfo; do
    command -v "$c" >/dev/null 2>&1 || die "$c not found: install slurm-wlm and munge (sh .ci/install-deps slurm)"
  done
  mkdir -p "$dir" || die "cannot create $dir"
  dir=$(cd "$dir" && pwd)
  chmod 700 "$dir"
  mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
  chmod 700 "$dir/munge"
  # munge: a private key and socket of our own
  key="$dir/munge/munge.key"
  if [ ! -f "$key" ]; then
    dd if=/dev/urandom of="$key" bs=1024 count=1 2>/dev/null || die "cannot write $key"
    chmod 400 "$key"
  fi
  sock="$dir/munge/munge.socket"
  munged --force --key-file="$key" --socket="$sock" --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" \
    || { show_log "$dir/log/munged.log"; die "munged did not start"; }
  munge -S "$sock" -n | unmunge -S "$sock" >/dev/null 2>&1 \
    || { show_log "$dir/log/munged.log"; die "munge -n | unmunge failed: munged is not working"; }

  host=$(hostname -s)
  cpus=$(nproc)
  port=$(free_port $PORT_BASE)
  conf="$dir/slurm.conf"
  cat >"$conf" <<EOF
# A single-node Slurm for tests, written by tests/slurm-single-node.sh.
ClusterName=vltest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobRequeue=1
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  printf 'SLURM_CONF=%s\nexport SLURM_CONF\n' "$conf" >"$dir/env"
  export SLURM_CONF="$conf"
  slurmctld || { show_log "$dir/log/slurmctld.log"; "$0" stop "$dir"; die "slurmctld did not start"; }
  slurmd || { show_log "$dir/log/slurmd.log"; "$0" stop "$dir"; die "slurmd did not start"; }
  t=0
  while [ $t -lt $((UP_TIMEOUT_S * 2)) ]; do
    state=$(sinfo -h -o '%T' 2>/dev/null | head -n 1)
    [ "$state" = idle ] && exit 0
    sleep 0.5
    t=$((t + 1))
  done
  show_log "$dir/log/slurmctld.log"
  show_log "$dir/log/slurmd.log"
  "$0" stop "$dir"
  die "the node did not come up idle within $UP_TIMEOUT_S s (sinfo says '${state:-nothing}')"
  ;;
stop)
  [ -d "$dir" ] || exit 0
  if [ -f "$dir/env" ]; then
    . "$dir/env"
    if [ -f "$dir/slurmctld.pid" ] && pid_alive "$(cat "$dir/slurmctld.pid")"; then
      # no job step may outlive slurmd
      scancel --quiet --full --signal=KILL --state=RUNNING --partition=test 2>/dev/null
      scancel --quiet --partition=test 2>/dev/null
      t=0
      while [ -n "$(squeue -h -o %i 2>/dev/null)" ] && [ $t -lt $((STOP_TIMEOUT_S * 10)) ]; do
        sleep 0.1
        t=$((t + 1))
      done
    fi
  fi
  stop_pidfile "$dir/slurmd.pid"
  stop_pidfile "$dir/slurmctld.pid"
  stop_pidfile "$dir/munge/munged.pid"
  ;;
*) die "usage: $0 start|stop DIR" ;;
esac
