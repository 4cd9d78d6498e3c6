//! The coordinator: farms evaluations out to workers — embedded local ones and remote
//! `bha-worker` processes that dial in over gRPC — through one scheduler with leases.
//!
//! # Using it (the `evolve` command)
//!
//! ```no_run
//! # async fn demo(ctx: std::sync::Arc<bha_eval::EvalContext>,
//! #               genomes: Vec<bha_eval::TaskGenome>) -> Result<(), bha_server::coordinator::CoordinatorError> {
//! use bha_server::coordinator::{Coordinator, CoordinatorConfig};
//! // Embedded workers on every core, no network:
//! let coordinator = Coordinator::start(CoordinatorConfig::embedded()).await?;
//! // Or also accept remote workers:
//! //   CoordinatorConfig { listen: Some(addr), token: Some(token), ..CoordinatorConfig::embedded() }
//! let outcomes = coordinator
//!     .evaluate_generation_with_progress(ctx, genomes, |p| eprintln!("{}/{}", p.finished, p.total))
//!     .await?;
//! // outcomes[i] belongs to genomes[i]: outcomes[i].evaluation is Fitness(mean tip dz in voxel
//! // lengths) or Failed { reason } (diverged, or no result after max_attempts leases).
//! coordinator.shutdown().await;
//! # Ok(()) }
//! ```
//!
//! * [`Coordinator::start`] binds `listen` (if any; port 0 picks a free one, see
//!   [`Coordinator::local_addr`]), serves `bha.v1.Coordinator`, `grpc.health.v1` and gRPC
//!   reflection (`grpc.reflection.v1` and `grpc.reflection.v1alpha`, no token needed), and
//!   starts `local_workers` embedded workers (0 = remote workers only).
//! * [`Coordinator::evaluate_generation`] returns one [`TaskOutcome`] per genome, in genome
//!   order. Results do not depend on which worker evaluated what: evaluation is pure, and a
//!   task's first result wins. It waits for workers if none is connected.
//! * [`Coordinator::shutdown`] tells every worker goodbye, ends the streams and stops the server.
//!
//! Modules: [`scheduler`] (the queue and leases, no gRPC), `service` (the gRPC stream),
//! `local` (embedded workers), [`auth`] (the token).

pub mod auth;
mod error;
mod evaluator;
mod hub;
mod ids;
mod local;
pub mod scheduler;
mod service;
pub mod telemetry;

pub use service::{check_result, RejectedResult};

use std::net::SocketAddr;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use bha_eval::{EvalContext, TaskGenome, TaskOutcome};
use bha_proto::convert as wire;
use bha_proto::v1::coordinator_server::CoordinatorServer;
use bha_proto::WireLimits;
use tokio::sync::watch;
use tokio::task::JoinHandle;
use tonic::service::interceptor::InterceptedService;
use tonic::transport::{Identity, Server, ServerTlsConfig};

pub use evaluator::CoordinatorEvaluator;
pub use hub::RemoteWorker;
use hub::{Hub, Payload};
pub use scheduler::SchedulerSettings;
use scheduler::{BatchId, BatchProgress, Scheduler, TaskResult};

/// The server's TLS certificate chain and private key, PEM.
#[derive(Clone)]
pub struct TlsIdentity {
    /// Certificate chain, PEM.
    pub cert_pem: Vec<u8>,
    /// Private key, PEM.
    pub key_pem: Vec<u8>,
}

impl std::fmt::Debug for TlsIdentity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("TlsIdentity { .. }")
    }
}

