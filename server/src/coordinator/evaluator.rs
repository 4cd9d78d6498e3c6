//! The coordinator as a run's [`Evaluator`]: a run (in `bha-lab`) is synchronous and calls
//! [`Evaluator::evaluate`] from its own thread; this blocks that thread on the coordinator's
//! async evaluation, running on the runtime's threads, until the generation is done or the
//! process is told to stop.

use std::sync::Arc;

use bha_eval::{EvalContext, TaskGenome, TaskOutcome};
use bha_lab::{BatchProgress, Evaluator, EvaluatorError};
use tokio::runtime::Handle;
use tokio::sync::watch;

use super::Coordinator;

/// A [`Coordinator`] seen by a run. Must not be used from inside the runtime's own threads
/// (it blocks): call runs from a plain thread.
pub struct CoordinatorEvaluator {
    coordinator: Arc<Coordinator>,
    runtime: Handle,
    stop: watch::Receiver<bool>,
}

impl CoordinatorEvaluator {
    /// Evaluates on `coordinator`, whose tasks run on `runtime`; a generation in flight when
    /// `stop` turns true is abandoned ([`EvaluatorError::Interrupted`]).
    pub fn new(
        coordinator: Arc<Coordinator>,
        runtime: Handle,
        stop: watch::Receiver<bool>,
    ) -> Self {
        CoordinatorEvaluator {
            coordinator,
            runtime,
            stop,
        }
    }
}

impl Evaluator for CoordinatorEvaluator {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        let mut stop = self.stop.clone();
        if *stop.borrow() {
            return Err(EvaluatorError::Interrupted);
        }
        self.runtime.block_on(async {
            tokio::select! {
                outcomes = self.coordinator.evaluate_generation_with_progress(
                    Arc::clone(context),
                    genomes,
                    |p| progress(BatchProgress { finished: p.finished, total: p.total, workers: p.workers }),
                ) => outcomes.map_err(|e| EvaluatorError::Failed(e.to_string())),
                _ = stop.wait_for(|s| *s) => Err(EvaluatorError::Interrupted),
            }
        })
    }

    fn workers(&self) -> usize {
        let w = self.coordinator.workers();
        w.local + w.remote
    }
}
