//! What the coordinator has seen, for the dashboard and `/metrics`: each worker (when it joined,
//! tasks done, failures, when it was last heard from, its recent rate), the counts of evaluations,
//! a histogram of evaluation times, and a bounded log of the events an operator needs (worker
//! joined, left or refused; a lease lost and re-issued; an evaluation failed and why).
//!
//! It is plain data kept in the hub's state and updated beside each scheduler operation, under
//! the same short lock; reading it changes nothing in the run. Its memory is bounded: the event
//! log keeps the last [`EVENTS_KEPT`] events, and of the workers that left, the last
//! [`DEPARTED_KEPT`].

use std::collections::{BTreeMap, VecDeque};
use std::net::SocketAddr;
use std::sync::atomic::AtomicU64;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use bha_eval::TaskOutcome;
use bha_evo::Evaluation;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{exponential_buckets, Histogram};
use prometheus_client::registry::Registry;
use serde::Serialize;

use super::scheduler::{TaskId, WorkerId};

/// Events kept in the log (older ones are dropped).
pub const EVENTS_KEPT: usize = 500;
/// Departed workers still listed.
pub const DEPARTED_KEPT: usize = 32;
/// Seconds over which a worker's evaluation rate is measured.
const RATE_WINDOW_S: usize = 10;

/// Milliseconds since the Unix epoch, now.
pub fn unix_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

/// Why an evaluation failed, if it did.
pub fn outcome_failure(outcome: &TaskOutcome) -> Option<&str> {
    match &outcome.evaluation {
        Evaluation::Failed { reason } => Some(reason),
        Evaluation::Fitness(_) => None,
    }
}

/// The worker-side time of an evaluation (decoding and simulation), seconds.
pub fn outcome_seconds(outcome: &TaskOutcome) -> f64 {
    (outcome.timings.decode_us + outcome.timings.simulate_us) as f64 * 1e-6
}

/// Embedded thread or remote process.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WorkerKind {
    /// A thread of the coordinator's own process.
    Embedded,
    /// A `bha-worker` that dialled in.
    Remote,
}

/// Completions per second over the last [`RATE_WINDOW_S`] seconds.
#[derive(Clone, Debug)]
struct Rate {
    /// Completions in each of the last seconds; `buckets[s % len]` holds second `s`.
    buckets: [u64; RATE_WINDOW_S],
    /// The second (since `origin`) the newest bucket belongs to.
    newest: u64,
    origin: Instant,
}

impl Rate {
    fn new(now: Instant) -> Rate {
        Rate {
            buckets: [0; RATE_WINDOW_S],
            newest: 0,
            origin: now,
        }
    }

    /// Moves the window to `now`, clearing the seconds that passed.
    fn advance(&mut self, now: Instant) -> u64 {
        let second = now.saturating_duration_since(self.origin).as_secs();
        let steps = second.saturating_sub(self.newest).min(RATE_WINDOW_S as u64);
        for k in 1..=steps {
            self.buckets[((self.newest + k) % RATE_WINDOW_S as u64) as usize] = 0;
        }
        self.newest = self.newest.max(second);
        second
    }

    fn add(&mut self, now: Instant, n: u64) {
        let second = self.advance(now);
        self.buckets[(second % RATE_WINDOW_S as u64) as usize] += n;
    }

    /// Completions per second over the window's whole seconds (or over the worker's life, if
    /// shorter).
    fn per_second(&mut self, now: Instant) -> f64 {
        let second = self.advance(now);
        let current = (second % RATE_WINDOW_S as u64) as usize;
        let whole: u64 = self
            .buckets
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != current)
            .map(|(_, c)| c)
            .sum();
        let seconds = second.min(RATE_WINDOW_S as u64 - 1);
        if seconds == 0 {
            return 0.0;
        }
        whole as f64 / seconds as f64
    }
}

/// One worker as the dashboard lists it.
#[derive(Clone, Debug, Serialize)]
pub struct WorkerView {
    /// The server-assigned id.
    pub id: u64,
    /// Its name (`embedded-N` for embedded workers, else the name it gave).
    pub name: String,
    /// Embedded or remote.
    pub kind: WorkerKind,
    /// Its address (remote workers).
    pub address: Option<String>,
    /// Tasks it holds at most.
    pub capacity: usize,
    /// When it joined, ms since the Unix epoch.
    pub connected_since_ms: u64,
    /// Last sign of life (a result, a heartbeat), ms since the Unix epoch.
    pub last_heard_ms: u64,
    /// Results it delivered.
    pub tasks_done: u64,
    /// Leases it holds now.
    pub leases_in_flight: usize,
    /// Results per second over the last seconds.
    pub evaluations_per_second: f64,
    /// Attempts that failed on it (it could not evaluate, or its lease was lost).
    pub failures: u64,
    /// When and why it left (`None` while connected).
    pub left: Option<Departure>,
}

