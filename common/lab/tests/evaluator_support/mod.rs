//! The evaluators the lab's tests run with besides the inline one: one that stops a run after
//! some calls (as SIGINT does, or as a cluster that lost every worker), one that fails every
//! evaluation (as diverged simulations do), one that counts what it evaluates.

#![allow(dead_code)] // each test file uses some of them

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use bha_eval::{EvalContext, TaskGenome, TaskOutcome};
use bha_lab::{BatchProgress, Evaluator, EvaluatorError, InlineEvaluator};

/// Evaluates inline for its first `calls` calls (a call is one generation of a run, one batch
/// of a search), then fails every later call with `error`.
pub struct StopsAfter {
    calls: usize,
    made: AtomicUsize,
    error: fn() -> EvaluatorError,
}

impl StopsAfter {
    /// Interrupted (as by SIGINT/SIGTERM) after `calls` calls.
    pub fn interrupting(calls: usize) -> StopsAfter {
        StopsAfter {
            calls,
            made: AtomicUsize::new(0),
            error: || EvaluatorError::Interrupted,
        }
    }

    /// Broken (every worker gone) after `calls` calls.
    pub fn breaking(calls: usize) -> StopsAfter {
        StopsAfter {
            calls,
            made: AtomicUsize::new(0),
            error: || EvaluatorError::Failed("every worker is gone".into()),
        }
    }
}

impl Evaluator for StopsAfter {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        if self.made.fetch_add(1, Ordering::SeqCst) >= self.calls {
            return Err((self.error)());
        }
        InlineEvaluator::default().evaluate(context, genomes, progress)
    }

    fn workers(&self) -> usize {
        1
    }
}

/// Fails every evaluation, as workers do for a diverged simulation.
pub struct Failing;

impl Evaluator for Failing {
    fn evaluate(
        &self,
        _: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        _: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        Ok(genomes
            .iter()
            .map(|_| TaskOutcome::failed("the simulation diverged"))
            .collect())
    }

    fn workers(&self) -> usize {
        1
    }
}

/// Evaluates inline and counts the genomes.
#[derive(Default)]
pub struct Counting {
    genomes: AtomicUsize,
}

impl Counting {
    /// Genomes evaluated so far.
    pub fn genomes(&self) -> usize {
        self.genomes.load(Ordering::SeqCst)
    }
}

impl Evaluator for Counting {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        self.genomes.fetch_add(genomes.len(), Ordering::SeqCst);
        InlineEvaluator::default().evaluate(context, genomes, progress)
    }

    fn workers(&self) -> usize {
        1
    }
}
