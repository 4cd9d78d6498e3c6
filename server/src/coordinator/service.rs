//! The gRPC face of the coordinator: decodes and validates what workers send, calls the
//! scheduler, encodes what goes back. One stream per worker connection: the server leases tasks
//! up to the worker's announced capacity, sends them in batches, and takes results, heartbeats
//! and released leases in. A connection that ends, cleanly or not, returns its leases to the
//! queue; it is the lease, not the connection, that guarantees every task a result.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use bha_eval::{probe_fitness, EvalContext, TaskGenome, TaskOutcome};
use bha_evo::Evaluation;
use bha_proto::convert as wire;
use bha_proto::v1 as pb;
use prost::Message;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::{Request, Response, Status, Streaming};

use super::error::ServiceError;
use super::hub::Payload;
use super::hub::{Hub, RemoteWorker};
use super::scheduler::{Completion, Lease, TaskId, WorkerId};
use super::telemetry::{outcome_failure, outcome_seconds, WorkerKind};

/// Limits of the service.
#[derive(Clone, Debug)]
pub(crate) struct ServiceLimits {
    /// Most tasks a worker may hold at once, whatever it announces.
    pub max_capacity: usize,
    /// Most tasks in one batch message.
    pub max_batch_tasks: usize,
    /// Encoded bytes of one batch message at most (below the message size limit).
    pub max_batch_bytes: usize,
    /// How long a new stream may take to say hello.
    pub hello_timeout: Duration,
    /// How often workers send heartbeats.
    pub heartbeat_interval: Duration,
    /// The lease timeout announced to workers.
    pub lease_timeout: Duration,
}

pub(crate) struct CoordinatorService {
    pub hub: Arc<Hub>,
    pub limits: ServiceLimits,
}

type Outbound = mpsc::Sender<Result<pb::ServerMessage, Status>>;

#[tonic::async_trait]
impl pb::coordinator_server::Coordinator for CoordinatorService {
    type WorkStream = ReceiverStream<Result<pb::ServerMessage, Status>>;

    async fn work(
        &self,
        request: Request<Streaming<pb::WorkerMessage>>,
    ) -> Result<Response<Self::WorkStream>, Status> {
        self.open_stream(request).await.map_err(Status::from)
    }

    async fn get_context(
        &self,
        request: Request<pb::ContextRequest>,
    ) -> Result<Response<pb::EvalContext>, Status> {
        let id = request.into_inner().context_id;
        let found = self.hub.lock().context(&id);
        match found {
            Some(ctx) => Ok(Response::new((*ctx).clone())),
            None => Err(ServiceError::UnknownContext(id).into()),
        }
    }

    async fn info(
        &self,
        _request: Request<pb::InfoRequest>,
    ) -> Result<Response<pb::ServerInfo>, Status> {
        Ok(Response::new(server_info()))
    }
}

/// This server's build, versions and machine.
fn server_info() -> pb::ServerInfo {
    let build = bha_build_info::BUILD;
    let machine = bha_build_info::Machine::detect();
    pb::ServerInfo {
        version: env!("CARGO_PKG_VERSION").into(),
        commit: build.commit.into(),
        dirty: build.dirty.into(),
        rustc: build.rustc.into(),
        profile: build.profile.into(),
        engine_version: bha_sim::ENGINE_VERSION,
        engine_isa: bha_sim::engine_isa().into(),
        protocol: pb::PROTOCOL,
        cpu_model: machine.cpu_model,
        cores: u32::try_from(machine.cores).unwrap_or(u32::MAX),
    }
}

impl CoordinatorService {
    /// Records a refused connection in the telemetry.
    fn refused(&self, peer: Option<SocketAddr>, why: &str) {
        self.hub.lock().telemetry.refused(peer, why);
    }