/// When and why a worker left.
#[derive(Clone, Debug, Serialize)]
pub struct Departure {
    /// ms since the Unix epoch.
    pub at_ms: u64,
    /// Why.
    pub why: String,
}

#[derive(Clone, Debug)]
struct WorkerRecord {
    view: WorkerView,
    rate: Rate,
}

/// What kind of thing happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A worker joined.
    WorkerJoined,
    /// A worker left.
    WorkerLeft,
    /// A worker was refused (wrong token, bad hello, capacity).
    WorkerRefused,
    /// A lease ended without a result; its task was queued again.
    LeaseReissued,
    /// A task failed for good (no result after every attempt).
    TaskFailed,
    /// An evaluation ran and failed (e.g. a diverged simulation), or a worker could not
    /// evaluate a task.
    EvaluationFailed,
}

/// One entry of the event log.
#[derive(Clone, Debug, Serialize)]
pub struct Event {
    /// Increasing from 1 over the coordinator's life.
    pub seq: u64,
    /// ms since the Unix epoch.
    pub at_ms: u64,
    /// What happened.
    pub kind: EventKind,
    /// In words, naming the worker and the reason.
    pub text: String,
}

/// The Prometheus metrics the coordinator updates as things happen (counters and the
/// histogram) and those set when scraped (gauges).
#[derive(Clone, Debug)]
pub struct Metrics {
    /// Evaluations that produced a result (a fitness or an evaluation failure).
    pub evaluations: Counter,
    /// Of those, failed ones (diverged simulations, invalid genomes).
    pub evaluations_failed: Counter,
    /// Leases that ended without a result.
    pub leases_lost: Counter,
    /// Workers refused.
    pub workers_refused: Counter,
    /// Worker-side evaluation time (decoding plus simulation) of each task, seconds.
    pub evaluation_seconds: Histogram,
    /// Workers connected now (embedded plus remote).
    pub workers_connected: Gauge,
    /// Leases held by workers now.
    pub leases_in_flight: Gauge,
    /// Generations finished (all trials of the run together).
    pub generations: Gauge,
    /// The best fitness so far over all trials, voxel lengths.
    pub best_fitness: Gauge<f64, AtomicU64>,
}

impl Metrics {
    fn new() -> Metrics {
        Metrics {
            evaluations: Counter::default(),
            evaluations_failed: Counter::default(),
            leases_lost: Counter::default(),
            workers_refused: Counter::default(),
            // 100 µs … ~52 s, doubling.
            evaluation_seconds: Histogram::new(exponential_buckets(1e-4, 2.0, 20)),
            workers_connected: Gauge::default(),
            leases_in_flight: Gauge::default(),
            generations: Gauge::default(),
            best_fitness: Gauge::default(),
        }
    }

    /// A registry of every metric, prefixed `bha_`.
    pub fn registry(&self) -> Registry {
        let mut r = Registry::with_prefix("bha");
        r.register(
            "evaluations",
            "Evaluations that produced a result (a fitness or an evaluation failure)",
            self.evaluations.clone(),
        );
        r.register(
            "evaluations_failed",
            "Evaluations that failed (diverged simulation, invalid genome, no result)",
            self.evaluations_failed.clone(),
        );
        r.register(
            "leases_lost",
            "Leases that ended without a result (the task was re-issued or failed)",
            self.leases_lost.clone(),
        );
        r.register(
            "workers_refused",
            "Workers refused (wrong token, bad hello, invalid capacity)",
            self.workers_refused.clone(),
        );
        r.register(
            "evaluation_seconds",
            "Worker-side time of one evaluation (decoding and simulation), seconds",
            self.evaluation_seconds.clone(),
        );
        r.register(
            "workers_connected",
            "Workers connected (embedded and remote)",
            self.workers_connected.clone(),
        );
        r.register(
            "leases_in_flight",
            "Tasks leased to workers and not yet answered",
            self.leases_in_flight.clone(),
        );
        r.register(
            "generations",
            "Generations finished, all trials together",
            self.generations.clone(),
        );
        r.register(
            "best_fitness_voxels",
            "Best fitness so far over all trials (tip displacement, voxel lengths)",
            self.best_fitness.clone(),
        );
        r
    }
}

/// The coordinator's record. See the module documentation.
#[derive(Debug)]
pub struct Telemetry {
    workers: BTreeMap<WorkerId, WorkerRecord>,
    departed: VecDeque<WorkerRecord>,
    events: VecDeque<Event>,
    next_seq: u64,
    /// The metrics.
    pub metrics: Metrics,
}

