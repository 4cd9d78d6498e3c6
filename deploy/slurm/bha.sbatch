#!/usr/bin/env bash
# One bha run as a Slurm batch job: the coordinator (`bha-server evolve` or `experiment`) on
# the first node of the allocation, one `bha-worker` per allocated node through `srun`.
#
#   sbatch --nodes=N [--exclusive | --cpus-per-task=C] [--time=…] deploy/slurm/bha.sbatch COMMAND ARGS…
#
# COMMAND is `evolve` or `experiment`; ARGS are its own arguments and must include `--out DIR`
# (or `evolve --resume DIR`), on a file system every node sees, e.g.
#   sbatch --nodes=4 --exclusive --time=2:00:00 deploy/slurm/bha.sbatch evolve --generations 200 --out runs/neat
#   sbatch --nodes=8 --exclusive deploy/slurm/bha.sbatch experiment experiments/paper.toml --out runs/paper
# The script sets --listen, --local-workers 0 and the token (so ARGS must not).
#
# * Workers: one `srun` step per node, with as many threads as the job has CPUs on that node
#   (`--exclusive` gives a worker the whole node). A worker step that ends while the run goes on
#   (scancel of the step, a crash) is started again and rejoins; its tasks are re-dispatched.
# * Token: the file BHA_TOKEN_FILE names, else DIR.slurm/token (made once, mode 0600). Both
#   binaries read it with --token-file from the environment, so it is on no command line that
#   `ps` or `squeue` shows.
# * TLS: BHA_TLS_CERT and BHA_TLS_KEY (PEM, readable on the first node) make the server serve
#   TLS; workers trust BHA_TLS_CA [BHA_TLS_CERT, right for a self-signed certificate] and check
#   the name BHA_TLS_DOMAIN [the address they dial].
# * Binaries: bha-server and bha-worker from BHA_BIN_DIR, else from PATH, on every node.
# * Address: the server listens on 0.0.0.0:BHA_PORT [0: a free port]; workers dial
#   BHA_SERVER_HOST [the first node's NodeAddr in Slurm].
# * Time limits and preemption: Slurm sends USR1 to this script before the time limit
#   (`--signal=B:USR1@180` below: 180-210 s before it). The server then stops at its last
#   checkpoint (the generation in flight is repeated later) and the script requeues the job;
#   the next part resumes the run (`evolve --resume DIR`; an experiment continues in DIR), until
#   it is complete. A run chopped into parts this way is bit-identical to an uninterrupted one.
#   SIGTERM (scancel, or Slurm preempting the job) stops at the last checkpoint too, without a
#   requeue: submit the same command again to continue. Where requeueing is not allowed, the
#   log says so and names that command.
# * Files: the job's log (`bha-<jobid>.log` in the submit directory, appended by every part)
#   says which part it is, where the run directory is, the server's progress, and why the part
#   stopped; DIR.slurm/ holds the token, server.log (this part's server output) and
#   worker-<node>.log (every part's workers).
#SBATCH --job-name=bha
#SBATCH --output=bha-%j.log
#SBATCH --open-mode=append
#SBATCH --requeue
#SBATCH --signal=B:USR1@180
set -uo pipefail

say() { echo "bha.sbatch: $*" >&2; }
die() { say "$*"; exit 2; }

[[ -n "${SLURM_JOB_ID:-}" ]] || die "run me with sbatch (no SLURM_JOB_ID)"
[[ $# -ge 1 ]] || die "usage: sbatch … bha.sbatch evolve|experiment ARGS… --out DIR"
command=$1
shift
case "$command" in
  evolve|experiment) ;;
  *) die "COMMAND must be evolve or experiment, not '$command'" ;;
esac
args=("$@")

# The run directory (`evolve --resume DIR` names it too), and no flag this script owns.
out=""
resume=""
for ((i = 0; i < ${#args[@]}; i++)); do
  case "$command:${args[i]}" in
    *:--out) out=${args[i + 1]:-} ;;
    *:--out=*) out=${args[i]#--out=} ;;
    evolve:--resume) out=${args[i + 1]:-}; resume=1 ;;
    evolve:--resume=*) out=${args[i]#--resume=}; resume=1 ;;
    *:--listen|*:--listen=*|*:--local-workers|*:--local-workers=*|*:--token|*:--token=*|*:--token-file|*:--token-file=*|*:--tls-cert|*:--tls-cert=*|*:--tls-key|*:--tls-key=*)
      die "${args[i]%%=*} is set by this script (see its header), not in ARGS" ;;
  esac
