//! What can go wrong in the gRPC service, as one enum with one mapping to `tonic::Status`.

use bha_proto::WireError;
use tonic::Status;

/// A refused stream or request, or a worker message that cannot be used.
#[derive(Debug, thiserror::Error)]
pub(crate) enum ServiceError {
    /// The server is stopping.
    #[error("the server is shutting down")]
    ShuttingDown,
    /// A new stream sent no hello within the limit.
    #[error("no hello in time")]
    HelloTimeout,
    /// A new stream started with something other than a hello.
    #[error("the first message of a stream must be a hello")]
    NoHello,
    /// The worker speaks another protocol revision.
    #[error("this server speaks protocol {server}, the worker {worker}")]
    Protocol {
        /// This server's revision.
        server: u32,
        /// The worker's.
        worker: u32,
    },
    /// The worker runs another simulation engine version: its results could differ in their bits.
    #[error(
        "this server runs engine version {server}, the worker {worker}: results of two engines \
         are not mixed in one run; run a worker built from the server's commit"
    )]
    Engine {
        /// This server's engine version.
        server: u32,
        /// The worker's.
        worker: u32,
    },
    /// The announced capacity is zero or above the limit.
    #[error("hello.capacity: {capacity} is not in 1..={max}")]
    Capacity {
        /// What the worker announced.
        capacity: usize,
        /// The server's limit.
        max: usize,
    },
    /// A context that the server does not hold (any more).
    #[error("no context {0}")]
    UnknownContext(String),
    /// A caller without the right token.
    #[error("refused: {0} (set --token or BHA_TOKEN to the server's token)")]
    Unauthenticated(&'static str),
    /// The worker's stream failed.
    #[error("stream error: {0}")]
    Stream(#[from] Status),
    /// A result that does not make sense.
    #[error("invalid result: {0}")]
    InvalidResult(#[from] WireError),
    /// A result with no outcome.
    #[error("invalid result: field outcome missing (no outcome)")]
    NoOutcome,
    /// A probe result with another fitness than the probe's.
    #[error("invalid result: probe fitness {got}, expected {expected}")]
    ProbeMismatch {
        /// The fitness sent.
        got: f64,
        /// The probe's fitness of the genome.
        expected: f64,
    },
    /// The worker could not evaluate the task (it says why, in the result's field `error`).
    #[error("result.error: could not evaluate: {0}")]
    CouldNotEvaluate(String),
    /// The response stream to the worker closed.
    #[error("the response stream closed")]
    StreamClosed,
}

impl From<ServiceError> for Status {
    fn from(e: ServiceError) -> Status {
        let message = e.to_string();
        match e {
            ServiceError::ShuttingDown | ServiceError::StreamClosed => Status::unavailable(message),
            ServiceError::HelloTimeout => Status::deadline_exceeded(message),
            ServiceError::NoHello
            | ServiceError::Capacity { .. }
            | ServiceError::InvalidResult(_)
            | ServiceError::NoOutcome
            | ServiceError::ProbeMismatch { .. } => Status::invalid_argument(message),
            ServiceError::Protocol { .. } | ServiceError::Engine { .. } => {
                Status::failed_precondition(message)
            }
            ServiceError::UnknownContext(_) => Status::not_found(message),
            ServiceError::Unauthenticated(_) => Status::unauthenticated(message),
            ServiceError::CouldNotEvaluate(_) => Status::aborted(message),
            ServiceError::Stream(status) => status,
        }
    }
}
