//! `bha-worker` as a library: the evaluation every worker runs, its wire form, and the pull loop
//! that serves a `bha-server`.
//!
//! * [`eval`] — the pure evaluation: [`EvalContext`], [`TaskGenome`] → [`TaskOutcome`] by
//!   [`evaluate`]. The server's embedded workers call it directly; remote workers call it on what
//!   they receive, so both give the same results bit for bit.
//! * [`wire`] — conversions to and from the `bha.v1` messages, with validation.
//! * [`client`] — [`run_worker`]: dial, pull, evaluate, return results, hand back leases on stop.
//! * [`signal`] — [`signal::shutdown_signal`], the graceful stop of both binaries.

pub mod client;
pub mod eval;
pub mod signal;
pub mod wire;

pub use client::{run_worker, WorkerConfig, WorkerError, WorkerSummary};
pub use eval::{
    evaluate, ControllerSpec, EvalContext, MorphologyOutcome, SimulationContext, TaskGenome,
    TaskOutcome, Timings,
};
pub use wire::{WireError, WireLimits};