impl Default for Telemetry {
    fn default() -> Self {
        Telemetry::new()
    }
}

impl Telemetry {
    /// Nothing seen yet.
    pub fn new() -> Telemetry {
        Telemetry {
            workers: BTreeMap::new(),
            departed: VecDeque::new(),
            events: VecDeque::new(),
            next_seq: 1,
            metrics: Metrics::new(),
        }
    }

    fn event(&mut self, kind: EventKind, text: String) {
        if self.events.len() == EVENTS_KEPT {
            self.events.pop_front();
        }
        self.events.push_back(Event {
            seq: self.next_seq,
            at_ms: unix_ms(),
            kind,
            text,
        });
        self.next_seq += 1;
    }

    /// A worker joined.
    pub fn joined(
        &mut self,
        id: WorkerId,
        name: &str,
        kind: WorkerKind,
        peer: Option<SocketAddr>,
        capacity: usize,
    ) {
        let now = unix_ms();
        let view = WorkerView {
            id: id.to_wire(),
            name: name.to_string(),
            kind,
            address: peer.map(|p| p.to_string()),
            capacity,
            connected_since_ms: now,
            last_heard_ms: now,
            tasks_done: 0,
            leases_in_flight: 0,
            evaluations_per_second: 0.0,
            failures: 0,
            left: None,
        };
        if kind == WorkerKind::Remote {
            let at = view.address.as_deref().unwrap_or("an unknown address");
            self.event(
                EventKind::WorkerJoined,
                format!("worker {id} ({name}) joined from {at}, capacity {capacity}"),
            );
        }
        self.workers.insert(
            id,
            WorkerRecord {
                view,
                rate: Rate::new(Instant::now()),
            },
        );
    }

    /// A worker left, for `why`.
    pub fn left(&mut self, id: WorkerId, why: &str) {
        let Some(mut record) = self.workers.remove(&id) else {
            return;
        };
        if record.view.kind == WorkerKind::Remote {
            self.event(
                EventKind::WorkerLeft,
                format!("worker {id} ({}) left: {why}", record.view.name),
            );
        }
        record.view.left = Some(Departure {
            at_ms: unix_ms(),
            why: why.to_string(),
        });
        record.view.leases_in_flight = 0;
        if self.departed.len() == DEPARTED_KEPT {
            self.departed.pop_front();
        }
        self.departed.push_back(record);
    }

    /// A connection was refused before it became a worker.
    pub fn refused(&mut self, peer: Option<SocketAddr>, why: &str) {
        self.metrics.workers_refused.inc();
        let from = peer.map_or_else(|| "an unknown address".to_string(), |p| p.to_string());
        self.event(
            EventKind::WorkerRefused,
            format!("refused a worker from {from}: {why}"),
        );
    }

    /// A sign of life from a worker.
    pub fn heard(&mut self, id: WorkerId) {
        if let Some(r) = self.workers.get_mut(&id) {
            r.view.last_heard_ms = unix_ms();
        }
    }

    /// A worker delivered a result that was accepted: `failed` tells whether the evaluation
    /// failed (and `reason` why), `seconds` its worker-side time.
    pub fn completed(&mut self, id: WorkerId, failed: Option<&str>, seconds: f64) {
        self.metrics.evaluations.inc();
        self.metrics.evaluation_seconds.observe(seconds);
        if let Some(r) = self.workers.get_mut(&id) {
            r.view.tasks_done += 1;
            r.view.last_heard_ms = unix_ms();
            r.rate.add(Instant::now(), 1);
        }
        if let Some(reason) = failed {
            self.metrics.evaluations_failed.inc();
            let name = self.name(id);
            self.event(
                EventKind::EvaluationFailed,
                format!("an evaluation on worker {id} ({name}) failed: {reason}"),
            );
        }
    }

    /// A worker could not evaluate a task (it said why).
    pub fn could_not_evaluate(&mut self, id: WorkerId, why: &str) {
        if let Some(r) = self.workers.get_mut(&id) {
            r.view.failures += 1;
        }
        let name = self.name(id);
        self.event(
            EventKind::EvaluationFailed,
            format!("worker {id} ({name}) could not evaluate a task: {why}"),
        );
    }

    /// A lease of `worker` ended without a result (`why`); `requeued` tells whether the task was
    /// queued again or failed for good.
    pub fn lease_lost(&mut self, task: TaskId, worker: WorkerId, requeued: bool, why: &str) {
        self.metrics.leases_lost.inc();
        if let Some(r) = self.workers.get_mut(&worker) {
            r.view.failures += 1;
        }
        let name = self.name(worker);
        if requeued {
            self.event(
                EventKind::LeaseReissued,
                format!("lease of task {task} on worker {worker} ({name}) lost ({why}); re-issued"),
            );
        } else {
            self.metrics.evaluations_failed.inc();
            self.event(
                EventKind::TaskFailed,
                format!(
                    "task {task} failed for good: its lease on worker {worker} ({name}) was lost \
                     ({why}) and no attempts are left"
                ),
            );
        }
    }

