#!/usr/bin/env bash
# The compose topology as plain processes on loopback, for machines without Docker: one
# `bha-server evolve` that accepts remote workers only, and N `bha-worker` processes that dial
# it with a shared token.
#
#   deploy/local-cluster.sh --workers N [--threads T] [--bin-dir DIR] [--log-dir DIR] [--] [evolve args]
#
#   --workers N   worker processes (at least 1)
#   --threads T   simulations each worker runs at once [1]
#   --bin-dir DIR where bha-server and bha-worker are [target/release of this checkout]
#   --log-dir DIR where the workers' logs go [a new temporary directory]
# Everything else is passed to `bha-server evolve` (e.g. --generations 20 --seed 3 --out DIR);
# the script sets --listen 127.0.0.1:0 (a free port), --local-workers 0 and the token
# (BHA_TOKEN, or a random one). The server's progress goes to stderr, its report to stdout, and
# the script exits with the server's status. Ctrl-C stops the server cleanly (resume the run
# with `bha-server evolve --resume DIR`) and then the workers.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
workers=""
threads=1
bin_dir="$root/target/release"
log_dir=""
evolve=()
usage() {
  sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
while [[ $# -gt 0 ]]; do
  case "$1" in
    --workers) [[ $# -ge 2 ]] || usage; workers=$2; shift 2 ;;
    --threads) [[ $# -ge 2 ]] || usage; threads=$2; shift 2 ;;
    --bin-dir) [[ $# -ge 2 ]] || usage; bin_dir=$2; shift 2 ;;
    --log-dir) [[ $# -ge 2 ]] || usage; log_dir=$2; shift 2 ;;
    -h|--help) usage ;;
    --) shift; evolve+=("$@"); break ;;
    --listen|--listen=*|--local-workers|--local-workers=*|--token|--token=*)
      echo "$0: $1 is set by this script" >&2; exit 2 ;;
    *) evolve+=("$1"); shift ;;
  esac
done
[[ "$workers" =~ ^[1-9][0-9]*$ ]] || { echo "$0: --workers N (at least 1) is required" >&2; usage; }
[[ "$threads" =~ ^[1-9][0-9]*$ ]] || { echo "$0: --threads must be at least 1" >&2; exit 2; }
for b in bha-server bha-worker; do
  [[ -x "$bin_dir/$b" ]] || {
    echo "$0: $bin_dir/$b not found: cargo build --release -p bha-server -p bha-worker, or give --bin-dir" >&2
    exit 1
  }
done
if [[ -z "${BHA_TOKEN:-}" ]]; then
  BHA_TOKEN=$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')
fi
export BHA_TOKEN
if [[ -z "$log_dir" ]]; then
  log_dir=$(mktemp -d "${TMPDIR:-/tmp}/bha-local-cluster.XXXXXX")
fi
mkdir -p "$log_dir"
server_log="$log_dir/server.log"
: > "$server_log"

server_pid=""
worker_pids=()
cleanup() {
  for pid in "${worker_pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  if [[ -n "$server_pid" ]]; then kill -TERM "$server_pid" 2>/dev/null || true; fi
  wait 2>/dev/null || true
}
trap cleanup EXIT
# Ctrl-C/SIGTERM: the server checkpoints and stops; the EXIT trap then stops the workers.
trap 'kill -TERM "$server_pid" 2>/dev/null || true' INT TERM

"$bin_dir/bha-server" evolve "${evolve[@]}" \
  --listen 127.0.0.1:0 --local-workers 0 2> >(tee -a "$server_log" >&2) &
server_pid=$!

# The server prints `listening on ADDR` once it accepts workers (bounded wait).
addr=""
for _ in $(seq 1 600); do
  addr=$(sed -n 's/.*listening on \([0-9.]*:[0-9]*\).*/\1/p' "$server_log" | head -n 1)
  [[ -n "$addr" ]] && break
  kill -0 "$server_pid" 2>/dev/null || break
  sleep 0.1
done
if [[ -z "$addr" ]]; then
  echo "$0: the server did not start listening (see above)" >&2
  status=0
  wait "$server_pid" || status=$?
  server_pid=""
  exit $(( status == 0 ? 1 : status ))
fi
echo "local-cluster: server on $addr, $workers workers x $threads threads, logs in $log_dir" >&2

for i in $(seq 1 "$workers"); do
  "$bin_dir/bha-worker" --server "http://$addr" --threads "$threads" --name "local-worker-$i" \
    2> "$log_dir/worker-$i.log" &
  worker_pids+=("$!")
done

status=0
wait "$server_pid" || status=$?
# A signal cuts the first wait short: wait for the server's own exit.
if kill -0 "$server_pid" 2>/dev/null; then
  status=0
  wait "$server_pid" || status=$?
fi
server_pid=""
exit "$status"
