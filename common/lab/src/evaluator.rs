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

/// Evaluates in the calling thread, `batch` genomes at a time with
/// [`bha_eval::evaluate_batch_caught`] (the batch engine: one phase field per SIMD lane); a panic
/// becomes a failed evaluation. The outcomes are the same bits whatever the batch size. For
/// tests, examples and tiny runs; the server's coordinator is the parallel, distributed
/// evaluator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InlineEvaluator {
    batch: usize,
}

impl InlineEvaluator {
    /// Batches of `batch` genomes (1: one after the other, the batch engine unused).
    ///
    /// # Panics
    /// When `batch` is 0.
    pub fn new(batch: usize) -> Self {
        assert!(batch > 0, "a batch holds at least one genome");
        InlineEvaluator { batch }
    }

    /// One genome after the other.
    pub fn one_at_a_time() -> Self {
        InlineEvaluator::new(1)
    }
}

impl Default for InlineEvaluator {
    /// Batches of [`bha_sim::World::batch_lanes`]: as many as this CPU simulates at once.
    fn default() -> Self {
        InlineEvaluator::new(bha_sim::World::batch_lanes())
    }
}

impl Evaluator for InlineEvaluator {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        let total = genomes.len();
        let mut outcomes = Vec::with_capacity(total);
        for batch in genomes.chunks(self.batch) {
            let batch: Vec<&TaskGenome> = batch.iter().collect();
            outcomes.extend(
                bha_eval::evaluate_batch_caught(context, &batch)
                    .into_iter()
                    .map(|r| r.unwrap_or_else(|panicked| TaskOutcome::error(&panicked))),
            );
            progress(BatchProgress {
                finished: outcomes.len(),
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