    /// Admits a worker's stream: a hello of this protocol with a sane capacity, within the
    /// hello timeout.
    async fn open_stream(
        &self,
        request: Request<Streaming<pb::WorkerMessage>>,
    ) -> Result<Response<ReceiverStream<Result<pb::ServerMessage, Status>>>, ServiceError> {
        let peer = request.remote_addr();
        let mut inbound = request.into_inner();
        if self.hub.is_stopping() {
            return Err(ServiceError::ShuttingDown);
        }
        let first = tokio::time::timeout(self.limits.hello_timeout, inbound.message())
            .await
            .map_err(|_| ServiceError::HelloTimeout)??;
        let hello = match first {
            Some(pb::WorkerMessage {
                kind: Some(pb::worker_message::Kind::Hello(h)),
            }) => h,
            _ => {
                tracing::warn!(?peer, "refused a stream that did not start with a hello");
                self.refused(peer, "the stream did not start with a hello");
                return Err(ServiceError::NoHello);
            }
        };
        if hello.protocol != pb::PROTOCOL {
            tracing::warn!(
                ?peer,
                protocol = hello.protocol,
                "refused a worker of another protocol"
            );
            self.refused(
                peer,
                &format!(
                    "protocol {} (this server speaks {})",
                    hello.protocol,
                    pb::PROTOCOL
                ),
            );
            return Err(ServiceError::Protocol {
                server: pb::PROTOCOL,
                worker: hello.protocol,
            });
        }
        if hello.engine_version != bha_sim::ENGINE_VERSION {
            tracing::warn!(
                ?peer,
                worker_engine = hello.engine_version,
                server_engine = bha_sim::ENGINE_VERSION,
                worker_build = %hello.build,
                "refused a worker of another engine version"
            );
            self.refused(
                peer,
                &format!(
                    "engine version {} (this server's is {}; worker build {})",
                    hello.engine_version,
                    bha_sim::ENGINE_VERSION,
                    hello.build
                ),
            );
            return Err(ServiceError::Engine {
                server: bha_sim::ENGINE_VERSION,
                worker: hello.engine_version,
            });
        }
        let capacity = hello.capacity as usize;
        if capacity == 0 || capacity > self.limits.max_capacity {
            tracing::warn!(?peer, capacity, "refused a worker with an invalid capacity");
            self.refused(peer, &format!("invalid capacity {capacity}"));
            return Err(ServiceError::Capacity {
                capacity,
                max: self.limits.max_capacity,
            });
        }
        let name: String = hello.worker_name.chars().take(128).collect();
        let worker = self.hub.with(|st| {
            let id = st.sched.add_worker();
            st.remote.insert(
                id,
                RemoteWorker {
                    id,
                    name: name.clone(),
                    peer,
                    capacity,
                },
            );
            st.telemetry
                .joined(id, &name, WorkerKind::Remote, peer, capacity);
            id
        });
        tracing::info!(%worker, %name, ?peer, capacity, build = %hello.build, "worker joined");
        let (tx, rx) = mpsc::channel(16);
        let welcome = pb::ServerMessage {
            kind: Some(pb::server_message::Kind::Welcome(pb::Welcome {
                worker_id: worker.to_wire(),
                heartbeat_interval_ms: millis(self.limits.heartbeat_interval),
                lease_timeout_ms: millis(self.limits.lease_timeout),
                server_version: env!("CARGO_PKG_VERSION").to_string(),
                engine_version: bha_sim::ENGINE_VERSION,
                server_build: bha_build_info::BUILD.commit_label(),
            })),
        };
        // A fresh channel of 16 has room.
        let _ = tx.try_send(Ok(welcome));
        let conn = Connection {
            hub: Arc::clone(&self.hub),
            limits: self.limits.clone(),
            worker,
            capacity,
            name,
            peer,
        };
        tokio::spawn(conn.serve(inbound, tx));
        Ok(Response::new(ReceiverStream::new(rx)))
    }
}

/// Task ids from the wire.
fn task_ids(ids: &[u64]) -> Vec<TaskId> {
    ids.iter().copied().map(TaskId::from_wire).collect()
}

fn millis(d: Duration) -> u32 {
    u32::try_from(d.as_millis()).unwrap_or(u32::MAX)
}

/// One worker's stream.
struct Connection {
    hub: Arc<Hub>,
    limits: ServiceLimits,
    worker: WorkerId,
    capacity: usize,
    name: String,
    peer: Option<SocketAddr>,
}