done
[[ -n "$out" ]] || die "ARGS need --out DIR (on a file system every node sees), or evolve --resume DIR"
[[ "$out" = /* ]] || out=$PWD/$out
out=${out%/}
jobdir=$out.slurm
{ mkdir -p "$jobdir" && chmod 700 "$jobdir"; } || die "cannot make $jobdir"

bin() {
  local path
  if [[ -n "${BHA_BIN_DIR:-}" ]]; then path=$BHA_BIN_DIR/$1; else path=$(command -v "$1"); fi
  [[ -n "$path" && -x "$path" ]] || die "$1 not found in ${BHA_BIN_DIR:-PATH}: set BHA_BIN_DIR"
  [[ "$path" = /* ]] || path=$PWD/$path
  echo "$path"
}
server_bin=$(bin bha-server) || exit 2
worker_bin=$(bin bha-worker) || exit 2

# The token: from a file only, never on a command line or in BHA_TOKEN.
unset BHA_TOKEN
if [[ -z "${BHA_TOKEN_FILE:-}" ]]; then
  BHA_TOKEN_FILE=$jobdir/token
  if [[ ! -s "$BHA_TOKEN_FILE" ]]; then
    (umask 077 && od -An -N32 -tx1 /dev/urandom | tr -d ' \n' > "$BHA_TOKEN_FILE.tmp" \
      && mv "$BHA_TOKEN_FILE.tmp" "$BHA_TOKEN_FILE") || die "cannot write $BHA_TOKEN_FILE"
  fi
fi
[[ -r "$BHA_TOKEN_FILE" ]] || die "BHA_TOKEN_FILE $BHA_TOKEN_FILE cannot be read"
export BHA_TOKEN_FILE

# TLS, when certificate files are given.
server_tls=()
worker_tls=()
scheme=http
if [[ -n "${BHA_TLS_CERT:-}" || -n "${BHA_TLS_KEY:-}" ]]; then
  [[ -n "${BHA_TLS_CERT:-}" && -n "${BHA_TLS_KEY:-}" ]] || die "BHA_TLS_CERT and BHA_TLS_KEY go together"
  scheme=https
  server_tls=(--tls-cert "$BHA_TLS_CERT" --tls-key "$BHA_TLS_KEY")
  worker_tls=(--tls-ca "${BHA_TLS_CA:-$BHA_TLS_CERT}")
  [[ -n "${BHA_TLS_DOMAIN:-}" ]] && worker_tls+=(--tls-domain "$BHA_TLS_DOMAIN")
fi

# The allocation: its nodes in order, and the CPUs the job has on each ("2(x3),1" → 2 2 2 1).
mapfile -t nodes < <(scontrol show hostnames "$SLURM_JOB_NODELIST")
cpus=()
IFS=, read -ra groups <<<"$SLURM_JOB_CPUS_PER_NODE"
for g in "${groups[@]}"; do
  if [[ "$g" =~ ^([0-9]+)\(x([0-9]+)\)$ ]]; then
    for ((k = 0; k < BASH_REMATCH[2]; k++)); do cpus+=("${BASH_REMATCH[1]}"); done
  else
    cpus+=("$g")
  fi
done
[[ ${#cpus[@]} -eq ${#nodes[@]} ]] || die "cannot read SLURM_JOB_CPUS_PER_NODE=$SLURM_JOB_CPUS_PER_NODE for ${nodes[*]}"
host=${BHA_SERVER_HOST:-$(scontrol show node "${nodes[0]}" -o | sed -n 's/.*NodeAddr=\([^ ]*\).*/\1/p')}
[[ -n "$host" ]] || host=${nodes[0]}

part=$(( ${SLURM_RESTART_COUNT:-0} + 1 ))
if [[ "$command" = evolve && ( -n "$resume" || -f "$out/config.toml" ) ]]; then
  # Later parts: resume. The flags that define the run stay (they must match the stored
  # run); those that only a new run takes go.
  resumed=()
  for ((i = 0; i < ${#args[@]}; i++)); do
    case "${args[i]}" in
      --out|--resume|--neat-config|--neat-share) i=$((i + 1)) ;;
      --out=*|--resume=*|--neat-config=*|--neat-share=*) ;;
      *) resumed+=("${args[i]}") ;;
    esac
  done
  args=("${resumed[@]}" --resume "$out")
  how="resuming it"
elif [[ -e "$out" ]]; then
  how="continuing it"
else
  how="a new run"
fi
say "job $SLURM_JOB_ID part $part: $command into $out ($how); nodes ${nodes[*]} with ${cpus[*]} CPUs"

stop_reason=""
server_pid=""
# shellcheck disable=SC2317  # called by the traps
on_signal() {
  stop_reason=$1
  say "got SIG$1: stopping the run at its last checkpoint"
  [[ -n "$server_pid" ]] && kill -TERM "$server_pid" 2>/dev/null
}
trap 'on_signal USR1' USR1
trap 'on_signal TERM' TERM
trap 'on_signal INT' INT

server_log=$jobdir/server.log
: > "$server_log"
# The server's messages go to the job's log and to server.log (read for its port below); the
# copying tee ignores the job's SIGTERM, so that it outlives the server's last words.
"$server_bin" "$command" "${args[@]}" --listen "0.0.0.0:${BHA_PORT:-0}" --local-workers 0 \
  "${server_tls[@]}" 2> >(trap '' TERM INT; exec tee -a "$server_log" >&2) &
server_pid=$!
[[ -n "$stop_reason" ]] && kill -TERM "$server_pid" 2>/dev/null

port=""
for _ in $(seq 1 1200); do
  port=$(sed -n 's/.*listening on [^ ]*:\([0-9][0-9]*\).*/\1/p' "$server_log" | head -n 1)
  [[ -n "$port" ]] && break
  kill -0 "$server_pid" 2>/dev/null || break
  sleep 0.1
done
url=$scheme://$host:$port

declare -A worker_pid=() restarts=()
start_worker() {
  local i=$1 node=${nodes[$1]} name=${nodes[$1]}
  (( ${restarts[$node]:-0} > 0 )) && name=$node-r${restarts[$node]}
  srun --nodes=1 --ntasks=1 --cpus-per-task="${cpus[i]}" --nodelist="$node" \
    --job-name=bha-worker --output="$jobdir/worker-$node.log" --open-mode=append \
    "$worker_bin" --server "$url" --threads "${cpus[i]}" --name "$name" "${worker_tls[@]}" &
  worker_pid[$node]=$!
}
if [[ -n "$port" ]]; then
  say "coordinator (pid $server_pid) on ${nodes[0]} at $url; a worker on each of ${nodes[*]}"
  for i in "${!nodes[@]}"; do start_worker "$i"; done
elif kill -0 "$server_pid" 2>/dev/null; then
  say "bha-server printed no 'listening on' line within 120 s; stopping it"
  kill -TERM "$server_pid" 2>/dev/null
fi

# Supervise: a worker step that ends while the run goes on is started again.
max_restarts=${BHA_WORKER_RESTARTS:-20}
while kill -0 "$server_pid" 2>/dev/null; do
  for i in "${!nodes[@]}"; do
    node=${nodes[i]}
    pid=${worker_pid[$node]:-}
    [[ -n "$pid" ]] || continue
    kill -0 "$pid" 2>/dev/null && continue
    wait "$pid"
    status=$?
    [[ -n "$stop_reason" ]] && continue
    kill -0 "$server_pid" 2>/dev/null || break
    restarts[$node]=$(( ${restarts[$node]:-0} + 1 ))
    if (( restarts[$node] > max_restarts )); then
      say "the worker step on $node ended (status $status) $max_restarts times; not starting it again"
      worker_pid[$node]=""
      continue
    fi
    say "the worker step on $node ended (status $status); starting it again (restart ${restarts[$node]})"
    start_worker "$i"
  done
  sleep 1 &
  wait $! 2>/dev/null
done
# The first wait may be cut short by a signal: wait again for the server's own exit.
wait "$server_pid"
status=$?
while kill -0 "$server_pid" 2>/dev/null; do
  wait "$server_pid"
  status=$?
done

# The workers: SIGTERM to the job's steps (not to srun, which would kill them at once), so
# they hand back their leases and exit; after 30 s, srun is killed.
scancel --signal=TERM "$SLURM_JOB_ID" 2>/dev/null
for _ in $(seq 1 300); do
  running=0
  for pid in "${worker_pid[@]}"; do [[ -n "$pid" ]] && kill -0 "$pid" 2>/dev/null && running=1; done
  (( running )) || break
  sleep 0.1
done
for pid in "${worker_pid[@]}"; do [[ -n "$pid" ]] && kill -KILL "$pid" 2>/dev/null; done
wait 2>/dev/null

last=$(grep -E 'generation [0-9]+/[0-9]+ |experiment: trials ' "$server_log" | tail -n 1 | sed 's/^.*\(generation [0-9]*\/[0-9]*\|experiment: trials [0-9]*\/[0-9]*\).*$/\1/')
far=${last:+ (last progress: $last)}
if [[ -z "$port" && $status -eq 0 ]]; then
  say "part $part: nothing to do: the run in $out is already complete"
  exit 0
elif [[ $status -eq 0 ]]; then
  say "part $part: the run is complete in $out$far"
  exit 0
elif [[ $status -eq 130 && "$stop_reason" = USR1 ]]; then
  say "part $part: stopped at its last checkpoint by SIGUSR1 (the time limit is near)$far; requeueing job $SLURM_JOB_ID so that part $((part + 1)) resumes it"
  if ! scontrol requeue "$SLURM_JOB_ID"; then
    say "the job cannot be requeued: continue with the same command: sbatch … bha.sbatch $command $*"
  fi
  exit 130
elif [[ $status -eq 130 ]]; then
  say "part $part: stopped at its last checkpoint by SIG${stop_reason:-TERM} (scancel, or preemption)$far; continue with the same command (a job that Slurm requeues continues by itself): sbatch … bha.sbatch $command $*"
  exit 130
else
  say "part $part: bha-server $command failed with status $status$far (its messages are above)"
  exit "$status"
fi
