# Multi-stage build of both bha binaries.
#   docker build -f deploy/Dockerfile -t bha \
#     --build-arg BHA_GIT_COMMIT=$(git rev-parse --short=8 HEAD) \
#     --build-arg BHA_GIT_DIRTY=$(git diff --quiet HEAD && echo false || echo true) .
# The context has no .git: the commit the binaries record (`--version`, every run directory)
# comes from these build arguments, "unknown" without them.
# Without internet (no base image can be pulled) use deploy/build-image.sh instead: the same
# image from binaries built on the host (see deploy/README.md).
# The image holds `bha-server` and `bha-worker`; the entrypoint is chosen per container
# (see docker-compose.yml and k8s/). The paper's morphologies are not in the image: mount them
# (e.g. -v "$PWD/../shared/morphologies:/data:ro") or use the built-in ones; the project's six of
# the set of nine are built in (builtin:bha_4 … builtin:bha_9) and in /usr/share/bha/morphologies.

FROM rust:1-bookworm AS build
WORKDIR /src
# Everything the build needs; target/ and runs/ are excluded by .dockerignore.
COPY Cargo.toml Cargo.lock ./
COPY proto proto
COPY common common
COPY server server
COPY worker worker
COPY tests tests
# The project's six morphologies of the set of nine: compiled into the binaries as builtin:bha_4
# … builtin:bha_9, and copied into the image as files too.
COPY data data
ARG BHA_GIT_COMMIT=""
ARG BHA_GIT_DIRTY=""
RUN cargo build --release --locked -p bha-server -p bha-worker \
 && cp target/release/bha-server target/release/bha-worker /usr/local/bin/

FROM debian:bookworm-slim
RUN groupadd --system --gid 10001 bha \
 && useradd --system --uid 10001 --gid 10001 --create-home --home-dir /home/bha bha \
 && mkdir -p /runs && chown bha /runs
COPY --from=build /usr/local/bin/bha-server /usr/local/bin/bha-worker /usr/local/bin/
COPY deploy/run-server.sh /usr/local/bin/bha-run-server
COPY data/morphologies /usr/share/bha/morphologies
USER 10001:10001
WORKDIR /runs
VOLUME ["/runs"]
# Workers and the server speak gRPC on this port.
EXPOSE 50051
ENTRYPOINT ["bha-worker"]