impl Connection {
    async fn serve(self, mut inbound: Streaming<pb::WorkerMessage>, tx: Outbound) {
        let why = loop {
            if self.hub.is_stopping() {
                let bye = pb::ServerMessage {
                    kind: Some(pb::server_message::Kind::Goodbye(pb::Goodbye {
                        reason: "the server is shutting down".into(),
                    })),
                };
                let _ = tx.send(Ok(bye)).await;
                break "server shutdown".to_string();
            }
            let notified = self.hub.work_ready.notified();
            tokio::pin!(notified);
            notified.as_mut().enable();
            let leases = self.hub.with(|st| {
                let free = self
                    .capacity
                    .saturating_sub(st.sched.outstanding(self.worker))
                    .min(self.limits.max_batch_tasks);
                if free == 0 {
                    Vec::new()
                } else {
                    st.sched.lease(self.worker, free, Instant::now())
                }
            });
            if !leases.is_empty() {
                if let Err(why) = self.send_tasks(&tx, leases).await {
                    break why.to_string();
                }
                continue;
            }
            tokio::select! {
                _ = &mut notified => {}
                _ = self.hub.stopped() => {}
                msg = inbound.message() => match msg {
                    Ok(Some(msg)) => self.handle(msg),
                    Ok(None) => break "the worker closed the stream".to_string(),
                    Err(status) => {
                        if is_malformed(&status) {
                            self.release_all();
                        }
                        break ServiceError::Stream(status).to_string();
                    }
                },
            }
        };
        let lost = self.hub.with(|st| {
            st.remote.remove(&self.worker);
            let lost = st.sched.remove_worker(self.worker);
            for l in &lost {
                st.telemetry
                    .lease_lost(l.task, l.worker, l.requeued, "the worker left");
            }
            st.telemetry.left(self.worker, &why);
            lost
        });
        if lost.is_empty() {
            tracing::info!(worker = %self.worker, name = %self.name, "worker left: {why}");
        } else {
            tracing::warn!(
                worker = %self.worker,
                name = %self.name,
                peer = ?self.peer,
                "worker left with {} unfinished leases (re-dispatched): {why}",
                lost.len()
            );
        }
    }

    /// Sends leased tasks, split so that no message exceeds the byte budget.
    async fn send_tasks(
        &self,
        tx: &Outbound,
        leases: Vec<Lease<Arc<Payload>>>,
    ) -> Result<(), ServiceError> {
        let now_instant = Instant::now();
        let now_unix = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default();
        let mut batch = Vec::new();
        let mut bytes = 0usize;
        for lease in leases {
            let until = lease.deadline.saturating_duration_since(now_instant);
            let task = pb::Task {
                task_id: lease.task.to_wire(),
                context_id: lease.payload.context_id.to_string(),
                genome: Some(wire::genome_to_wire(&lease.payload.genome)),
                lease_deadline_unix_ms: u64::try_from((now_unix + until).as_millis())
                    .unwrap_or(u64::MAX),
                attempt: lease.attempt,
            };
            let len = task.encoded_len();
            if !batch.is_empty() && bytes + len > self.limits.max_batch_bytes {
                send(tx, std::mem::take(&mut batch)).await?;
                bytes = 0;
            }
            bytes += len;
            batch.push(task);
        }
        if !batch.is_empty() {
            send(tx, batch).await?;
        }
        Ok(())
    }

    /// Hands this worker's leases back to the queue without counting them as attempts: the
    /// worker, not the tasks, is at fault (it sent something that is not a message of the
    /// protocol), so a broken or hostile worker that repeats it cannot make a task fail.
    fn release_all(&self) {
        let n = self.hub.with(|st| {
            let held = st.sched.leases_of(self.worker);
            st.sched.release(self.worker, &held)
        });
        if n > 0 {
            tracing::warn!(
                worker = %self.worker,
                name = %self.name,
                peer = ?self.peer,
                "worker sent a malformed message: its {n} unfinished leases (re-dispatched) \
                 do not count as attempts"
            );
        }
    }

