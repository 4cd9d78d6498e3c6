//! The evaluation threads, shared by every session of a worker: they take jobs from one queue,
//! simulate those of one context together (one per SIMD lane of the batch engine) and hand back
//! each result tagged with the epoch of the session that sent the job. Jobs of an older epoch
//! are skipped, so a session that ended wastes no simulation on tasks it handed back.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc as std_mpsc, Arc, Mutex};

use bha_eval::{evaluate_grouped, EvalContext, TaskGenome};
use bha_proto::convert as wire;
use bha_proto::v1 as pb;
use tokio::sync::mpsc;

use crate::error::WorkerError;

/// One task for the evaluation threads.
#[derive(Debug)]
pub(crate) struct Job {
    /// The session that sent it.
    pub epoch: u64,
    /// The server's id of the task.
    pub task_id: u64,
    /// What to evaluate it in.
    pub context: Arc<EvalContext>,
    /// What to evaluate.
    pub genome: TaskGenome,
}

/// A finished job.
#[derive(Debug)]
pub(crate) struct Done {
    /// The session that sent the job.
    pub epoch: u64,
    /// Its result, ready for the wire.
    pub result: pb::TaskResult,
}

/// The evaluation threads.
pub(crate) struct Pool {
    jobs: std_mpsc::Sender<Job>,
    /// The epoch whose jobs are evaluated; older ones are skipped.
    epoch: Arc<AtomicU64>,
}

impl Pool {
    /// Starts `threads` threads taking up to `batch` jobs each; results go to `done`.
    pub fn start(
        threads: usize,
        batch: usize,
        done: mpsc::UnboundedSender<Done>,
    ) -> Result<Pool, WorkerError> {
        let (jobs, rx) = std_mpsc::channel::<Job>();
        let rx = Arc::new(Mutex::new(rx));
        let epoch = Arc::new(AtomicU64::new(0));
        for i in 0..threads {
            let rx = Arc::clone(&rx);
            let done = done.clone();
            let epoch = Arc::clone(&epoch);
            std::thread::Builder::new()
                .name(format!("bha-eval-{i}"))
                .spawn(move || evaluate_until_closed(&rx, batch, &epoch, &done))
                .map_err(WorkerError::ThreadSpawn)?;
        }
        Ok(Pool { jobs, epoch })
    }

    /// From now on, only jobs of `epoch` are evaluated.
    pub fn set_epoch(&self, epoch: u64) {
        self.epoch.store(epoch, Ordering::Release);
    }

    /// Queues a job.
    pub fn run(&self, job: Job) -> Result<(), WorkerError> {
        self.jobs
            .send(job)
            .map_err(|_| WorkerError::EvaluationStopped)
    }
}

/// One evaluation thread's life: until the job queue or the result channel closes.
fn evaluate_until_closed(
    rx: &Mutex<std_mpsc::Receiver<Job>>,
    batch: usize,
    epoch: &AtomicU64,
    done: &mpsc::UnboundedSender<Done>,
) {
    while let Some(taken) = take_jobs(rx, batch) {
        let current = epoch.load(Ordering::Acquire);
        let jobs: Vec<Job> = taken.into_iter().filter(|j| j.epoch == current).collect();
        let tasks: Vec<_> = jobs.iter().map(|j| (&j.context, &j.genome)).collect();
        for (job, outcome) in jobs.iter().zip(evaluate_grouped(&tasks)) {
            let result = match outcome {
                Ok(outcome) => wire::outcome_to_wire(job.task_id, &outcome),
                Err(panicked) => {
                    tracing::error!(task = job.task_id, "{panicked}");
                    pb::TaskResult {
                        task_id: job.task_id,
                        outcome: Some(pb::task_result::Outcome::Error(panicked.to_string())),
                        timings: None,
                    }
                }
            };
            let sent = done.send(Done {
                epoch: job.epoch,
                result,
            });
            if sent.is_err() {
                return;
            }
        }
    }
}

/// Waits for a job, then takes up to `batch − 1` more that are already queued (a partial batch
/// runs as it is). `None` when the channel is closed.
fn take_jobs(rx: &Mutex<std_mpsc::Receiver<Job>>, batch: usize) -> Option<Vec<Job>> {
    let guard = rx.lock().ok()?;
    let first = guard.recv().ok()?;
    let mut jobs = vec![first];
    while jobs.len() < batch {
        match guard.try_recv() {
            Ok(job) => jobs.push(job),
            Err(_) => break,
        }
    }
    Some(jobs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(epoch: u64, task_id: u64) -> Job {
        Job {
            epoch,
            task_id,
            context: Arc::new(EvalContext::Probe),
            genome: TaskGenome::Ga(vec![task_id as f64, 0.5]),
        }
    }

    #[test]
    fn a_batch_takes_what_is_queued_up_to_its_size() {
        let (tx, rx) = std_mpsc::channel();
        for id in 1..=5 {
            tx.send(job(1, id)).unwrap();
        }
        let rx = Mutex::new(rx);
        let ids = |jobs: Vec<Job>| jobs.iter().map(|j| j.task_id).collect::<Vec<_>>();
        assert_eq!(ids(take_jobs(&rx, 3).unwrap()), [1, 2, 3]);
        assert_eq!(ids(take_jobs(&rx, 3).unwrap()), [4, 5], "a partial batch");
        drop(tx);
        assert!(take_jobs(&rx, 3).is_none(), "closed");
    }

    #[test]
    fn jobs_of_the_current_epoch_are_evaluated_and_older_ones_skipped() {
        let (done_tx, mut done_rx) = mpsc::unbounded_channel();
        let pool = Pool::start(1, 4, done_tx).unwrap();
        pool.set_epoch(2);
        pool.run(job(1, 10)).unwrap();
        pool.run(job(2, 20)).unwrap();
        let done = done_rx.blocking_recv().expect("a result");
        assert_eq!((done.epoch, done.result.task_id), (2, 20));
        // The probe context's fitness is the mean of the genome's values: (20 + 0.5) / 2.
        match done.result.outcome {
            Some(pb::task_result::Outcome::Evaluated(e)) => {
                assert_eq!(e.fitness_voxels, Some(10.25));
            }
            other => panic!("expected an evaluation, got {other:?}"),
        }
        drop(pool);
        assert!(
            done_rx.blocking_recv().is_none(),
            "the stale job was skipped"
        );
    }
}