impl TlsIdentity {
    /// Reads the certificate and key files and checks that they make a usable identity, so a
    /// bad file is refused before a run starts.
    pub fn from_files(cert: &Path, key: &Path) -> Result<Self, CoordinatorError> {
        let read = |p: &Path, what: &'static str| {
            std::fs::read(p)
                .map_err(|e| CoordinatorError::Tls(format!("{what} {}: {e}", p.display())))
        };
        let identity = TlsIdentity {
            cert_pem: read(cert, "--tls-cert")?,
            key_pem: read(key, "--tls-key")?,
        };
        identity.server_config().map_err(|e| {
            CoordinatorError::Tls(format!(
                "--tls-cert {} / --tls-key {}: {e}",
                cert.display(),
                key.display()
            ))
        })?;
        Ok(identity)
    }

    /// A server builder configured with this identity (parses the PEM).
    fn server_config(&self) -> Result<Server, String> {
        let identity = Identity::from_pem(&self.cert_pem, &self.key_pem);
        Server::builder()
            .tls_config(ServerTlsConfig::new().identity(identity))
            .map_err(|e| tls_error_chain(&e))
    }
}

/// An error and its sources, `: `-separated (tonic's TLS errors hide the cause in the chain).
fn tls_error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// Settings of a coordinator.
#[derive(Clone, Debug)]
pub struct CoordinatorConfig {
    /// Accept remote workers on this address (`None`: embedded workers only).
    pub listen: Option<SocketAddr>,
    /// The token remote workers must present. Required when `listen` is not a loopback address.
    pub token: Option<String>,
    /// Serve TLS with this identity.
    pub tls: Option<TlsIdentity>,
    /// Embedded local workers.
    pub local_workers: usize,
    /// Tasks each embedded worker leases and evaluates at once: those of one context are
    /// simulated together, one per SIMD lane of the batch engine (1: one at a time). Results are
    /// the same bits whatever the value.
    pub local_batch: usize,
    /// Leases, deadlines and the retry limit.
    pub scheduler: SchedulerSettings,
    /// Largest message the server accepts or sends, in bytes.
    pub max_message_bytes: usize,
    /// Size limits of genomes and contexts.
    pub limits: WireLimits,
    /// Most tasks one remote worker may hold at once.
    pub max_worker_capacity: usize,
}

impl CoordinatorConfig {
    /// Embedded workers on every core, no network; 10 s leases renewed by heartbeats, 3 attempts.
    pub fn embedded() -> Self {
        CoordinatorConfig {
            listen: None,
            token: None,
            tls: None,
            local_workers: std::thread::available_parallelism().map_or(1, usize::from),
            local_batch: bha_sim::World::batch_lanes(),
            scheduler: SchedulerSettings::default(),
            max_message_bytes: 16 << 20,
            limits: WireLimits::default(),
            max_worker_capacity: 4096,
        }
    }
}

impl Default for CoordinatorConfig {
    fn default() -> Self {
        Self::embedded()
    }
}

/// What can go wrong with a coordinator.
#[derive(Debug, thiserror::Error)]
pub enum CoordinatorError {
    /// A setting is unusable.
    #[error("coordinator settings: {0}")]
    Config(String),
    /// The TLS identity could not be read or used.
    #[error("TLS: {0}")]
    Tls(String),
    /// The listen address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// A genome exceeds the size limits.
    #[error("genome {index}: {problem}")]
    InvalidGenome {
        /// Its index in the generation.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// The coordinator is shutting down.
    #[error("the coordinator is shutting down")]
    ShuttingDown,
}

/// Progress of one generation, for progress reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Genomes with a result.
    pub finished: usize,
    /// Of which failed for good (no result after every attempt).
    pub failed: usize,
    /// Genomes in the generation.
    pub total: usize,
    /// Workers connected (embedded plus remote).
    pub workers: usize,
}

/// Worker counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WorkerCounts {
    /// Embedded local workers.
    pub local: usize,
    /// Connected remote workers.
    pub remote: usize,
}

/// A running coordinator. See the module documentation.
pub struct Coordinator {
    hub: Arc<Hub>,
    limits: WireLimits,
    local_addr: Option<SocketAddr>,
    server: Option<JoinHandle<Result<(), tonic::transport::Error>>>,
    background: Vec<JoinHandle<()>>,
    health: Option<tonic_health::server::HealthReporter>,
}

type Service = CoordinatorServer<service::CoordinatorService>;

