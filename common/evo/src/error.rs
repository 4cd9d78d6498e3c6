//! The errors of the evolution library.

/// What can go wrong in `bha-evo`. Messages name the field or value at fault.
#[derive(Debug, thiserror::Error)]
pub enum EvoError {
    /// `tell` got a different number of evaluations than the population has.
    #[error("expected {expected} evaluations (one per genome), got {got}")]
    EvaluationCount {
        /// Population size.
        expected: usize,
        /// Evaluations given.
        got: usize,
    },
    /// A configuration value is missing, unknown or out of range.
    #[error("config {field}: {problem}")]
    Config {
        /// The key, e.g. `[NEAT] pop_size`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}
