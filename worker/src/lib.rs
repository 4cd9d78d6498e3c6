//! `bha-worker` as a library: the pull loop that serves a `bha-server` ([`run_worker`]): dial,
//! pull tasks, evaluate them with `bha_eval` (the same code as the server's embedded workers),
//! return results, hand back leases on stop. The evaluation itself is `bha-eval`; the wire
//! conversions are `bha_proto::convert`.

pub mod client;

pub use client::{run_worker, WorkerConfig, WorkerError, WorkerSummary};