impl Coordinator {
    /// Starts the embedded workers and, if `listen` is set, the gRPC server.
    pub async fn start(config: CoordinatorConfig) -> Result<Self, CoordinatorError> {
        if let Some(t) = &config.token {
            if t.is_empty() {
                return Err(CoordinatorError::Config("the token is empty".into()));
            }
        }
        if let Some(addr) = config.listen {
            if config.token.is_none() && !addr.ip().is_loopback() {
                return Err(CoordinatorError::Config(format!(
                    "listening on {addr} (not loopback) needs a token (--token or BHA_TOKEN)"
                )));
            }
        }
        if config.listen.is_none() && config.local_workers == 0 {
            return Err(CoordinatorError::Config(
                "no local workers and no listen address: nothing could evaluate".into(),
            ));
        }
        config
            .scheduler
            .validate()
            .map_err(CoordinatorError::Config)?;
        if config.scheduler.lease_timeout < Duration::from_millis(30) {
            return Err(CoordinatorError::Config(format!(
                "the lease timeout {:?} is below 30 ms",
                config.scheduler.lease_timeout
            )));
        }
        let settings = config.scheduler.clone();
        let hub = Arc::new(Hub::new(Scheduler::new(settings.clone())));
        let mut background = local::start(&hub, config.local_workers, config.local_batch);
        background.push(tokio::spawn(expiry_loop(
            Arc::clone(&hub),
            settings.lease_timeout,
        )));

        let mut coordinator = Coordinator {
            hub: Arc::clone(&hub),
            limits: config.limits.clone(),
            local_addr: None,
            server: None,
            background,
            health: None,
        };
        if let Some(addr) = config.listen {
            let listener = match tokio::net::TcpListener::bind(addr).await {
                Ok(l) => l,
                Err(source) => {
                    coordinator.shutdown().await;
                    return Err(CoordinatorError::Bind { addr, source });
                }
            };
            let local_addr = listener
                .local_addr()
                .map_err(|source| CoordinatorError::Bind { addr, source })?;
            let limits = service::ServiceLimits {
                max_capacity: config.max_worker_capacity,
                max_batch_tasks: 256,
                max_batch_bytes: config.max_message_bytes / 4,
                hello_timeout: Duration::from_secs(10),
                heartbeat_interval: settings.lease_timeout / 4,
                lease_timeout: settings.lease_timeout,
            };
            let svc = Service::new(service::CoordinatorService {
                hub: Arc::clone(&hub),
                limits,
            })
            .max_decoding_message_size(config.max_message_bytes)
            .max_encoding_message_size(config.max_message_bytes);
            let svc = InterceptedService::new(
                svc,
                auth::TokenCheck::new(config.token.as_deref()).reporting_to(Arc::clone(&hub)),
            );
            // Reflection answers without the token, like health: it shows only the schema.
            // Both versions: grpcio's Python client and older grpcurl releases speak only
            // v1alpha.
            let reflection = || {
                tonic_reflection::server::Builder::configure()
                    .register_encoded_file_descriptor_set(bha_proto::v1::FILE_DESCRIPTOR_SET)
                    .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
            };
            let reflection_error = |e: tonic_reflection::server::Error| {
                CoordinatorError::Config(format!("gRPC reflection: {e}"))
            };
            let reflection_v1 = reflection().build_v1().map_err(reflection_error)?;
            let reflection_v1alpha = reflection().build_v1alpha().map_err(reflection_error)?;
            let (health, health_svc) = tonic_health::server::health_reporter();
            health.set_serving::<Service>().await;
            let builder = match &config.tls {
                Some(tls) => tls.server_config().map_err(CoordinatorError::Tls)?,
                None => Server::builder(),
            };
            let mut builder = builder
                .tcp_nodelay(true)
                .http2_keepalive_interval(Some(Duration::from_secs(10)))
                .http2_keepalive_timeout(Some(Duration::from_secs(20)));
            let incoming = tokio_stream::wrappers::TcpListenerStream::new(listener);
            let stop = Arc::clone(&hub);
            let server = builder
                .add_service(health_svc)
                .add_service(reflection_v1)
                .add_service(reflection_v1alpha)
                .add_service(svc)
                .serve_with_incoming_shutdown(incoming, async move { stop.stopped().await });
            coordinator.server = Some(tokio::spawn(server));
            coordinator.health = Some(health);
            coordinator.local_addr = Some(local_addr);
            tracing::info!(
                "listening on {local_addr}{}",
                if config.tls.is_some() { " (TLS)" } else { "" }
            );
        }
        Ok(coordinator)
    }