    fn handle(&self, msg: pb::WorkerMessage) {
        let now = Instant::now();
        match msg.kind {
            Some(pb::worker_message::Kind::Results(batch)) => self.handle_results(batch, now),
            Some(pb::worker_message::Kind::Heartbeat(_)) => {
                self.hub.with(|st| {
                    st.sched.heartbeat(self.worker, now);
                    st.telemetry.heard(self.worker);
                });
            }
            Some(pb::worker_message::Kind::Release(r)) => {
                let n = self
                    .hub
                    .with(|st| st.sched.release(self.worker, &task_ids(&r.task_ids)));
                tracing::info!(worker = %self.worker, "worker handed back {n} leases");
            }
            Some(pb::worker_message::Kind::Hello(_)) | None => {
                tracing::warn!(
                    worker = %self.worker,
                    "ignored an unexpected message from a worker"
                );
            }
        }
    }

    /// Takes a batch of results in. A result the worker could not evaluate counts as an
    /// attempt of its task (the task may be what is wrong); a result that fails validation is
    /// the worker's fault: the task goes back to the queue without counting an attempt, so a
    /// broken or hostile worker cannot make a task fail. At most [`LOGGED_PROBLEMS`] problems
    /// of a batch are logged one by one, so a flood of bad results cannot flood the log.
    fn handle_results(&self, batch: pb::ResultBatch, now: Instant) {
        let worker = self.worker;
        let mut problems: Vec<String> = Vec::new();
        let mut more = 0usize;
        // A problem is put into words only when it will be logged: a batch of a million junk
        // results costs a counter, not a million strings.
        let mut note = |p: &dyn Fn() -> String| {
            if problems.len() < LOGGED_PROBLEMS {
                problems.push(p());
            } else {
                more += 1;
            }
        };
        let mut results = batch.results.into_iter().peekable();
        // Any message is a sign of life.
        self.hub.with(|st| {
            st.sched.heartbeat(worker, now);
            st.telemetry.heard(worker);
        });
        // The hub is held for one chunk at a time, so that a huge batch does not stall the
        // other workers' streams (their leases could expire meanwhile).
        while results.peek().is_some() {
            self.hub.with(|st| {
                for result in results.by_ref().take(RESULTS_PER_LOCK) {
                    let task = TaskId::from_wire(result.task_id);
                    let Some(payload) = st.sched.payload(task).cloned() else {
                        // Finished already (a late duplicate) or never existed.
                        if !st.sched.was_submitted(task) {
                            note(&|| format!("task {task}: no such task; result dropped"));
                        }
                        continue;
                    };
                    let outcome = check_result(
                        &payload.context,
                        &payload.genome,
                        payload.morphologies,
                        result,
                    );
                    match outcome {
                        Ok(outcome) => {
                            let failure = outcome_failure(&outcome).map(str::to_string);
                            let seconds = outcome_seconds(&outcome);
                            match st.sched.complete(worker, task, outcome) {
                                Completion::Accepted => {
                                    st.telemetry.completed(worker, failure.as_deref(), seconds)
                                }
                                Completion::Duplicate => {}
                                c => note(&|| format!("task {task}: result dropped ({c:?})")),
                            }
                        }
                        Err(RejectedResult(ServiceError::CouldNotEvaluate(why))) => {
                            let why = ServiceError::CouldNotEvaluate(why).to_string();
                            note(&|| format!("task {task}: {why}"));
                            st.telemetry.could_not_evaluate(worker, &why);
                            st.sched.report_error(worker, task, &why);
                        }
                        Err(why) => {
                            note(&|| format!("task {task}: {why}"));
                            st.sched.release(worker, &[task]);
                        }
                    }
                }
            });
        }
        for p in problems {
            tracing::warn!(%worker, name = %self.name, "{p}");
        }
        if more > 0 {
            tracing::warn!(%worker, name = %self.name, "… and {more} more problems in that batch");
        }
    }
}

/// Most results of one batch handled while the hub is held.
const RESULTS_PER_LOCK: usize = 1024;

/// Most problems of one result batch that are logged one by one.
const LOGGED_PROBLEMS: usize = 16;

