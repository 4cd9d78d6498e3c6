#!/bin/sh
# Runs one evolution in $BHA_RUN_DIR, restart-safe: a fresh directory starts the run, a
# directory that already holds a run continues it from its last checkpoint (so a crashed,
# restarted or rescheduled server loses at most the generation in flight). Arguments are passed
# to `evolve` (algorithm, morphology, sizes, seed) on the first start only; the worker settings
# apply to every start:
#   BHA_LISTEN          address to accept workers on            [0.0.0.0:50051]
#   BHA_LOCAL_WORKERS   evaluation threads inside the server    [0]
#   BHA_TOKEN           the shared token (read by bha-server itself)
#   BHA_LEASE_TIMEOUT_MS  re-dispatch a task after this long without a heartbeat [server default]
#   BHA_TLS_CERT, BHA_TLS_KEY  serve TLS with this PEM certificate chain and key
# With BHA_KEEP_ALIVE=1 the container stays up after the run so results can be copied out.
# SIGTERM/SIGINT are passed on to bha-server, which stops cleanly (exit status 130) and can be
# resumed.
set -eu
: "${BHA_RUN_DIR:=/runs/run}"
: "${BHA_LISTEN:=0.0.0.0:50051}"
: "${BHA_LOCAL_WORKERS:=0}"

if [ -f "$BHA_RUN_DIR/config.toml" ]; then
  set -- --resume "$BHA_RUN_DIR"
else
  set -- --out "$BHA_RUN_DIR" "$@"
fi
set -- "$@" --listen "$BHA_LISTEN" --local-workers "$BHA_LOCAL_WORKERS"
if [ -n "${BHA_LEASE_TIMEOUT_MS:-}" ]; then
  set -- "$@" --lease-timeout-ms "$BHA_LEASE_TIMEOUT_MS"
fi
if [ -n "${BHA_TLS_CERT:-}" ] || [ -n "${BHA_TLS_KEY:-}" ]; then
  set -- "$@" --tls-cert "${BHA_TLS_CERT:?BHA_TLS_KEY is set, BHA_TLS_CERT too}" \
    --tls-key "${BHA_TLS_KEY:?BHA_TLS_CERT is set, BHA_TLS_KEY too}"
fi

echo "run-server: bha-server evolve $*" >&2
bha-server evolve "$@" &
child=$!
# As PID 1 of a container this shell gets the stop signal: hand it to the server.
trap 'kill -TERM "$child" 2>/dev/null || true' TERM INT
status=0
wait "$child" || status=$?
if kill -0 "$child" 2>/dev/null; then
  # The first wait was cut short by a signal: wait for the server's own exit.
  status=0
  wait "$child" || status=$?
fi
trap - TERM INT
if [ "$status" -ne 0 ]; then
  exit "$status"
fi
if [ "${BHA_KEEP_ALIVE:-0}" = 1 ]; then
  echo "run complete in $BHA_RUN_DIR; staying up (BHA_KEEP_ALIVE=1)" >&2
  sleep infinity &
  child=$!
  trap 'kill -TERM "$child" 2>/dev/null || true' TERM INT
  wait "$child" || true
fi