    fn name(&self, id: WorkerId) -> String {
        self.workers
            .get(&id)
            .or_else(|| {
                self.departed
                    .iter()
                    .rev()
                    .find(|r| r.view.id == id.to_wire())
            })
            .map_or_else(|| "?".to_string(), |r| r.view.name.clone())
    }

    /// The connected workers then the departed ones (newest first), with `leases(id)` leases in
    /// flight each.
    pub fn workers(&mut self, leases: impl Fn(WorkerId) -> usize) -> Vec<WorkerView> {
        let now = Instant::now();
        let mut out = Vec::with_capacity(self.workers.len() + self.departed.len());
        for (&id, r) in self.workers.iter_mut() {
            r.view.leases_in_flight = leases(id);
            r.view.evaluations_per_second = r.rate.per_second(now);
            out.push(r.view.clone());
        }
        out.extend(self.departed.iter().rev().map(|r| r.view.clone()));
        out
    }

    /// The events after `after` (their `seq`), oldest first, at most `max`.
    pub fn events_after(&self, after: u64, max: usize) -> Vec<Event> {
        let skip = self.events.partition_point(|e| e.seq <= after);
        self.events.iter().skip(skip).take(max).cloned().collect()
    }

    /// The last event's `seq` (0 before any).
    pub fn last_seq(&self) -> u64 {
        self.next_seq - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn the_event_log_keeps_the_newest_and_counts_on() {
        let mut t = Telemetry::new();
        for k in 0..EVENTS_KEPT + 10 {
            t.refused(None, &format!("reason {k}"));
        }
        assert_eq!(t.last_seq(), (EVENTS_KEPT + 10) as u64);
        let all = t.events_after(0, usize::MAX);
        assert_eq!(all.len(), EVENTS_KEPT);
        assert_eq!(all[0].seq, 11);
        assert!(all[0].text.ends_with("reason 10"), "{}", all[0].text);
        let tail = t.events_after(t.last_seq() - 2, 10);
        assert_eq!(tail.iter().map(|e| e.seq).collect::<Vec<_>>(), [509, 510]);
        assert_eq!(t.metrics.workers_refused.get(), (EVENTS_KEPT + 10) as u64);
    }

    #[test]
    fn workers_are_listed_connected_first_and_departed_ones_are_bounded() {
        let mut t = Telemetry::new();
        for id in (0..DEPARTED_KEPT as u64 + 5).map(WorkerId::from_wire) {
            t.joined(id, &format!("w{id}"), WorkerKind::Remote, None, 4);
            t.left(id, "gone");
        }
        let alive = WorkerId::from_wire(100);
        t.joined(alive, "alive", WorkerKind::Remote, None, 4);
        t.completed(alive, None, 0.01);
        t.completed(alive, Some("diverged"), 0.02);
        let list = t.workers(|_| 3);
        assert_eq!(list.len(), 1 + DEPARTED_KEPT);
        assert_eq!(list[0].name, "alive");
        assert_eq!(list[0].tasks_done, 2);
        assert_eq!(list[0].leases_in_flight, 3);
        assert!(list[0].left.is_none());
        assert_eq!(list[1].name, format!("w{}", DEPARTED_KEPT + 4));
        assert_eq!(list[1].left.as_ref().unwrap().why, "gone");
        assert_eq!(t.metrics.evaluations.get(), 2);
        assert_eq!(t.metrics.evaluations_failed.get(), 1);
        let failed: Vec<_> = t
            .events_after(0, usize::MAX)
            .into_iter()
            .filter(|e| e.kind == EventKind::EvaluationFailed)
            .collect();
        assert_eq!(failed.len(), 1);
        assert!(failed[0].text.contains("diverged"), "{}", failed[0].text);
    }

    #[test]
    fn the_rate_counts_whole_seconds_of_the_window() {
        let start = Instant::now();
        let mut rate = Rate::new(start);
        for s in 0..4u64 {
            rate.add(start + Duration::from_secs(s), 10);
        }
        // Seconds 0..=3 are whole at second 4: 40 completions in 4 seconds.
        assert_eq!(rate.per_second(start + Duration::from_secs(4)), 10.0);
        // Long after, the window is empty.
        assert_eq!(rate.per_second(start + Duration::from_secs(60)), 0.0);
    }
}
