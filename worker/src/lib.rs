//! `bha-worker` as a library: the pull loop that serves a `bha-server` ([`run_worker`]): dial,
//! pull tasks, evaluate them with `bha_eval` (the same code as the server's embedded workers),
//! return results, hand back leases on stop. The evaluation itself is `bha-eval`; the wire
//! conversions are `bha_proto::convert`.
//!
//! * `config`: the settings ([`WorkerConfig`]);
//! * `session`: the worker as a state machine with no I/O (held tasks, epoch, counters, what
//!   to hand back, when to ask for a context, how long to wait before dialling again);
//! * [`client`]: the async loop that does the I/O and lets the state machine decide;
//! * `pool`: the evaluation threads; `contexts`: the context cache.

pub mod client;
mod config;
mod contexts;
mod error;
mod pool;
mod session;

pub use client::run_worker;
pub use config::WorkerConfig;
pub use error::WorkerError;
pub use session::WorkerSummary;