/// Whether a stream failed because the worker sent something that is not a message of this
/// protocol (over the size limit, or not decodable), rather than because the connection broke.
fn is_malformed(status: &Status) -> bool {
    match status.code() {
        tonic::Code::OutOfRange => true,
        tonic::Code::Internal => {
            let m = status.message();
            m.starts_with("failed to decode Protobuf message")
                || m.contains("invalid compression flag")
        }
        _ => false,
    }
}

/// Most characters of a worker's reason for not evaluating that the server keeps.
const REASON_CHARS: usize = 500;

/// A worker's reason for not evaluating a task as the server reports it (in its log and as the
/// task's failure): at most [`REASON_CHARS`] characters, each control character (a newline
/// would forge a log line) replaced by U+FFFD; a reason with nothing printable is reported as
/// none.
fn worker_reason(why: &str) -> String {
    let why = why.trim();
    if why.chars().all(|c| c.is_whitespace() || c.is_control()) {
        return "the worker gave no reason".to_string();
    }
    why.chars()
        .take(REASON_CHARS)
        .map(|c| if c.is_control() { '\u{FFFD}' } else { c })
        .collect()
}

/// A worker's result that the server refuses, with the reason (names the field at fault).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct RejectedResult(pub(crate) ServiceError);

/// Decodes and validates one result against its task, exactly as the server does with every
/// result a worker sends: the task's context, its genome and the number of morphologies the
/// context has (the length the result must have).
pub fn check_result(
    context: &EvalContext,
    genome: &TaskGenome,
    morphologies: usize,
    result: pb::TaskResult,
) -> Result<TaskOutcome, RejectedResult> {
    let outcome = match result.outcome {
        Some(pb::task_result::Outcome::Evaluated(e)) => {
            wire::outcome_from_wire(e, result.timings, morphologies)
                .map_err(|e| RejectedResult(e.into()))?
        }
        Some(pb::task_result::Outcome::Error(why)) => {
            return Err(RejectedResult(ServiceError::CouldNotEvaluate(
                worker_reason(&why),
            )));
        }
        None => return Err(RejectedResult(ServiceError::NoOutcome)),
    };
    // A probe's fitness is known in advance: check it exactly.
    if let (EvalContext::Probe | EvalContext::TimedProbe { .. }, Evaluation::Fitness(f)) =
        (context, &outcome.evaluation)
    {
        let expected = probe_fitness(genome);
        if f.to_bits() != expected.to_bits() {
            return Err(RejectedResult(ServiceError::ProbeMismatch {
                got: *f,
                expected,
            }));
        }
    }
    Ok(outcome)
}

async fn send(tx: &Outbound, tasks: Vec<pb::Task>) -> Result<(), ServiceError> {
    let msg = pb::ServerMessage {
        kind: Some(pb::server_message::Kind::Tasks(pb::TaskBatch { tasks })),
    };
    tx.send(Ok(msg))
        .await
        .map_err(|_| ServiceError::StreamClosed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The refusal of a result whose outcome is the worker's `error` text.
    fn refusal(why: &str) -> String {
        let result = pb::TaskResult {
            task_id: 1,
            outcome: Some(pb::task_result::Outcome::Error(why.into())),
            timings: None,
        };
        check_result(&EvalContext::Probe, &TaskGenome::Ga(vec![0.5]), 0, result)
            .expect_err("an error outcome is not an outcome")
            .to_string()
    }

    #[test]
    fn a_workers_reason_is_reported_under_its_field_on_one_line() {
        assert_eq!(
            refusal("no such context"),
            "result.error: could not evaluate: no such context"
        );
        // A newline would start a forged log line of its own.
        let forged = refusal("oops\nINFO worker joined");
        assert!(!forged.contains('\n'), "{forged:?}");
        assert!(
            forged.ends_with("oops\u{FFFD}INFO worker joined"),
            "{forged:?}"
        );
        for nothing in ["", "  \t", "\0\u{1a}\0"] {
            assert_eq!(
                refusal(nothing),
                "result.error: could not evaluate: the worker gave no reason"
            );
        }
        let long = refusal(&"x".repeat(10 * REASON_CHARS));
        assert_eq!(long.matches('x').count(), REASON_CHARS);
    }
}
