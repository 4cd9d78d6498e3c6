# One evolution server and N stateless workers that dial it (see deploy/README.md):
#   deploy/build-image.sh                       # or: docker build -f deploy/Dockerfile -t bha:latest .
#   cp deploy/bha.env.example deploy/bha.env    # and put a long random token in it
#   docker-compose -f deploy/docker-compose.yml up --scale worker=4     # (or `docker compose`)
# The default run is the README's main job (NEAT, the built-in morphology, 50 x 200, seed 0):
# it ends with the same summary.json as `bha-server evolve`, with any number of workers.
# Results land in the `runs` volume:
#   docker cp "$(docker-compose -f deploy/docker-compose.yml ps -q server)":/runs/neat-seed0 ./runs/
# Workers may be scaled up or down while the run goes on; a removed worker hands its unfinished
# tasks back, and a lost one's are re-dispatched when their leases expire.
#
# Settings (environment or an .env file beside this one), all optional:
#   BHA_IMAGE            image of both services                       [bha:latest]
#   BHA_ENV_FILE         file that sets BHA_TOKEN                      [bha.env]
#   BHA_GENERATIONS, BHA_POPULATION, BHA_SEED   the run's size and seed  [200, 50, 0]
#   BHA_RUN_DIR          run directory inside the volume               [/runs/neat-seed0]
#   BHA_LEASE_TIMEOUT_MS re-dispatch after this long without a heartbeat [10000]
#   BHA_BIND, BHA_PORT   where the host publishes the server's port    [0.0.0.0, 50051]
#   BHA_SERVER_CPUS, BHA_SERVER_MEMORY, BHA_WORKER_CPUS, BHA_WORKER_MEMORY   limits per container
#                        [1, 1g, 2, 512m; a CPU limit of 0 is no limit]
# A change of the run's settings needs a new BHA_RUN_DIR (or `down -v`): a run directory that
# holds a run is always resumed as it was started.

services:
  server:
    image: ${BHA_IMAGE:-bha:latest}
    # `up --build` builds the image with deploy/Dockerfile (needs a registry for its base
    # images); without one, build it with deploy/build-image.sh first.
    build: &build
      context: ..
      dockerfile: deploy/Dockerfile
    entrypoint: ["bha-run-server"]
    # Evolve arguments for the first start (the run directory's config is reused on restarts).
    command:
      - "--algorithm"
      - "neat"
      - "--morphology"
      - "builtin:bender"
      - "--generations"
      - "${BHA_GENERATIONS:-200}"
      - "--population"
      - "${BHA_POPULATION:-50}"
      - "--seed"
      - "${BHA_SEED:-0}"
    env_file:
      - ${BHA_ENV_FILE:-bha.env}
    environment:
      BHA_RUN_DIR: ${BHA_RUN_DIR:-/runs/neat-seed0}
      BHA_LISTEN: 0.0.0.0:50051
      # Remote workers only; set to e.g. 2 to also evaluate inside the server container.
      BHA_LOCAL_WORKERS: "0"
      BHA_LEASE_TIMEOUT_MS: ${BHA_LEASE_TIMEOUT_MS:-10000}
      BHA_KEEP_ALIVE: "1"
      RUST_LOG: info
    volumes:
      - runs:/runs
    ports:
      - "${BHA_BIND:-0.0.0.0}:${BHA_PORT:-50051}:50051"
    healthcheck:
      test: ["CMD", "bha-server", "health", "--addr", "127.0.0.1:50051", "--timeout-ms", "2000"]
      interval: 5s
      timeout: 3s
      retries: 3
      start_period: 10s
    # A crash or a killed server restarts and resumes from its checkpoint; a finished run
    # (exit 0) and `docker-compose stop` (SIGTERM, exit 130) are not restarted.
    restart: on-failure
    stop_grace_period: 20s
    cpus: ${BHA_SERVER_CPUS:-1}
    mem_limit: ${BHA_SERVER_MEMORY:-1g}

  worker:
    image: ${BHA_IMAGE:-bha:latest}
    build: *build
    entrypoint: ["bha-worker"]
    # Threads default to the cores the container may use (BHA_WORKER_CPUS, rounded down, at
    # least 1); the worker's `starting:` log line says how many it chose and the cgroup CPU
    # quota it runs under. After a server restart the workers re-dial with backoff until it is
    # back.
    command: ["--server", "http://server:50051"]
    env_file:
      - ${BHA_ENV_FILE:-bha.env}
    environment:
      RUST_LOG: info
    depends_on:
      server:
        condition: service_healthy
    restart: on-failure
    # SIGTERM: the worker hands its unfinished leases back before it exits.
    stop_grace_period: 10s
    cpus: ${BHA_WORKER_CPUS:-2}
    mem_limit: ${BHA_WORKER_MEMORY:-512m}

volumes:
  runs:
