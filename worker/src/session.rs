//! A worker's bookkeeping as a state machine with no I/O: what it keeps across connections
//! ([`WorkerState`]: the epoch, the context cache, the counters, the redial delay) and what one
//! connection holds ([`Session`]: the tasks received and not yet answered). The async loop in
//! `crate::client` reads the network and the evaluation threads, feeds each event to these
//! types and does what they answer: run a job, fetch a context, send a result, hand leases back.
//! Every decision is here, so the tests drive it through any order of events without a server.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Duration;

use bha_eval::{EvalContext, TaskGenome};
use bha_proto::convert as wire;
use bha_proto::v1 as pb;
use bha_proto::WireLimits;
use tonic::{Code, Status};

use crate::contexts::ContextCache;
use crate::error::WorkerError;
use crate::pool::{Done, Job};

/// Contexts a worker keeps (the most recently used).
const CACHED_CONTEXTS: usize = 8;

/// The shortest heartbeat interval a worker accepts from a server.
const MIN_HEARTBEAT: Duration = Duration::from_millis(10);

/// What a worker did, returned when it stops.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WorkerSummary {
    /// Results sent.
    pub results_sent: u64,
    /// Connections made.
    pub sessions: u64,
    /// Leases handed back unfinished.
    pub released: u64,
}

/// How a session ended, when the worker goes on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum SessionEnd {
    /// Told to stop.
    Shutdown,
    /// The connection was lost or the server said goodbye: dial again.
    Reconnect(String),
}

impl SessionEnd {
    /// The request stream can no longer be written to.
    pub fn stream_closed() -> SessionEnd {
        SessionEnd::Reconnect("the request stream closed".into())
    }
}

/// Delays between connection attempts: from `initial`, doubling up to `max`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Backoff {
    initial: Duration,
    max: Duration,
    next: Duration,
}

impl Backoff {
    /// Starts at `initial`.
    pub fn new(initial: Duration, max: Duration) -> Self {
        Backoff {
            initial,
            max,
            next: initial,
        }
    }

    /// The delay before the next attempt; the one after is twice as long (up to the maximum).
    pub fn delay(&mut self) -> Duration {
        let delay = self.next;
        self.next = (self.next * 2).min(self.max);
        delay
    }

    /// Starts again from the first delay.
    pub fn reset(&mut self) {
        self.next = self.initial;
    }
}

/// What a worker keeps across its sessions.
#[derive(Debug)]
pub(crate) struct WorkerState {
    /// The epoch of the latest session, or one past it once that session ended.
    epoch: u64,
    contexts: ContextCache,
    limits: WireLimits,
    summary: WorkerSummary,
    backoff: Backoff,
    /// Whether the last session that ended sent a result.
    last_did_work: bool,
}

impl WorkerState {
    /// A worker that has not connected yet.
    pub fn new(limits: WireLimits, backoff: Backoff) -> Self {
        WorkerState {
            epoch: 0,
            contexts: ContextCache::new(CACHED_CONTEXTS),
            limits,
            summary: WorkerSummary::default(),
            backoff,
            last_did_work: false,
        }
    }

    /// What the worker did so far.
    pub fn summary(&self) -> WorkerSummary {
        self.summary
    }

    /// A connection is up: a new session, with a new epoch (results of older jobs are stale).
    pub fn begin(&mut self) -> Session {
        self.summary.sessions += 1;
        self.epoch += 1;
        Session {
            epoch: self.epoch,
            held: HashSet::new(),
            results_sent: 0,
        }
    }

    /// The session is over: its counters join the summary, and the epoch moves on, so the
    /// evaluation threads skip its queued jobs. Returns the new epoch.
    pub fn end(&mut self, session: &Session) -> u64 {
        self.summary.results_sent += session.results_sent;
        self.last_did_work = session.results_sent > 0;
        self.epoch += 1;
        self.epoch
    }

    /// `n` leases were handed back.
    pub fn released(&mut self, n: u64) {
        self.summary.released += n;
    }

    /// The server could not be reached: how long to wait before the next attempt.
    pub fn unreachable(&mut self) -> Duration {
        self.backoff.delay()
    }

    /// How long to wait before dialling again after a session that lasted `lasted`. A session
    /// that did work (or lasted) was healthy: reconnect at once. One that failed straight away
    /// (e.g. plaintext against a TLS server) backs off, so a misconfigured worker does not
    /// hammer the server.
    pub fn redial_after(&mut self, lasted: Duration) -> Duration {
        if self.last_did_work || lasted >= self.backoff.max {
            self.backoff.reset();
        }
        self.backoff.delay()
    }

