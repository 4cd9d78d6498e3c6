//! Why a worker stopped for good.

/// Why a worker stopped for good.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    /// A setting is unusable.
    #[error("{0}")]
    Config(String),
    /// The server refused the token.
    #[error("the server refused this worker's token: {0}")]
    Unauthenticated(String),
    /// The server does not speak this worker's protocol, or refused it for good.
    #[error("the server refused this worker: {0}")]
    Refused(String),
    /// An evaluation thread could not be started.
    #[error("cannot start an evaluation thread: {0}")]
    ThreadSpawn(#[source] std::io::Error),
    /// The evaluation threads are gone: no task can be evaluated any more.
    #[error("the evaluation threads stopped")]
    EvaluationStopped,
}
