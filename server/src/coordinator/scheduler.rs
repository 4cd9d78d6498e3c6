//! The scheduling core: a queue of tasks, leases with deadlines, re-dispatch, duplicate
//! suppression and a retry limit. It knows nothing of gRPC, threads or clocks: every operation
//! is synchronous and takes the current time as an argument, so the coordinator calls it under a
//! short lock and the tests drive it through any interleaving they like.
//!
//! Life of a task: [`Scheduler::submit`] queues it as part of a batch (one generation);
//! [`Scheduler::lease`] hands it to a worker with a deadline; the worker's result
//! ([`Scheduler::complete`]) finishes it, and the first result wins: later ones are dropped.
//! A lease that ends without a result — the worker disconnected ([`Scheduler::remove_worker`]),
//! missed its deadline ([`Scheduler::expire`]) or reported an error
//! ([`Scheduler::report_error`]) — puts the task back at the front of the queue, until
//! `max_attempts` leases have ended that way: then the task finishes as
//! [`TaskResult::Failed`] with the reason, never with an invented value. A lease handed back on
//! purpose ([`Scheduler::release`], a stopping worker) does not count as an attempt.

use std::collections::{BTreeSet, HashMap, VecDeque};
use std::time::{Duration, Instant};

pub use super::ids::{BatchId, TaskId, WorkerId};

/// The scheduler's settings.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SchedulerSettings {
    /// How long a lease lasts without renewal (a heartbeat from its worker).
    pub lease_timeout: Duration,
    /// How long one lease may be renewed at most: a worker that keeps sending heartbeats but
    /// never finishes a task loses it after this time.
    pub max_task_time: Duration,
    /// Leases of one task that may end without a result before the task fails (at least 1).
    pub max_attempts: u32,
}

impl SchedulerSettings {
    /// Checks every setting; the error names the setting and the problem.
    pub fn validate(&self) -> Result<(), String> {
        if self.max_attempts == 0 {
            return Err("scheduler.max_attempts: 0; a task needs at least 1 attempt".into());
        }
        if self.max_task_time < self.lease_timeout {
            return Err(format!(
                "scheduler.max_task_time: {:?} is shorter than scheduler.lease_timeout {:?}",
                self.max_task_time, self.lease_timeout
            ));
        }
        Ok(())
    }
}

impl Default for SchedulerSettings {
    /// 10 s leases, 10 min per task at most, 3 attempts.
    fn default() -> Self {
        SchedulerSettings {
            lease_timeout: Duration::from_secs(10),
            max_task_time: Duration::from_secs(600),
            max_attempts: 3,
        }
    }
}

/// The final result of a task.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskResult<R> {
    /// A worker delivered this result.
    Done(R),
    /// Every attempt ended without a result.
    Failed {
        /// What happened to the last attempt, and how many there were.
        reason: String,
    },
}

/// A task handed to a worker by [`Scheduler::lease`].
#[derive(Clone, Debug, PartialEq)]
pub struct Lease<P> {
    /// The task.
    pub task: TaskId,
    /// Its payload (what to evaluate).
    pub payload: P,
    /// 1 for the first lease of the task, 2 for the first re-dispatch, ...
    pub attempt: u32,
    /// When the lease expires unless renewed.
    pub deadline: Instant,
}

/// What [`Scheduler::complete`] did with a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Completion {
    /// The result is the task's result.
    Accepted,
    /// The task already has its result (a late or repeated delivery): dropped.
    Duplicate,
    /// The task was never leased to this worker: dropped.
    NotLeasedToWorker,
    /// No such task (never submitted, or its batch was cancelled): dropped.
    UnknownTask,
}

/// Why a lease ended without a result (for the failure reason and the logs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LostLease {
    /// The task.
    pub task: TaskId,
    /// The worker that held it.
    pub worker: WorkerId,
    /// Whether the task was queued again (`false`: it failed for good).
    pub requeued: bool,
}

#[derive(Clone, Debug)]
enum TaskState {
    Queued,
    Leased {
        worker: WorkerId,
        deadline: Instant,
        hard_deadline: Instant,
    },
}

#[derive(Clone, Debug)]
struct Task<P> {
    batch: BatchId,
    index: usize,
    payload: P,
    /// Leases started so far, minus those handed back on purpose.
    attempts: u32,
    state: TaskState,
    /// Every worker that ever held a lease on the task.
    tried_by: BTreeSet<WorkerId>,
}

#[derive(Clone, Debug)]
struct Batch<R> {
    results: Vec<Option<TaskResult<R>>>,
    remaining: usize,
    failed: usize,
}

