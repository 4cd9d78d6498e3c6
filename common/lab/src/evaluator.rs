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

/// Evaluates in the calling thread, [`bha_eval::batch_lanes`] genomes at a time (see
/// [`InlineBatches`]); a panic becomes a failed evaluation of that genome. For tests, examples
/// and tiny runs; the server's coordinator is the parallel, distributed evaluator.
#[derive(Clone, Copy, Debug, Default)]
pub struct InlineEvaluator;

impl Evaluator for InlineEvaluator {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        InlineBatches {
            batch: bha_eval::batch_lanes(),
        }
        .evaluate(context, genomes, progress)
    }

    fn workers(&self) -> usize {
        1
    }
}

/// Evaluates in the calling thread, `batch` genomes at a time with
/// [`bha_eval::evaluate_batch_caught`]: each outcome is the genome's own, bit for bit, as if it
/// were evaluated alone (`batch` 1 evaluates one genome after the other).
#[derive(Clone, Copy, Debug)]
pub struct InlineBatches {
    /// Genomes simulated together.
    pub batch: usize,
}

impl Evaluator for InlineBatches {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        let total = genomes.len();
        let mut outcomes = Vec::with_capacity(total);
        for chunk in genomes.chunks(self.batch.max(1)) {
            let refs: Vec<&TaskGenome> = chunk.iter().collect();
            for outcome in bha_eval::evaluate_batch_caught(context, &refs) {
                outcomes.push(outcome.unwrap_or_else(|panicked| TaskOutcome::error(&panicked)));
            }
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
