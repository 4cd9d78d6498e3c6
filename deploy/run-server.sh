#!/bin/sh
# Runs one evolution in $BHA_RUN_DIR, restart-safe: a fresh directory starts the run, a
# directory that already holds a run continues it from its last checkpoint (so a crashed or
# rescheduled server pod loses at most one generation). Arguments are passed to `evolve`
# (algorithm, morphology, sizes, seed) on the first start only; --listen, the token (BHA_TOKEN)
# and --local-workers apply to every start.
# With BHA_KEEP_ALIVE=1 the container stays up after the run so results can be copied out.
set -eu
: "${BHA_RUN_DIR:=/runs/run}"
: "${BHA_LISTEN:=0.0.0.0:50051}"
: "${BHA_LOCAL_WORKERS:=0}"
if [ -f "$BHA_RUN_DIR/config.toml" ]; then
  bha-server evolve --resume "$BHA_RUN_DIR" --listen "$BHA_LISTEN" \
    --local-workers "$BHA_LOCAL_WORKERS"
else
  bha-server evolve --out "$BHA_RUN_DIR" --listen "$BHA_LISTEN" \
    --local-workers "$BHA_LOCAL_WORKERS" "$@"
fi
if [ "${BHA_KEEP_ALIVE:-0}" = 1 ]; then
  echo "run complete in $BHA_RUN_DIR; staying up (BHA_KEEP_ALIVE=1)" >&2
  exec sleep infinity
fi