    /// A task the server sent: see [`Admission`].
    pub fn admit(&mut self, session: &mut Session, task: pb::Task) -> Admission {
        let task_id = task.task_id;
        if !session.held.insert(task_id) {
            return Admission::Duplicate;
        }
        let genome = task
            .genome
            .ok_or_else(|| "task without a genome".to_string())
            .and_then(|g| wire::genome_from_wire(g, &self.limits).map_err(|e| e.to_string()));
        let genome = match genome {
            Ok(genome) => genome,
            Err(why) => return Admission::Ready(session.reject(task_id, why)),
        };
        match self.contexts.get(&task.context_id) {
            Some(context) => Admission::Ready(Prepared::Run(session.job(task_id, context, genome))),
            None => Admission::NeedsContext(Pending {
                task_id,
                context_id: task.context_id,
                genome,
            }),
        }
    }

    /// The server's answer to the context request of `pending`: the job, with the context
    /// cached for the next tasks, or the reason it cannot be evaluated.
    pub fn context_fetched(
        &mut self,
        session: &mut Session,
        pending: Pending,
        reply: Result<pb::EvalContext, Status>,
    ) -> Prepared {
        let id = &pending.context_id;
        let context = reply
            .map_err(|s| format!("fetching context {id}: {}", s.message()))
            .and_then(|c| {
                wire::context_from_wire(c, &self.limits).map_err(|e| format!("context {id}: {e}"))
            });
        match context {
            Ok(context) => {
                let context = Arc::new(context);
                tracing::debug!(context_id = %id, "fetched a context");
                self.contexts
                    .insert(pending.context_id, Arc::clone(&context));
                Prepared::Run(session.job(pending.task_id, context, pending.genome))
            }
            Err(why) => session.reject(pending.task_id, why),
        }
    }
}

/// One connection's tasks: those received and not yet answered, and the results sent.
#[derive(Debug)]
pub(crate) struct Session {
    epoch: u64,
    held: HashSet<u64>,
    results_sent: u64,
}

/// What to do with a task the server sent.
#[derive(Debug)]
pub(crate) enum Admission {
    /// The task is already held (sent twice): nothing to do.
    Duplicate,
    /// Its context is not cached: ask the server for [`Pending::context_id`], then hand the
    /// answer to [`WorkerState::context_fetched`].
    NeedsContext(Pending),
    /// Ready to run, or to be answered as unusable.
    Ready(Prepared),
}

/// A task waiting for its context.
#[derive(Debug)]
pub(crate) struct Pending {
    task_id: u64,
    context_id: String,
    genome: TaskGenome,
}

impl Pending {
    /// The context to ask the server for.
    pub fn context_id(&self) -> &str {
        &self.context_id
    }
}

/// A task with everything it needs, or the reason it cannot be evaluated.
#[derive(Debug)]
pub(crate) enum Prepared {
    /// Hand it to the evaluation threads.
    Run(Job),
    /// Answer at once with this error result (the task is no longer held).
    Reject {
        /// The task.
        task_id: u64,
        /// Why it cannot be evaluated.
        why: String,
    },
}

impl Session {
    /// The epoch of this session's jobs.
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    /// Tasks received and not yet answered.
    #[cfg(test)]
    pub fn held(&self) -> usize {
        self.held.len()
    }

    fn job(&self, task_id: u64, context: Arc<EvalContext>, genome: TaskGenome) -> Job {
        Job {
            epoch: self.epoch,
            task_id,
            context,
            genome,
        }
    }

    fn reject(&mut self, task_id: u64, why: String) -> Prepared {
        self.held.remove(&task_id);
        Prepared::Reject { task_id, why }
    }

    /// A job finished: its result if it is one of this session's held tasks (else it is stale
    /// or answered already, and dropped). The task is no longer held.
    pub fn finished(&mut self, done: Done) -> Option<pb::TaskResult> {
        (done.epoch == self.epoch && self.held.remove(&done.result.task_id)).then_some(done.result)
    }

    /// `n` results went out.
    pub fn sent(&mut self, n: usize) {
        self.results_sent += n as u64;
    }

    /// Every task still held, in id order, to hand back; none is held afterwards.
    pub fn release(&mut self) -> Vec<u64> {
        let mut task_ids: Vec<u64> = self.held.drain().collect();
        task_ids.sort_unstable();
        task_ids
    }
}