#[derive(Clone, Debug, Default)]
struct Worker {
    leases: BTreeSet<TaskId>,
    /// Missed a deadline and has not shown a sign of life since: gets no new leases.
    suspect: bool,
}

/// The scheduler. `P` is a task's payload (cloned into each lease, so make it cheap: an `Arc`),
/// `R` its result.
#[derive(Debug)]
pub struct Scheduler<P, R> {
    settings: SchedulerSettings,
    next_task: TaskId,
    next_batch: BatchId,
    next_worker: WorkerId,
    /// Unfinished tasks.
    tasks: HashMap<TaskId, Task<P>>,
    /// Queued tasks, in dispatch order; every id here is in `tasks` with state `Queued`.
    queue: VecDeque<TaskId>,
    batches: HashMap<BatchId, Batch<R>>,
    workers: HashMap<WorkerId, Worker>,
    /// Batches whose progress changed since the last [`Scheduler::take_progressed`].
    progressed: BTreeSet<BatchId>,
}

/// Progress of one batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchProgress {
    /// Tasks with a result (done or failed).
    pub finished: usize,
    /// Tasks that failed for good.
    pub failed: usize,
    /// Tasks in the batch.
    pub total: usize,
}

impl<P: Clone, R> Scheduler<P, R> {
    /// An empty scheduler. The settings should pass [`SchedulerSettings::validate`] (the
    /// coordinator checks them); with `max_attempts` 0 a task fails on its first lost lease.
    pub fn new(settings: SchedulerSettings) -> Self {
        Scheduler {
            settings,
            next_task: TaskId::FIRST,
            next_batch: BatchId::FIRST,
            next_worker: WorkerId::FIRST,
            tasks: HashMap::new(),
            queue: VecDeque::new(),
            batches: HashMap::new(),
            workers: HashMap::new(),
            progressed: BTreeSet::new(),
        }
    }

    /// The settings in force.
    pub fn settings(&self) -> &SchedulerSettings {
        &self.settings
    }

    /// Registers a worker; it can lease tasks at once.
    pub fn add_worker(&mut self) -> WorkerId {
        let id = self.next_worker;
        self.next_worker = self.next_worker.next();
        self.workers.insert(id, Worker::default());
        id
    }

    /// Number of registered workers.
    pub fn worker_count(&self) -> usize {
        self.workers.len()
    }

    /// Queues one task per payload, in order, as a new batch. An empty batch is finished at once.
    pub fn submit(&mut self, payloads: Vec<P>) -> BatchId {
        let batch = self.next_batch;
        self.next_batch = self.next_batch.next();
        let total = payloads.len();
        for (index, payload) in payloads.into_iter().enumerate() {
            let id = self.next_task;
            self.next_task = self.next_task.next();
            self.tasks.insert(
                id,
                Task {
                    batch,
                    index,
                    payload,
                    attempts: 0,
                    state: TaskState::Queued,
                    tried_by: BTreeSet::new(),
                },
            );
            self.queue.push_back(id);
        }
        self.batches.insert(
            batch,
            Batch {
                results: (0..total).map(|_| None).collect(),
                remaining: total,
                failed: 0,
            },
        );
        self.progressed.insert(batch);
        batch
    }

    /// Number of tasks waiting for a worker.
    pub fn queued(&self) -> usize {
        self.queue.len()
    }

    /// The payload of an unfinished task.
    pub fn payload(&self, task: TaskId) -> Option<&P> {
        self.tasks.get(&task).map(|t| &t.payload)
    }

    /// Whether `task` is an id this scheduler handed out (finished, cancelled or live).
    pub fn was_submitted(&self, task: TaskId) -> bool {
        task >= TaskId::FIRST && task < self.next_task
    }

    /// Leases held by `worker`.
    pub fn outstanding(&self, worker: WorkerId) -> usize {
        self.workers.get(&worker).map_or(0, |w| w.leases.len())
    }

