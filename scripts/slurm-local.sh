#!/usr/bin/env bash
# slurm-local.sh start|stop|status|env : a one-node Slurm cluster on this machine, for trying
# `compare --emit-slurm` for real (tests/apps/slurm_real.sh; docs/cluster.md "A one-node Slurm").
#
#   start   writes slurm.conf for this host into a private directory, creates a munge key there if
#           it has none, starts munged, slurmctld and slurmd, and waits until sinfo shows the node
#           idle; prints the line `export SLURM_CONF=...` that points sbatch, sinfo and squeue at it
#   stop    cancels the cluster's jobs and stops the three daemons that start started
#   status  exit 0 and the node's state if the cluster answers, exit 1 otherwise
#   env     prints `export SLURM_CONF=...`
#
# The directory is GW_SLURM_DIR (default ${XDG_RUNTIME_DIR:-/tmp}/gw-slurm-$USER); the ports are
# GW_SLURM_PORT and GW_SLURM_PORT + 1 (default: the first free pair from 16817, so that a system
# Slurm on 6817/6818 is left alone). Nothing outside the directory is written: no cgroups, no
# accounting, no system munge key; the daemons run as the invoking user (root in a container).
# Needs Debian's slurm-wlm and munge (scripts/install-deps.sh --clients).
set -euo pipefail
user=$(id -un)
dir=${GW_SLURM_DIR:-${XDG_RUNTIME_DIR:-/tmp}/gw-slurm-$user}
conf=$dir/slurm.conf
wait_s=${GW_SLURM_WAIT:-60}
die() { echo "slurm-local.sh: $*" >&2; exit 1; }
usage() { echo "usage: slurm-local.sh start|stop|status|env" >&2; exit 2; }
[ $# -eq 1 ] || usage

# A daemon of ours: its pid file names a live process whose command line holds our directory (a
# pid file left behind by a crash whose number was reused names someone else's process).
ours() {  # ours PIDFILE -> prints the pid
  local pid
  [ -s "$1" ] || return 1
  pid=$(cat "$1")
  [[ $pid =~ ^[0-9]+$ ]] || return 1
  tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | grep -qF "$dir/" || return 1
  echo "$pid"
}
answers() { SLURM_CONF=$conf timeout 10 sinfo -h -N -o '%T' 2>/dev/null; }
logs() {  # the end of every daemon log, for an error message
  local f
  for f in "$dir"/log/*.log; do
    [ -f "$f" ] || continue
    echo "--- $f (last 15 lines)" >&2
    tail -n 15 "$f" >&2
  done
}
port_free() { ! ss -Hltn "sport = :$1" 2>/dev/null | grep -q .; }

stop() {
  local any=false pid name
  if [ -f "$conf" ] && ours "$dir/run/slurmctld.pid" >/dev/null; then
    # Jobs first: slurmd leaves running job steps behind when it stops.
    SLURM_CONF=$conf timeout 10 scancel --user="$user" 2>/dev/null || true
    for _ in $(seq 50); do
      [ -z "$(SLURM_CONF=$conf timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  for name in slurmd slurmctld munged; do
    pid=$(ours "$dir/run/$name.pid") || continue
    any=true
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "slurm-local.sh: $name (pid $pid) ignored SIGTERM for 10 s: SIGKILL" >&2
      kill -KILL "$pid" 2>/dev/null || true
    fi
    rm -f "$dir/run/$name.pid"
  done
  $any && echo "slurm-local.sh: stopped the cluster in $dir" || echo "slurm-local.sh: no cluster running in $dir"
}

start() {
  local b missing=()
  for b in munged mungekey slurmctld slurmd sinfo sbatch ss; do command -v "$b" >/dev/null || missing+=("$b"); done
  [ ${#missing[@]} -eq 0 ] || die "not installed: ${missing[*]} (Debian: apt-get install slurm-wlm munge, or scripts/install-deps.sh --clients)"
  if ours "$dir/run/slurmctld.pid" >/dev/null && answers | grep -q .; then
    echo "slurm-local.sh: already running in $dir"
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  stop >/dev/null  # whatever a failed start left behind
  # munged wants its socket directory (and every one above) searchable by all, its key private.
  mkdir -p "$dir"/{munge,key,state,spool,log,run}
  chmod 755 "$dir" "$dir/munge"
  chmod 700 "$dir/key"
  local socket=$dir/munge/munge.socket.2
  # sockaddr_un holds 108 bytes: a longer path fails later with a less helpful message.
  [ ${#socket} -lt 100 ] || die "the munge socket path $socket is too long for a Unix socket: set GW_SLURM_DIR to a shorter directory"
  [ -s "$dir/key/munge.key" ] || mungekey --create --keyfile="$dir/key/munge.key" || die "mungekey could not create $dir/key/munge.key"
  chmod 600 "$dir/key/munge.key"

  # The node as slurmd sees it (CPUs, sockets, cores, threads, RealMemory): the node is refused
  # (state INVAL) when slurm.conf claims more than the machine has.
  local node name host port
  node=$(slurmd -C 2>/dev/null | head -n 1)
  [[ $node == NodeName=* ]] || die "slurmd -C did not describe this node: '$node'"
  name=${node%% *}
  name=${name#NodeName=}
  host=$(hostname -s)
  port=${GW_SLURM_PORT:-}
  if [ -z "$port" ]; then
    port=16817
    while ! { port_free "$port" && port_free $((port + 1)); }; do
      port=$((port + 2))
      [ "$port" -lt 16917 ] || die "no free pair of TCP ports in 16817-16916 (set GW_SLURM_PORT)"
    done
  fi
  cat >"$conf" <<EOF
# One-node cluster written by scripts/slurm-local.sh: everything private to $dir.
ClusterName=gwlocal
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups (a container may not delegate them), no accounting database.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=60
$node State=UNKNOWN
PartitionName=local Nodes=$name Default=YES MaxTime=INFINITE State=UP
EOF

  munged --socket="$socket" --key-file="$dir/key/munge.key" --log-file="$dir/log/munged.log" \
    --pid-file="$dir/run/munged.pid" --seed-file="$dir/key/munged.seed" \
    || { logs; die "munged did not start"; }
  export SLURM_CONF=$conf
  slurmctld -f "$conf" || { logs; die "slurmctld did not start"; }
  slurmd -f "$conf" || { logs; die "slurmd did not start"; }
  local state="" t0=$SECONDS
  while [ $((SECONDS - t0)) -lt "$wait_s" ]; do
    state=$(answers || true)
    case $state in
      idle*) echo "slurm-local.sh: node $host idle (cluster in $dir, ports $port and $((port + 1)))"
             echo "export SLURM_CONF=$conf"
             return 0 ;;
    esac
    # A daemon writes its pid file after forking: give it a few seconds before asking.
    if [ $((SECONDS - t0)) -ge 3 ]; then
      ours "$dir/run/slurmctld.pid" >/dev/null || { logs; die "slurmctld exited (log: $dir/log/slurmctld.log)"; }
      ours "$dir/run/slurmd.pid" >/dev/null || { logs; die "slurmd exited (log: $dir/log/slurmd.log)"; }
    fi
    sleep 0.5
  done
  logs
  die "the node was not idle within $wait_s s (state: '${state:-no answer}'); the daemons keep running: slurm-local.sh stop"
}

case $1 in
  start) start ;;
  stop) stop ;;
  status)
    state=$(answers) || { echo "slurm-local.sh: no cluster answers in $dir"; exit 1; }
    echo "slurm-local.sh: cluster in $dir, node ${state:-unknown}" ;;
  env) echo "export SLURM_CONF=$conf" ;;
  *) usage ;;
esac
