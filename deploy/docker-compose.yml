# One evolution server and N stateless workers that dial it:
#   export BHA_TOKEN=$(openssl rand -hex 16)
#   docker compose -f deploy/docker-compose.yml up --build --scale worker=4
# Results land in the `runs` volume (docker compose cp server:/runs ./runs).
# Workers may be scaled up or down while the run goes on; a removed worker's unfinished tasks
# are re-dispatched when their leases expire.

services:
  server:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: bha:latest
    entrypoint: ["bha-run-server"]
    # Evolve arguments for the first start (the run dir's config is reused on restarts).
    command: ["--algorithm", "neat", "--generations", "200", "--population", "50", "--seed", "0"]
    environment:
      BHA_TOKEN: ${BHA_TOKEN:?set BHA_TOKEN to a shared secret}
      BHA_RUN_DIR: /runs/neat-seed0
      BHA_LISTEN: 0.0.0.0:50051
      # Remote workers only; set to e.g. 2 to also evaluate inside the server container.
      BHA_LOCAL_WORKERS: "0"
      BHA_KEEP_ALIVE: "1"
    volumes:
      - runs:/runs
    ports:
      - "50051:50051"
    restart: on-failure

  worker:
    image: bha:latest
    depends_on:
      - server
    entrypoint: ["bha-worker"]
    # The worker retries with backoff until the server is up; threads default to the cores
    # the container sees.
    command: ["--server", "http://server:50051"]
    environment:
      BHA_TOKEN: ${BHA_TOKEN:?set BHA_TOKEN to a shared secret}
    restart: on-failure

volumes:
  runs:
