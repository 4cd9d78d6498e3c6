//! Evaluation on local threads: the binding's stand-in for the server's embedded workers (which
//! the package must not depend on). Genomes are cut into chunks of [`World::batch_lanes`] and
//! each chunk is one [`bha_eval::evaluate_batch_caught`] — what a worker does with the tasks it
//! holds — taken by whichever thread is free. Outcomes are pure functions of their genome, so
//! the bits are the same for any thread count.
//!
//! Long calls run through [`interruptible`]: Python's main thread waits and watches for Ctrl-C,
//! so a long batch or run stops within one chunk.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use bha_eval::{EvalContext, TaskGenome, TaskOutcome};
use bha_lab::{BatchProgress, Evaluator, EvaluatorError};
use bha_sim::World;
use pyo3::prelude::*;

/// The threads to use for `threads` (None: every core).
pub fn thread_count(threads: Option<usize>) -> PyResult<usize> {
    match threads {
        Some(0) => Err(crate::errors::value_error(
            "threads 0: at least one thread is needed",
        )),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// Runs `work` on a scoped thread with the GIL released while the calling thread (Python's
/// main thread, the only one that sees signals) waits and checks for Ctrl-C; a Ctrl-C sets the
/// flag `work` is given, and `work` stops at its next check. Returns `work`'s result and whether
/// Ctrl-C was pressed.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&Arc<AtomicBool>) -> T + Send,
) -> (T, bool) {
    let stop = Arc::new(AtomicBool::new(false));
    let waiter = std::thread::current();
    let result = py.detach(|| {
        std::thread::scope(|scope| {
            let handle = scope.spawn(|| {
                let result = work(&stop);
                waiter.unpark();
                result
            });
            while !handle.is_finished() {
                std::thread::park_timeout(SIGNAL_POLL);
                if !handle.is_finished() && Python::attach(|py| py.check_signals().is_err()) {
                    stop.store(true, Ordering::Relaxed);
                }
            }
            handle.join()
        })
    });
    match result {
        Ok(value) => (value, stop.load(Ordering::Relaxed)),
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

/// How often the waiting thread checks for Ctrl-C.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(50);

/// Evaluates `genomes` in `context` on `threads` threads; `None` if `stop` was set before every
/// chunk was done. `progress(finished)` is called after each chunk.
pub fn evaluate_threaded(
    context: &EvalContext,
    genomes: &[TaskGenome],
    threads: usize,
    stop: &AtomicBool,
    progress: &(dyn Fn(usize) + Sync),
) -> Option<Vec<TaskOutcome>> {
    let chunks: Vec<&[TaskGenome]> = genomes.chunks(World::batch_lanes()).collect();
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Vec<TaskOutcome>>>> = Mutex::new(vec![None; chunks.len()]);
    let work = || loop {
        if stop.load(Ordering::Relaxed) {
            return;
        }
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some(chunk) = chunks.get(i) else { return };
        let refs: Vec<&TaskGenome> = chunk.iter().collect();
        let outcomes: Vec<TaskOutcome> = bha_eval::evaluate_batch_caught(context, &refs)
            .into_iter()
            .map(|r| r.unwrap_or_else(|panicked| TaskOutcome::error(&panicked)))
            .collect();
        let done = finished.fetch_add(chunk.len(), Ordering::Relaxed) + chunk.len();
        results.lock().expect("no thread panics holding it")[i] = Some(outcomes);
        progress(done);
    };
    std::thread::scope(|scope| {
        for _ in 1..threads.min(chunks.len().max(1)) {
            scope.spawn(work);
        }
        work();
    });
    let results = results.into_inner().expect("no thread panicked holding it");
    results
        .into_iter()
        .collect::<Option<Vec<Vec<TaskOutcome>>>>()
        .map(|chunks| chunks.into_iter().flatten().collect())
}

/// A [`bha_lab::Evaluator`] over [`evaluate_threaded`], for runs and studies started from
/// Python. Ctrl-C ends the generation in progress as [`EvaluatorError::Interrupted`]: the run
/// keeps its last checkpoint, as on the command line.
pub struct LocalEvaluator<'s> {
    threads: usize,
    /// Set on Ctrl-C ([`interruptible`]) or by the caller: the generation in progress stops,
    /// and every later one is refused.
    stop: &'s AtomicBool,
}

impl<'s> LocalEvaluator<'s> {
    /// An evaluator on `threads` threads that stops once `stop` is set.
    pub fn new(threads: usize, stop: &'s AtomicBool) -> Self {
        LocalEvaluator { threads, stop }
    }
}

impl Evaluator for LocalEvaluator<'_> {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        if self.stop.load(Ordering::Relaxed) {
            return Err(EvaluatorError::Interrupted);
        }
        let total = genomes.len();
        let report = |finished| {
            progress(BatchProgress {
                finished,
                total,
                workers: self.threads,
            })
        };
        evaluate_threaded(context, &genomes, self.threads, self.stop, &report)
            .ok_or(EvaluatorError::Interrupted)
    }

    fn workers(&self) -> usize {
        self.threads
    }
}