    /// The address remote workers dial, if listening (the bound port when `listen` had port 0).
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.local_addr
    }

    /// Connected remote workers.
    pub fn connected_workers(&self) -> usize {
        self.hub.lock().remote.len()
    }

    /// The connected remote workers, by id.
    pub fn remote_workers(&self) -> Vec<RemoteWorker> {
        let mut v: Vec<RemoteWorker> = self.hub.lock().remote.values().cloned().collect();
        v.sort_by_key(|w| w.id);
        v
    }

    /// A read-only view of what the coordinator has seen (workers, events, metrics).
    pub fn telemetry(&self) -> TelemetryView {
        TelemetryView {
            hub: Arc::clone(&self.hub),
        }
    }

    /// Embedded and remote worker counts.
    pub fn workers(&self) -> WorkerCounts {
        let st = self.hub.lock();
        WorkerCounts {
            local: st.local.len(),
            remote: st.remote.len(),
        }
    }

    /// Evaluates every genome in `context`; one outcome per genome, in genome order.
    pub async fn evaluate_generation(
        &self,
        context: Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
    ) -> Result<Vec<TaskOutcome>, CoordinatorError> {
        self.evaluate_generation_with_progress(context, genomes, |_| {})
            .await
    }

    /// As [`Coordinator::evaluate_generation`], calling `progress` whenever results arrive (and
    /// once at the start). If the returned future is dropped, the generation is cancelled.
    pub async fn evaluate_generation_with_progress(
        &self,
        context: Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        mut progress: impl FnMut(&Progress),
    ) -> Result<Vec<TaskOutcome>, CoordinatorError> {
        if self.hub.is_stopping() {
            return Err(CoordinatorError::ShuttingDown);
        }
        for (index, genome) in genomes.iter().enumerate() {
            wire::check_genome(genome, &self.limits).map_err(|e| {
                CoordinatorError::InvalidGenome {
                    index,
                    problem: e.to_string(),
                }
            })?;
        }
        let wire_context = wire::context_to_wire(&context);
        let context_id: Arc<str> = Arc::from(wire_context.context_id.as_str());
        let morphologies = context.morphologies_per_task();
        let payloads: Vec<Arc<Payload>> = genomes
            .into_iter()
            .map(|genome| {
                Arc::new(Payload {
                    context_id: Arc::clone(&context_id),
                    context: Arc::clone(&context),
                    genome,
                    morphologies,
                })
            })
            .collect();
        let total = payloads.len();
        let (batch, mut rx) = self.hub.with(|st| {
            st.use_context(&context_id, wire_context);
            let batch = st.sched.submit(payloads);
            let (tx, rx) = watch::channel(BatchProgress {
                finished: 0,
                failed: 0,
                total,
            });
            st.watch(batch, tx);
            (batch, rx)
        });
        let mut guard = BatchGuard {
            hub: &self.hub,
            batch,
            context_id: &context_id,
            armed: true,
        };
        loop {
            let p = *rx.borrow_and_update();
            let workers = self.workers();
            progress(&Progress {
                finished: p.finished,
                failed: p.failed,
                total: p.total,
                workers: workers.local + workers.remote,
            });
            if p.finished == p.total {
                break;
            }
            tokio::select! {
                changed = rx.changed() => if changed.is_err() {
                    return Err(CoordinatorError::ShuttingDown);
                },
                _ = self.hub.stopped() => return Err(CoordinatorError::ShuttingDown),
            }
        }
        let results = self.hub.with(|st| {
            st.unwatch(batch);
            st.unuse_context(&context_id);
            st.sched.take_results(batch)
        });
        guard.armed = false;
        let results = results.expect("a finished batch has its results");
        Ok(results
            .into_iter()
            .map(|r| match r {
                TaskResult::Done(outcome) => outcome,
                TaskResult::Failed { reason } => TaskOutcome::failed(reason),
            })
            .collect())
    }

    /// Says goodbye to every worker, ends their streams, stops the server and the embedded
    /// workers. Open `evaluate_generation` calls return [`CoordinatorError::ShuttingDown`].
    pub async fn shutdown(mut self) {
        if let Some(health) = &self.health {
            health.set_not_serving::<Service>().await;
        }
        self.hub.stopping.send_replace(true);
        self.hub.work_ready.notify_waiters();
        if let Some(server) = self.server.take() {
            match tokio::time::timeout(Duration::from_secs(5), server).await {
                Ok(Ok(Ok(()))) => {}
                Ok(Ok(Err(e))) => tracing::warn!("the server stopped with an error: {e}"),
                Ok(Err(e)) => tracing::warn!("the server task failed: {e}"),
                Err(_) => tracing::warn!("the server did not stop within 5 s"),
            }
        }
        for task in self.background.drain(..) {
            task.abort();
            let _ = task.await;
        }
    }
}

