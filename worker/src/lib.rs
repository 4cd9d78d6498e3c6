//! `bha-worker` as a library: the pull loop that serves a `bha-server`.
