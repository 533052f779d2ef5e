#!/usr/bin/env bash
# A throwaway single-node Slurm on this host, for tests: slurmctld + slurmd on localhost with
# CPUs = nproc, authenticated by a munged of its own with a key generated in STATE_DIR. Every
# config, key, socket, spool, log and pid file lives under STATE_DIR; nothing in /etc is used.
#   scripts/slurm_local.sh start  STATE_DIR   start the daemons, wait until the node is idle
#   scripts/slurm_local.sh status STATE_DIR   sinfo/squeue of that cluster (exit 1 when down)
#   scripts/slurm_local.sh stop   STATE_DIR   cancel its jobs, stop exactly the daemons it started
# Clients reach it through  export SLURM_CONF=STATE_DIR/slurm.conf  (printed by start).
# Needs root (SlurmUser/SlurmdUser root) and Debian's slurmctld slurmd slurm-client munge
# (GUIDEDRL_SLURM=1 scripts/setup.sh --deps). Ports: SLURM_LOCAL_PORT (default: the first free
# pair from 6817) for slurmctld and the next one for slurmd. SLURM_LOCAL_AUTH=none skips munge
# (auth/none, test-only plugin of Slurm 22.05).
set -euo pipefail
export PATH="$PATH:/usr/sbin:/sbin"

usage() { echo "usage: $0 start|stop|status STATE_DIR" >&2; exit 2; }
(($# == 2)) || usage
action=$1
[[ "$action" == start ]] && mkdir -p "$2"
if [[ ! -d "$2" ]]; then
  [[ "$action" == stop ]] && exit 0
  echo "slurm_local: no state directory $2" >&2
  exit 1
fi
state=$(cd "$2" && pwd)
export SLURM_CONF="$state/slurm.conf"
daemons=(slurmctld slurmd munged)

pid_of() {  # pid of a daemon started from this STATE_DIR, if it is still that daemon
  local name=$1 pid
  pid=$(cat "$state/run/$name.pid" 2>/dev/null) || return 1
  [[ "$pid" =~ ^[0-9]+$ ]] && [[ "$(cat "/proc/$pid/comm" 2>/dev/null)" == "$name"* ]] || return 1
  echo "$pid"
}

port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

stop_daemon() {
  local name=$1 pid i
  pid=$(pid_of "$name") || { rm -f "$state/run/$name.pid"; return 0; }
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do
    [[ -d /proc/$pid ]] || break
    sleep 0.1
  done
  if [[ -d /proc/$pid ]]; then kill -KILL "$pid" 2>/dev/null || true; fi
  rm -f "$state/run/$name.pid"
}

stop() {
  if pid_of slurmctld >/dev/null; then
    # Jobs first, so that no slurmstepd of ours outlives the daemons.
    scancel --quiet --full --user="$(id -un)" 2>/dev/null || true
    local i
    for ((i = 0; i < 50; i++)); do
      [[ -z "$(squeue -h -o %i 2>/dev/null)" ]] && break
      sleep 0.2
    done
  fi
  local name
  for name in "${daemons[@]}"; do stop_daemon "$name"; done
}

status() {
  if ! pid_of slurmctld >/dev/null || ! pid_of slurmd >/dev/null; then
    echo "slurm_local: not running in $state"
    return 1
  fi
  sinfo && squeue
}

start() {
  local name
  for name in slurmctld slurmd sbatch squeue sinfo scancel; do
    command -v "$name" >/dev/null || { echo "slurm_local: $name not found (apt-get install slurmctld slurmd slurm-client munge)" >&2; exit 1; }
  done
  [[ $(id -u) -eq 0 ]] || { echo "slurm_local: must run as root" >&2; exit 1; }
  for name in "${daemons[@]}"; do
    if pid_of "$name" >/dev/null; then echo "slurm_local: already running in $state" >&2; exit 1; fi
  done
  mkdir -p "$state"/{run,log,ctld,spool,munge}
  chmod 700 "$state" "$state/munge"

  local auth=${SLURM_LOCAL_AUTH:-munge}
  if [[ "$auth" == munge ]]; then
    command -v munged >/dev/null || { echo "slurm_local: munged not found (apt-get install munge)" >&2; exit 1; }
    [[ -f "$state/munge/munge.key" ]] ||
      { dd if=/dev/urandom of="$state/munge/munge.key" bs=1024 count=1 status=none && chmod 400 "$state/munge/munge.key"; }
    munged --force --key-file="$state/munge/munge.key" --socket="$state/munge/munge.socket" \
      --pid-file="$state/run/munged.pid" --log-file="$state/log/munged.log" \
      --seed-file="$state/munge/munged.seed" ||
      { echo "slurm_local: munged failed:" >&2; tail -n 5 "$state/log/munged.log" >&2; exit 1; }
  fi

  local port=${SLURM_LOCAL_PORT:-}
  if [[ -z "$port" ]]; then
    for ((port = 6817; port < 6917; port += 2)); do
      port_free "$port" && port_free $((port + 1)) && break
    done
  fi
  local host cpus
  host=$(hostname -s)
  cpus=$(nproc)
  local auth_lines="AuthType=auth/none
CredType=cred/none"
  [[ "$auth" == munge ]] && auth_lines="AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$state/munge/munge.socket"
  cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm_local.sh: a single-node cluster, all state in $state.
ClusterName=guidedrl-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$(id -un)
SlurmdUser=root
$auth_lines
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool/%n
SlurmctldPidFile=$state/run/slurmctld.pid
SlurmdPidFile=$state/run/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

  slurmctld -c || { echo "slurm_local: slurmctld failed:" >&2; tail -n 20 "$state/log/slurmctld.log" >&2; stop; exit 1; }
  slurmd || { echo "slurm_local: slurmd failed:" >&2; tail -n 20 "$state/log/slurmd.log" >&2; stop; exit 1; }

  local i node_state=""
  for ((i = 0; i < 150; i++)); do
    node_state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
    [[ "$node_state" == idle* ]] && break
    sleep 0.2
  done
  if [[ "$node_state" != idle* ]]; then
    echo "slurm_local: node $host not idle after 30 s (state '${node_state}')" >&2
    tail -n 20 "$state/log/slurmctld.log" "$state/log/slurmd.log" >&2 || true
    stop
    exit 1
  fi
  echo "slurm_local: up ($auth auth, node $host, $cpus CPUs, port $port); export SLURM_CONF=$SLURM_CONF"
}

case "$action" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) usage ;;
esac