    /// Leases up to `max` queued tasks to `worker`, in queue order. A worker that is unknown or
    /// suspect (it missed a deadline and has not been heard from since) gets nothing.
    pub fn lease(&mut self, worker: WorkerId, max: usize, now: Instant) -> Vec<Lease<P>> {
        let Some(w) = self.workers.get_mut(&worker) else {
            return Vec::new();
        };
        if w.suspect {
            return Vec::new();
        }
        let mut out = Vec::with_capacity(max.min(self.queue.len()));
        while out.len() < max {
            let Some(id) = self.queue.pop_front() else {
                break;
            };
            let task = self
                .tasks
                .get_mut(&id)
                .expect("every queued id is a live task");
            task.attempts += 1;
            task.tried_by.insert(worker);
            let deadline = now + self.settings.lease_timeout;
            task.state = TaskState::Leased {
                worker,
                deadline,
                hard_deadline: now + self.settings.max_task_time,
            };
            w.leases.insert(id);
            out.push(Lease {
                task: id,
                payload: task.payload.clone(),
                attempt: task.attempts,
                deadline,
            });
        }
        out
    }

    /// A sign of life from `worker`: renews every lease it holds (up to each task's maximum
    /// time) and lifts a suspicion.
    pub fn heartbeat(&mut self, worker: WorkerId, now: Instant) {
        let Some(w) = self.workers.get_mut(&worker) else {
            return;
        };
        w.suspect = false;
        for id in &w.leases {
            if let Some(Task {
                state:
                    TaskState::Leased {
                        deadline,
                        hard_deadline,
                        ..
                    },
                ..
            }) = self.tasks.get_mut(id)
            {
                *deadline = (now + self.settings.lease_timeout).min(*hard_deadline);
            }
        }
    }

    /// A result for `task` from `worker`. The first result of a task wins, whether or not the
    /// worker's lease is still current (evaluation is deterministic, so a late result is as
    /// good as any); later ones are dropped.
    pub fn complete(&mut self, worker: WorkerId, task: TaskId, result: R) -> Completion {
        let Some(t) = self.tasks.get(&task) else {
            return if task < self.next_task {
                Completion::Duplicate
            } else {
                Completion::UnknownTask
            };
        };
        if !t.tried_by.contains(&worker) {
            return Completion::NotLeasedToWorker;
        }
        if let Some(w) = self.workers.get_mut(&worker) {
            w.suspect = false;
        }
        self.finish(task, TaskResult::Done(result));
        Completion::Accepted
    }

    /// `worker` could not evaluate `task` (it says why). Counts as an attempt; returns what
    /// happened, or `None` if the worker does not hold the lease.
    pub fn report_error(
        &mut self,
        worker: WorkerId,
        task: TaskId,
        reason: &str,
    ) -> Option<LostLease> {
        if !self.holds(worker, task) {
            return None;
        }
        Some(self.end_lease(task, &format!("worker {worker} reported: {reason}")))
    }

    /// The tasks `worker` holds leases of, in task id order.
    pub fn leases_of(&self, worker: WorkerId) -> Vec<TaskId> {
        self.workers
            .get(&worker)
            .map(|w| w.leases.iter().copied().collect())
            .unwrap_or_default()
    }

    /// `worker` hands these leases back unfinished (it is stopping). They are queued again at
    /// the front and do not count as attempts. Tasks it does not hold are ignored; returns how
    /// many were handed back.
    pub fn release(&mut self, worker: WorkerId, tasks: &[TaskId]) -> usize {
        let mut released = 0;
        for &id in tasks.iter().rev() {
            if !self.holds(worker, id) {
                continue;
            }
            self.detach(id);
            let t = self.tasks.get_mut(&id).expect("held tasks are live");
            t.attempts -= 1;
            t.state = TaskState::Queued;
            self.queue.push_front(id);
            released += 1;
        }
        released
    }

    /// `worker` is gone (disconnected, crashed, stopped): every lease it held ends without a
    /// result and counts as an attempt.
    pub fn remove_worker(&mut self, worker: WorkerId) -> Vec<LostLease> {
        let Some(w) = self.workers.get(&worker) else {
            return Vec::new();
        };
        let held: Vec<TaskId> = w.leases.iter().rev().copied().collect();
        let lost = held
            .into_iter()
            .map(|id| self.end_lease(id, &format!("worker {worker} disconnected")))
            .collect();
        self.workers.remove(&worker);
        lost
    }

    /// Ends every lease whose deadline is before or at `now`; their workers become suspect
    /// (no new leases until they show a sign of life).
    pub fn expire(&mut self, now: Instant) -> Vec<LostLease> {
        let mut expired: Vec<(TaskId, WorkerId)> = self
            .tasks
            .iter()
            .filter_map(|(&id, t)| match t.state {
                TaskState::Leased {
                    worker, deadline, ..
                } if deadline <= now => Some((id, worker)),
                _ => None,
            })
            .collect();
        // Newest first, so that pushing each to the queue's front keeps the oldest in front.
        expired.sort_unstable_by_key(|&(id, _)| std::cmp::Reverse(id));
        expired
            .into_iter()
            .map(|(id, worker)| {
                if let Some(w) = self.workers.get_mut(&worker) {
                    w.suspect = true;
                }
                self.end_lease(id, &format!("worker {worker} missed the lease deadline"))
            })
            .collect()
    }

