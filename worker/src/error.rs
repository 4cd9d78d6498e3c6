//! Why a worker stopped for good.

impl WorkerError {
    /// A [`WorkerError::Config`] for `setting`.
    pub fn config(setting: &'static str, problem: impl Into<String>) -> Self {
        WorkerError::Config {
            setting,
            problem: problem.into(),
        }
    }
}

/// Why a worker stopped for good.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    /// A setting of [`crate::WorkerConfig`] is unusable. `setting` is the field's name; the
    /// binary maps it to its flag.
    #[error("{setting}: {problem}")]
    Config {
        /// The [`crate::WorkerConfig`] field.
        setting: &'static str,
        /// What is wrong with its value.
        problem: String,
    },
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
