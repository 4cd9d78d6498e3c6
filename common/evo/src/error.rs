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
    /// A genome is structurally malformed (e.g. received over the wire).
    #[error("genome {genome}: {problem}")]
    InvalidGenome {
        /// The genome's key.
        genome: u64,
        /// What is wrong.
        problem: String,
    },
    /// A feed-forward network was asked for a genome whose output depends on a cycle.
    #[error("genome {genome}: nodes {nodes:?} lie on or behind a cycle, so a feed-forward network cannot evaluate them")]
    CyclicNetwork {
        /// The genome's key.
        genome: u64,
        /// The nodes that cannot be scheduled.
        nodes: Vec<i64>,
    },
    /// Every species went stagnant and `reset_on_extinction` is off.
    #[error("complete extinction in generation {generation}: every species was stagnant (set reset_on_extinction = True to restart)")]
    Extinction {
        /// The generation in which it happened.
        generation: u32,
    },
    /// A checkpoint could not be read or written.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
}