    /// The earliest lease deadline, if any task is leased.
    pub fn next_deadline(&self) -> Option<Instant> {
        self.tasks
            .values()
            .filter_map(|t| match t.state {
                TaskState::Leased { deadline, .. } => Some(deadline),
                TaskState::Queued => None,
            })
            .min()
    }

    /// Drops a batch: its queued tasks leave the queue, its leased ones are forgotten (their
    /// results will be dropped as duplicates) and its results are discarded.
    pub fn cancel(&mut self, batch: BatchId) {
        if self.batches.remove(&batch).is_none() {
            return;
        }
        let ids: Vec<TaskId> = self
            .tasks
            .iter()
            .filter(|(_, t)| t.batch == batch)
            .map(|(&id, _)| id)
            .collect();
        for id in ids {
            self.detach(id);
            self.tasks.remove(&id);
        }
        self.queue.retain(|id| self.tasks.contains_key(id));
        self.progressed.remove(&batch);
    }

    /// Progress of a batch, or `None` if there is no such batch.
    pub fn progress(&self, batch: BatchId) -> Option<BatchProgress> {
        self.batches.get(&batch).map(|b| BatchProgress {
            finished: b.results.len() - b.remaining,
            failed: b.failed,
            total: b.results.len(),
        })
    }

    /// The batches whose progress changed since the last call (to wake whoever waits on them).
    pub fn take_progressed(&mut self) -> BTreeSet<BatchId> {
        std::mem::take(&mut self.progressed)
    }

    /// Removes a finished batch and returns its results in submission order; `None` if the
    /// batch is unknown or unfinished (then it stays).
    pub fn take_results(&mut self, batch: BatchId) -> Option<Vec<TaskResult<R>>> {
        if self.batches.get(&batch)?.remaining > 0 {
            return None;
        }
        let b = self.batches.remove(&batch)?;
        Some(
            b.results
                .into_iter()
                .map(|r| r.expect("a finished batch has every result"))
                .collect(),
        )
    }

    fn holds(&self, worker: WorkerId, task: TaskId) -> bool {
        matches!(
            self.tasks.get(&task),
            Some(Task { state: TaskState::Leased { worker: w, .. }, .. }) if *w == worker
        )
    }

    /// Removes the task's current lease from its worker's set (the state is left to the caller).
    fn detach(&mut self, task: TaskId) {
        if let Some(Task {
            state: TaskState::Leased { worker, .. },
            ..
        }) = self.tasks.get(&task)
        {
            if let Some(w) = self.workers.get_mut(worker) {
                w.leases.remove(&task);
            }
        }
    }

    /// Ends the current lease of a leased task without a result: re-queue at the front, or
    /// fail the task once its attempts are used up.
    fn end_lease(&mut self, task: TaskId, why: &str) -> LostLease {
        let worker = match self.tasks.get(&task).map(|t| &t.state) {
            Some(TaskState::Leased { worker, .. }) => *worker,
            _ => unreachable!("end_lease is only called on leased tasks"),
        };
        self.detach(task);
        let t = self.tasks.get_mut(&task).expect("leased tasks are live");
        if t.attempts >= self.settings.max_attempts {
            let reason = format!("no result after {} attempts (last: {why})", t.attempts);
            self.finish(task, TaskResult::Failed { reason });
            LostLease {
                task,
                worker,
                requeued: false,
            }
        } else {
            t.state = TaskState::Queued;
            self.queue.push_front(task);
            LostLease {
                task,
                worker,
                requeued: true,
            }
        }
    }

    /// Records the task's result and forgets the task.
    fn finish(&mut self, task: TaskId, result: TaskResult<R>) {
        self.detach(task);
        let t = self
            .tasks
            .remove(&task)
            .expect("finish is only called on live tasks");
        if matches!(t.state, TaskState::Queued) {
            self.queue.retain(|&id| id != task);
        }
        let b = self
            .batches
            .get_mut(&t.batch)
            .expect("a live task's batch exists");
        if matches!(result, TaskResult::Failed { .. }) {
            b.failed += 1;
        }
        b.results[t.index] = Some(result);
        b.remaining -= 1;
        self.progressed.insert(t.batch);
    }
}

#[cfg(test)]
mod tests;
