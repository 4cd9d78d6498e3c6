#!/usr/bin/env bash
# A real three-node Slurm cluster on this one machine, for trying deploy/slurm/bha.sbatch and
# for the tests (tests/tests/slurm.rs): one munged, one slurmctld and three slurmd (nodes
# n1, n2, n3, all on 127.0.0.1 with a port each), from Debian's packages slurm-wlm and munge.
#
#   deploy/slurm/local-slurm.sh up DIR     # start (or keep) the cluster; prints `export SLURM_CONF=...`
#   deploy/slurm/local-slurm.sh down DIR   # cancel its jobs, stop its daemons (DIR and its logs stay)
#
#   eval "$(deploy/slurm/local-slurm.sh up /tmp/bha-slurm)"    # then sbatch, squeue, srun use it
#
# Everything lives under DIR: its own slurm.conf (DIR/etc), munge key and socket (DIR/munge),
# state and spool directories, pid files, and the daemons' logs (DIR/log: slurmctld.log,
# slurmd-n1.log..., jobcomp.log with one line per ended job or requeued run); the machine's
# own Slurm and munge configuration in /etc is neither used nor changed. Both commands are
# idempotent: `up` on a running cluster only checks it, and starts again whatever daemon is
# missing (the ports chosen the first time are kept); `down` of a stopped cluster does
# nothing. Needs root (slurmd starts jobs as their users).
#   BHA_SLURM_CPUS   CPUs each node offers [this machine's core count]
#   BHA_SLURM_PORT   first of the four ports (slurmctld, then n1..n3) [the first four free from 17000]
set -euo pipefail

usage() {
  awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2
  exit 2
}
[[ $# -eq 2 ]] || usage
command=$1
case "$command" in up|down) ;; *) usage ;; esac
say() { echo "local-slurm: $*" >&2; }
die() { say "$*"; exit 1; }

if [[ "$command" = up ]]; then
  mkdir -p "$2"
elif [[ ! -d "$2" ]]; then
  say "no cluster in $2"
  exit 0
fi
dir=$(cd "$2" && pwd)
conf=$dir/etc/slurm.conf
nodes=(n1 n2 n3)
export SLURM_CONF=$conf

# Is the daemon of this pid file running?
alive() { [[ -f "$1" ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

# Stops the daemons of these pid files together (TERM, then KILL after 20 s) and removes the
# files.
stop_pidfiles() {
  local file pids=()
  for file in "$@"; do
    [[ -f "$file" ]] || continue
    pids+=("$(cat "$file")")
    kill -TERM "${pids[-1]}" 2>/dev/null || true
  done
  for _ in $(seq 1 200); do
    local running=0 pid
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && running=1; done
    (( running )) || break
    sleep 0.1
  done
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  rm -f "$@"
}

# A port nothing listens on: connecting to it is refused.
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

write_config() {
  local base=${BHA_SLURM_PORT:-}
  if [[ -z "$base" ]]; then
    base=17000
    until port_free "$base" && port_free $((base + 1)) && port_free $((base + 2)) \
      && port_free $((base + 3)); do
      base=$((base + 4))
      (( base < 20000 )) || die "no four free ports in 17000-19999: set BHA_SLURM_PORT"
    done
  fi
  local cpus=${BHA_SLURM_CPUS:-$(nproc)}
  mkdir -p "$dir/etc"
  cat > "$conf.tmp" <<CONF
# Written by deploy/slurm/local-slurm.sh: a three-node test cluster on one machine.
ClusterName=bhalocal
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$base
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# A requeued job waits cred_expire + 1 s before it may start again (default 120 s).
AuthInfo=socket=$dir/munge/munge.socket.2,cred_expire=10
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd-%n.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd-%n.log
SlurmctldDebug=info
SlurmdDebug=info
# Several slurmd on one host: no cgroups, no CPU binding, the configured CPUs taken as given.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SlurmdParameters=config_overrides
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2,bf_interval=2
ReturnToService=2
JobRequeue=1
KillWait=10
MinJobAge=600
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.log
NodeName=n[1-3] NodeHostname=$(hostname -s) NodeAddr=127.0.0.1 Port=$((base + 1))-$((base + 3)) CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=n[1-3] Default=YES MaxTime=INFINITE State=UP
CONF
  mv "$conf.tmp" "$conf"
}

up() {
  for tool in munged mungekey slurmctld slurmd sinfo; do
    command -v "$tool" >/dev/null || die "$tool not found: apt-get install -y slurm-wlm munge"
  done
  [[ $(id -u) -eq 0 ]] || die "run as root: slurmd starts every job as its user"
  mkdir -p "$dir"/{munge,state,spool,run,log}
  chmod 755 "$dir/munge"   # the socket: every user's commands connect to it
  [[ -f "$conf" ]] || write_config
  if [[ ! -f "$dir/munge/munge.key" ]]; then
    mungekey --create --keyfile="$dir/munge/munge.key"
    chmod 600 "$dir/munge/munge.key"
  fi
  if ! alive "$dir/munge/munged.pid"; then
    munged --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket.2" \
      --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
      --seed-file="$dir/munge/munged.seed" \
      || die "munged did not start; see $dir/log/munged.log"
  fi
  if ! alive "$dir/run/slurmctld.pid"; then
    slurmctld -f "$conf" || die "slurmctld did not start; see $dir/log/slurmctld.log"
  fi
  for node in "${nodes[@]}"; do
    if ! alive "$dir/run/slurmd-$node.pid"; then
      slurmd -f "$conf" -N "$node" || die "slurmd -N $node did not start; see $dir/log/slurmd-$node.log"
    fi
  done
  # Ready when every node has registered and is idle (or already running jobs).
  local states=""
  for _ in $(seq 1 600); do
    states=$(sinfo -h -N -o '%N=%T' 2>/dev/null | sort -u | tr '\n' ' ' || true)
    if [[ $(grep -Eo '=(idle|mixed|allocated)' <<<"$states" | wc -l) -eq ${#nodes[@]} ]]; then
      say "cluster up in $dir: ${states% } (logs in $dir/log)"
      echo "export SLURM_CONF=$conf"
      return 0
    fi
    sleep 0.1
  done
  die "the nodes did not become idle within 60 s (${states:-no answer from slurmctld}); see $dir/log"
}

down() {
  if [[ ! -f "$conf" ]]; then
    say "no cluster in $dir"
    return 0
  fi
  if alive "$dir/run/slurmctld.pid"; then
    local jobs
    jobs=$(squeue -h -o '%A' 2>/dev/null || true)
    if [[ -n "$jobs" ]]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for _ in $(seq 1 300); do
        [[ -z "$(squeue -h -o '%A' 2>/dev/null || true)" ]] && break
        sleep 0.1
      done
    fi
  fi
  local daemons=("$dir/run/slurmctld.pid") running=""
  for node in "${nodes[@]}"; do daemons+=("$dir/run/slurmd-$node.pid"); done
  for file in "${daemons[@]}" "$dir/munge/munged.pid"; do alive "$file" && running=1; done
  stop_pidfiles "${daemons[@]}"
  stop_pidfiles "$dir/munge/munged.pid"
  if [[ -n "$running" ]]; then
    say "cluster in $dir stopped (logs kept in $dir/log)"
  else
    say "cluster in $dir is not running"
  fi
}

"$command"
