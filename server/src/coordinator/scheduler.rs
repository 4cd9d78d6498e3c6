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
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn settings(max_attempts: u32) -> SchedulerSettings {
        SchedulerSettings {
            lease_timeout: Duration::from_secs(10),
            max_task_time: Duration::from_secs(100),
            max_attempts,
        }
    }

    /// The result a worker computes for a payload: a pure function of it.
    fn eval(p: u32) -> u64 {
        u64::from(p) * 7 + 1
    }

    #[test]
    fn tasks_are_leased_in_order_and_results_kept_in_order() {
        let t0 = Instant::now();
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
        let w = s.add_worker();
        let b = s.submit(vec![10, 20, 30]);
        let leases = s.lease(w, 2, t0);
        assert_eq!(
            leases.iter().map(|l| l.payload).collect::<Vec<_>>(),
            [10, 20]
        );
        assert_eq!(leases[0].attempt, 1);
        assert_eq!(leases[0].deadline, t0 + Duration::from_secs(10));
        // Complete out of order.
        assert_eq!(
            s.complete(w, leases[1].task, eval(20)),
            Completion::Accepted
        );
        let third = s.lease(w, 5, t0);
        assert_eq!(third.len(), 1);
        assert_eq!(s.complete(w, third[0].task, eval(30)), Completion::Accepted);
        assert!(s.take_results(b).is_none(), "unfinished batch");
        assert_eq!(
            s.complete(w, leases[0].task, eval(10)),
            Completion::Accepted
        );
        assert_eq!(
            s.take_results(b).unwrap(),
            vec![
                TaskResult::Done(eval(10)),
                TaskResult::Done(eval(20)),
                TaskResult::Done(eval(30))
            ]
        );
    }

    #[test]
    fn duplicates_and_strangers_are_dropped() {
        let t0 = Instant::now();
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
        let (w1, w2) = (s.add_worker(), s.add_worker());
        let b = s.submit(vec![1]);
        let l = s.lease(w1, 1, t0).pop().unwrap();
        assert_eq!(s.complete(w2, l.task, 99), Completion::NotLeasedToWorker);
        assert_eq!(s.complete(w1, l.task, eval(1)), Completion::Accepted);
        assert_eq!(s.complete(w1, l.task, eval(1)), Completion::Duplicate);
        assert_eq!(
            s.complete(w1, TaskId::from_wire(12345), 0),
            Completion::UnknownTask
        );
        assert_eq!(s.take_results(b).unwrap(), vec![TaskResult::Done(eval(1))]);
    }

    #[test]
    fn an_expired_lease_is_redispatched_and_the_late_result_still_counts_once() {
        let t0 = Instant::now();
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
        let (slow, fast) = (s.add_worker(), s.add_worker());
        let b = s.submit(vec![5]);
        let l1 = s.lease(slow, 1, t0).pop().unwrap();
        assert!(s.expire(t0 + Duration::from_secs(9)).is_empty());
        let lost = s.expire(t0 + Duration::from_secs(10));
        assert_eq!(
            lost,
            vec![LostLease {
                task: l1.task,
                worker: slow,
                requeued: true
            }]
        );
        // The slow worker is suspect now: it gets nothing until it shows a sign of life.
        assert!(s.lease(slow, 1, t0 + Duration::from_secs(10)).is_empty());
        let l2 = s
            .lease(fast, 1, t0 + Duration::from_secs(10))
            .pop()
            .unwrap();
        assert_eq!((l2.task, l2.attempt), (l1.task, 2));
        // The slow worker's late result wins; the fast one's is a duplicate.
        assert_eq!(s.complete(slow, l1.task, eval(5)), Completion::Accepted);
        assert_eq!(s.complete(fast, l2.task, eval(5)), Completion::Duplicate);
        assert_eq!(s.outstanding(fast), 0);
        assert_eq!(s.take_results(b).unwrap(), vec![TaskResult::Done(eval(5))]);
    }

    #[test]
    fn heartbeats_renew_leases_up_to_the_task_time_limit() {
        let t0 = Instant::now();
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
        let w = s.add_worker();
        s.submit(vec![1]);
        s.lease(w, 1, t0);
        for k in 1..=9 {
            let now = t0 + Duration::from_secs(9 * k);
            s.heartbeat(w, now);
            assert!(s.expire(now).is_empty(), "renewed at {k}");
        }
        // Renewals stop at max_task_time (100 s).
        s.heartbeat(w, t0 + Duration::from_secs(95));
        assert_eq!(s.next_deadline(), Some(t0 + Duration::from_secs(100)));
        assert_eq!(s.expire(t0 + Duration::from_secs(100)).len(), 1);
    }

    #[test]
    fn the_retry_limit_fails_a_task_with_its_reason() {
        let t0 = Instant::now();
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(2));
        let b = s.submit(vec![1]);
        let w1 = s.add_worker();
        s.lease(w1, 1, t0);
        assert!(s.remove_worker(w1)[0].requeued);
        let w2 = s.add_worker();
        let l = s.lease(w2, 1, t0).pop().unwrap();
        assert_eq!(l.attempt, 2);
        let lost = s.report_error(w2, l.task, "context missing").unwrap();
        assert!(!lost.requeued);
        match &s.take_results(b).unwrap()[0] {
            TaskResult::Failed { reason } => {
                assert!(reason.contains("2 attempts"), "{reason}");
                assert!(reason.contains("context missing"), "{reason}");
            }
            other => panic!("expected a failure, got {other:?}"),
        }
    }

    #[test]
    fn released_leases_do_not_count_as_attempts() {
        let t0 = Instant::now();
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(1));
        let b = s.submit(vec![1, 2]);
        let w = s.add_worker();
        let leases = s.lease(w, 2, t0);
        let ids: Vec<TaskId> = leases.iter().map(|l| l.task).collect();
        assert_eq!(s.release(w, &ids), 2);
        assert_eq!(s.release(w, &ids), 0, "no longer held");
        let again = s.lease(w, 2, t0);
        assert_eq!(again.iter().map(|l| l.attempt).collect::<Vec<_>>(), [1, 1]);
        assert_eq!(
            again.iter().map(|l| l.payload).collect::<Vec<_>>(),
            [1, 2],
            "order kept"
        );
        for l in again {
            s.complete(w, l.task, eval(l.payload));
        }
        assert_eq!(s.progress(b).unwrap().finished, 2);
    }

    #[test]
    fn a_cancelled_batch_leaves_nothing_behind() {
        let t0 = Instant::now();
        let mut s: Scheduler<u32, u64> = Scheduler::new(settings(3));
        let w = s.add_worker();
        let b = s.submit(vec![1, 2, 3]);
        let l = s.lease(w, 1, t0).pop().unwrap();
        s.cancel(b);
        assert_eq!(s.queued(), 0);
        assert_eq!(s.outstanding(w), 0);
        assert_eq!(s.complete(w, l.task, 0), Completion::Duplicate);
        assert!(s.progress(b).is_none());
        let b2 = s.submit(vec![]);
        assert_eq!(s.take_results(b2), Some(vec![]));
    }

    /// One step of a random interleaving.
    #[derive(Clone, Debug)]
    enum Op {
        Submit(Vec<u32>),
        AddWorker,
        Lease {
            worker: usize,
            max: usize,
        },
        /// Complete the `nth` lease ever handed out (possibly again: a duplicate), from the
        /// worker it went to or from another.
        Complete {
            nth: usize,
            from_other: bool,
        },
        Error {
            nth: usize,
        },
        Release {
            worker: usize,
        },
        Disconnect {
            worker: usize,
        },
        Heartbeat {
            worker: usize,
        },
        Advance {
            secs: u64,
        },
    }

    fn op() -> impl Strategy<Value = Op> {
        prop_oneof![
            1 => prop::collection::vec(0u32..1000, 0..6).prop_map(Op::Submit),
            1 => Just(Op::AddWorker),
            4 => (0usize..8, 1usize..4).prop_map(|(worker, max)| Op::Lease { worker, max }),
            4 => (0usize..64, any::<bool>()).prop_map(|(nth, from_other)| Op::Complete { nth, from_other }),
            1 => (0usize..64).prop_map(|nth| Op::Error { nth }),
            1 => (0usize..8).prop_map(|worker| Op::Release { worker }),
            1 => (0usize..8).prop_map(|worker| Op::Disconnect { worker }),
            1 => (0usize..8).prop_map(|worker| Op::Heartbeat { worker }),
            1 => (1u64..15).prop_map(|secs| Op::Advance { secs }),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// Whatever the interleaving of leases, expiries, duplicates, errors, releases and
        /// disconnects, every task of every batch ends with exactly one result: the value its
        /// payload evaluates to, or a failure only once its attempts were used up.
        #[test]
        fn every_task_gets_exactly_one_result(ops in prop::collection::vec(op(), 1..120), max_attempts in 1u32..4) {
            let t0 = Instant::now();
            let mut now = t0;
            let mut s: Scheduler<u32, u64> = Scheduler::new(settings(max_attempts));
            let mut workers: Vec<WorkerId> = vec![s.add_worker()];
            let mut batches: Vec<(BatchId, Vec<u32>)> = Vec::new();
            let mut handed: Vec<(WorkerId, Lease<u32>)> = Vec::new();
            let mut accepted: HashMap<TaskId, usize> = HashMap::new();
            let pick = |ws: &Vec<WorkerId>, i: usize| ws.get(i % ws.len().max(1)).copied();
            for op in ops {
                match op {
                    Op::Submit(p) => { let b = s.submit(p.clone()); batches.push((b, p)); }
                    Op::AddWorker => workers.push(s.add_worker()),
                    Op::Lease { worker, max } => if let Some(w) = pick(&workers, worker) {
                        for l in s.lease(w, max, now) {
                            prop_assert!(l.attempt <= max_attempts);
                            handed.push((w, l));
                        }
                    },
                    Op::Complete { nth, from_other } => if !handed.is_empty() {
                        let (w, l) = handed[nth % handed.len()].clone();
                        let from = if from_other { workers.iter().copied().find(|&x| x != w).unwrap_or(w) } else { w };
                        if s.complete(from, l.task, eval(l.payload)) == Completion::Accepted {
                            *accepted.entry(l.task).or_default() += 1;
                        }
                    },
                    Op::Error { nth } => if !handed.is_empty() {
                        let (w, l) = handed[nth % handed.len()].clone();
                        s.report_error(w, l.task, "boom");
                    },
                    Op::Release { worker } => if let Some(w) = pick(&workers, worker) {
                        let held: Vec<TaskId> = handed.iter().filter(|(x, _)| *x == w).map(|(_, l)| l.task).collect();
                        s.release(w, &held);
                    },
                    Op::Disconnect { worker } => if workers.len() > 1 {
                        let w = workers.remove(worker % workers.len());
                        s.remove_worker(w);
                    },
                    Op::Heartbeat { worker } => if let Some(w) = pick(&workers, worker) { s.heartbeat(w, now); },
                    Op::Advance { secs } => { now += Duration::from_secs(secs); s.expire(now); }
                }
            }
            // Drain: a fresh, reliable worker finishes whatever is left, while the leases still
            // held by the others run out.
            let closer = s.add_worker();
            loop {
                let leases = s.lease(closer, 16, now);
                if leases.is_empty() {
                    match s.next_deadline() {
                        Some(d) => { now = now.max(d); s.expire(now); s.heartbeat(closer, now); continue; }
                        None => break,
                    }
                }
                for l in leases {
                    if s.complete(closer, l.task, eval(l.payload)) == Completion::Accepted {
                        *accepted.entry(l.task).or_default() += 1;
                    }
                }
            }
            prop_assert_eq!(s.queued(), 0);
            prop_assert!(accepted.values().all(|&n| n == 1), "a task accepted twice");
            for (b, payloads) in batches {
                let results = s.take_results(b);
                prop_assert!(results.is_some(), "batch {} unfinished", b);
                let results = results.unwrap();
                prop_assert_eq!(results.len(), payloads.len());
                for (r, p) in results.iter().zip(&payloads) {
                    match r {
                        TaskResult::Done(v) => prop_assert_eq!(*v, eval(*p)),
                        TaskResult::Failed { reason } => prop_assert!(
                            reason.contains(&format!("after {max_attempts} attempts")), "{}", reason),
                    }
                }
            }
        }
    }
}
