//! The seam between a run and whatever evaluates its genomes: the server's coordinator (embedded
//! and remote workers), or anything else — a test's fake, a plain loop over
//! [`bha_eval::evaluate`]. A run asks for one generation at a time and blocks until it is done.

use std::sync::Arc;

use bha_eval::{EvalContext, TaskGenome, TaskOutcome};

/// Progress of one generation's evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchProgress {
    /// Genomes with a result.
    pub finished: usize,
    /// Genomes in the generation.
    pub total: usize,
    /// Workers evaluating (embedded plus remote).
    pub workers: usize,
}

/// Why a generation has no outcomes.
#[derive(Debug, thiserror::Error)]
pub enum EvaluatorError {
    /// The process is stopping (SIGINT/SIGTERM): the run keeps its last checkpoint.
    #[error("interrupted")]
    Interrupted,
    /// The evaluator cannot go on (e.g. the coordinator shut down).
    #[error("{0}")]
    Failed(String),
}

/// Evaluates generations. Implementations must return one outcome per genome, in genome order,
/// and each outcome must be a pure function of its context and genome (workers hold no state
/// that changes results), so a run is reproducible whatever evaluates it.
pub trait Evaluator: Sync {
    /// Evaluates `genomes` in `context`, reporting progress along the way.
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError>;

    /// Workers currently evaluating, for progress lines.
    fn workers(&self) -> usize;
}

/// Evaluates in the calling thread, one genome after the other, with
/// [`bha_eval::evaluate_caught`]; a panic becomes a failed evaluation. For tests, examples and
/// tiny runs; the server's coordinator is the parallel, distributed evaluator.
#[derive(Clone, Copy, Debug, Default)]
pub struct InlineEvaluator;

impl Evaluator for InlineEvaluator {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        let total = genomes.len();
        let mut outcomes = Vec::with_capacity(total);
        for (i, genome) in genomes.iter().enumerate() {
            let outcome = bha_eval::evaluate_caught(context, genome)
                .unwrap_or_else(|panicked| TaskOutcome::error(&panicked));
            outcomes.push(outcome);
            progress(BatchProgress {
                finished: i + 1,
                total,
                workers: 1,
            });
        }
        Ok(outcomes)
    }

    fn workers(&self) -> usize {
        1
    }
}