/// The first message of a connection.
pub(crate) fn hello(name: &str, capacity: usize) -> pb::WorkerMessage {
    pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Hello(pb::Hello {
            protocol: pb::PROTOCOL,
            worker_name: name.to_string(),
            capacity: u32::try_from(capacity).unwrap_or(u32::MAX),
            engine_version: announced_engine_version(),
            build: bha_build_info::BUILD.commit_label(),
        })),
    }
}

/// The engine version the hello announces: [`bha_sim::ENGINE_VERSION`], or the value of the
/// hidden `BHA_TEST_ANNOUNCE_ENGINE_VERSION` (the tests use it to play a worker of another
/// engine; it changes nothing but the announcement).
fn announced_engine_version() -> u32 {
    std::env::var("BHA_TEST_ANNOUNCE_ENGINE_VERSION")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(bha_sim::ENGINE_VERSION)
}

/// Results for the server.
pub(crate) fn results_message(results: Vec<pb::TaskResult>) -> pb::WorkerMessage {
    pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Results(pb::ResultBatch {
            results,
        })),
    }
}

/// The result of a task that cannot be evaluated.
pub(crate) fn rejection_message(task_id: u64, why: String) -> pb::WorkerMessage {
    results_message(vec![pb::TaskResult {
        task_id,
        outcome: Some(pb::task_result::Outcome::Error(why)),
        timings: None,
    }])
}

/// A sign of life, which renews the worker's leases.
pub(crate) fn heartbeat_message() -> pb::WorkerMessage {
    pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Heartbeat(pb::Heartbeat {})),
    }
}

/// Leases handed back.
pub(crate) fn release_message(task_ids: Vec<u64>) -> pb::WorkerMessage {
    pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Release(pb::Release { task_ids })),
    }
}

/// How often to send heartbeats, as the server asked (at least [`MIN_HEARTBEAT`]).
pub(crate) fn heartbeat_interval(welcome: &pb::Welcome) -> Duration {
    Duration::from_millis(u64::from(welcome.heartbeat_interval_ms)).max(MIN_HEARTBEAT)
}

/// The error that ends the worker for good, if `status` is one: a refused token, or a refusal
/// of this worker.
pub(crate) fn fatal_status(status: &Status) -> Option<WorkerError> {
    match status.code() {
        Code::Unauthenticated | Code::PermissionDenied => {
            Some(WorkerError::Unauthenticated(status.message().to_string()))
        }
        Code::FailedPrecondition => Some(WorkerError::Refused(status.message().to_string())),
        _ => None,
    }
}

/// A call failed while `doing` something: fatal, or a reason to dial again.
pub(crate) fn failed(doing: &str, status: &Status) -> Result<SessionEnd, WorkerError> {
    match fatal_status(status) {
        Some(err) => Err(err),
        None => Ok(SessionEnd::Reconnect(format!("{doing}: {status}"))),
    }
}

/// The server's first message, which must be a welcome.
pub(crate) fn join(
    first: Result<Option<pb::ServerMessage>, Status>,
) -> Result<Result<pb::Welcome, SessionEnd>, WorkerError> {
    match first {
        Ok(Some(pb::ServerMessage {
            kind: Some(pb::server_message::Kind::Welcome(w)),
        })) => Ok(Ok(w)),
        Ok(other) => Ok(Err(SessionEnd::Reconnect(format!(
            "expected a welcome, got {other:?}"
        )))),
        Err(status) => failed("joining", &status).map(Err),
    }
}

/// A message from the server, once joined.
#[derive(Debug)]
pub(crate) enum Received {
    /// Tasks to admit, in order.
    Tasks(Vec<pb::Task>),
    /// Not a message a worker acts on: logged and ignored.
    Ignored(pb::ServerMessage),
    /// The session is over.
    Ended(SessionEnd),
}

/// What the next inbound message means.
pub(crate) fn receive(
    message: Result<Option<pb::ServerMessage>, Status>,
) -> Result<Received, WorkerError> {
    use pb::server_message::Kind;
    match message {
        Ok(Some(pb::ServerMessage {
            kind: Some(Kind::Tasks(batch)),
        })) => Ok(Received::Tasks(batch.tasks)),
        Ok(Some(pb::ServerMessage {
            kind: Some(Kind::Goodbye(g)),
        })) => Ok(Received::Ended(SessionEnd::Reconnect(format!(
            "the server said goodbye: {}",
            g.reason
        )))),
        Ok(Some(other)) => Ok(Received::Ignored(other)),
        Ok(None) => Ok(Received::Ended(SessionEnd::Reconnect(
            "the server closed the stream".into(),
        ))),
        Err(status) => failed("stream error", &status).map(Received::Ended),
    }
}

#[cfg(test)]
mod tests;