impl Drop for Coordinator {
    fn drop(&mut self) {
        self.hub.stopping.send_replace(true);
        self.hub.work_ready.notify_waiters();
        for task in &self.background {
            task.abort();
        }
    }
}

/// A read-only view of a coordinator's [`telemetry`], for the dashboard; cheap to clone.
#[derive(Clone)]
pub struct TelemetryView {
    hub: Arc<Hub>,
}

impl TelemetryView {
    /// The connected workers, then those that left (newest first).
    pub fn workers(&self) -> Vec<telemetry::WorkerView> {
        let mut st = self.hub.lock();
        let hub::State {
            sched, telemetry, ..
        } = &mut *st;
        telemetry.workers(|id| sched.outstanding(id))
    }

    /// The events after `after` (a `seq`), oldest first, at most `max`.
    pub fn events_after(&self, after: u64, max: usize) -> Vec<telemetry::Event> {
        self.hub.lock().telemetry.events_after(after, max)
    }

    /// The last event's `seq` (0 before any).
    pub fn last_event(&self) -> u64 {
        self.hub.lock().telemetry.last_seq()
    }

    /// The metrics' handles.
    pub fn metrics(&self) -> telemetry::Metrics {
        self.hub.lock().telemetry.metrics.clone()
    }

    /// Completes once the coordinator is shutting down.
    pub async fn stopped(&self) {
        self.hub.stopped().await
    }
}

/// Cancels a generation whose future is dropped before it finished.
struct BatchGuard<'a> {
    hub: &'a Hub,
    batch: BatchId,
    context_id: &'a str,
    armed: bool,
}

impl Drop for BatchGuard<'_> {
    fn drop(&mut self) {
        if self.armed {
            self.hub.with(|st| {
                st.unwatch(self.batch);
                st.unuse_context(self.context_id);
                st.sched.cancel(self.batch);
            });
        }
    }
}

/// Renews the leases of the embedded workers (alive as long as the process is) and expires the
/// leases of remote workers that stopped sending heartbeats.
async fn expiry_loop(hub: Arc<Hub>, lease_timeout: Duration) {
    let tick = (lease_timeout / 4).clamp(Duration::from_millis(5), Duration::from_secs(1));
    let mut interval = tokio::time::interval(tick);
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    loop {
        interval.tick().await;
        let now = Instant::now();
        let lost = hub.with(|st| {
            for id in st.local.clone() {
                st.sched.heartbeat(id, now);
            }
            let lost = st.sched.expire(now);
            for l in &lost {
                let why = "no sign of life before the lease deadline";
                st.telemetry.lease_lost(l.task, l.worker, l.requeued, why);
            }
            lost
        });
        for l in lost {
            tracing::warn!(
                task = %l.task,
                worker = %l.worker,
                "lease expired: {}",
                if l.requeued {
                    "re-dispatched"
                } else {
                    "no attempts left, the task failed"
                }
            );
        }
    }
}
