//! The pull loop of a remote worker: dial the server (retrying with backoff until it is there),
//! open the `Work` stream, announce the capacity, evaluate the tasks the server streams on a pool
//! of threads, stream the results back in batches, send heartbeats, and on shutdown hand back
//! every unfinished lease. A lost connection is re-dialled; a refused token is fatal.

use std::collections::{HashSet, VecDeque};
use std::future::Future;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc as std_mpsc, Arc, Mutex};
use std::time::Duration;

use bha_proto::v1 as pb;
use bha_proto::v1::coordinator_client::CoordinatorClient;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::metadata::{Ascii, MetadataValue};
use tonic::service::interceptor::InterceptedService;
use tonic::transport::{Certificate, Channel, ClientTlsConfig, Endpoint};
use tonic::{Code, Request, Status};

use bha_eval::{evaluate_grouped, EvalContext, TaskGenome};
use bha_proto::convert as wire;
use bha_proto::WireLimits;

/// Settings of a remote worker.
#[derive(Clone, Debug)]
pub struct WorkerConfig {
    /// The server's URL, `http://HOST:PORT` (or `https://` with [`WorkerConfig::tls_ca_pem`]).
    pub server: String,
    /// The shared token, sent as `authorization: Bearer <token>`.
    pub token: Option<String>,
    /// Evaluation threads, at least 1.
    pub threads: usize,
    /// Tasks one thread takes at once, at least 1: those of one context are simulated together,
    /// one per SIMD lane of the batch engine (1: one at a time). The results are the same bits.
    pub batch: usize,
    /// Tasks held at once (running plus queued here); more than `threads × batch` hides the
    /// round trip.
    pub capacity: usize,
    /// PEM of the certificate authority that signed the server's certificate (turns TLS on).
    pub tls_ca_pem: Option<Vec<u8>>,
    /// Name the server's certificate must carry (default: the URL's host).
    pub tls_domain: Option<String>,
    /// Name shown in the server's logs.
    pub name: String,
    /// Limits on incoming genomes and contexts.
    pub limits: WireLimits,
    /// Largest message accepted or sent, in bytes.
    pub max_message_bytes: usize,
    /// First delay between connection attempts; doubles up to `max_backoff`.
    pub initial_backoff: Duration,
    /// Longest delay between connection attempts.
    pub max_backoff: Duration,
}

impl WorkerConfig {
    /// Defaults for a server URL: one thread per core, batches of the CPU's SIMD lanes
    /// ([`bha_sim::World::batch_lanes`]), capacity twice what the threads take at once, no token.
    pub fn new(server: impl Into<String>) -> Self {
        let threads = std::thread::available_parallelism().map_or(1, usize::from);
        let batch = bha_sim::World::batch_lanes();
        WorkerConfig {
            server: server.into(),
            token: None,
            threads,
            batch,
            capacity: WorkerConfig::default_capacity(threads, batch),
            tls_ca_pem: None,
            tls_domain: None,
            name: "bha-worker".into(),
            limits: WireLimits::default(),
            max_message_bytes: 64 << 20,
            initial_backoff: Duration::from_millis(100),
            max_backoff: Duration::from_secs(2),
        }
    }
}

impl WorkerConfig {
    /// The default capacity for `threads` threads taking `batch` tasks each: twice that, so a
    /// thread finds its next batch waiting while results travel.
    pub fn default_capacity(threads: usize, batch: usize) -> usize {
        2 * threads * batch
    }
}

/// Why a worker stopped for good.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    /// A setting is unusable.
    #[error("{0}")]
    Config(String),
    /// The server refused the token.
    #[error("the server refused this worker's token: {0}")]
    Unauthenticated(String),
    /// The server does not speak this worker's protocol, or refused it for good.
    #[error("the server refused this worker: {0}")]
    Refused(String),
}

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

type Client = CoordinatorClient<InterceptedService<Channel, TokenInterceptor>>;

/// Adds the bearer token to every call.
#[derive(Clone)]
pub struct TokenInterceptor(Option<MetadataValue<Ascii>>);

impl TokenInterceptor {
    /// An interceptor for this token (`None`: send no token).
    pub fn new(token: Option<&str>) -> Result<Self, WorkerError> {
        let value = token
            .map(|t| {
                MetadataValue::try_from(format!("Bearer {t}")).map_err(|_| {
                    WorkerError::Config(
                        "--token: must be printable ASCII without control characters".into(),
                    )
                })
            })
            .transpose()?;
        Ok(TokenInterceptor(value))
    }
}

impl tonic::service::Interceptor for TokenInterceptor {
    fn call(&mut self, mut request: Request<()>) -> Result<Request<()>, Status> {
        if let Some(v) = &self.0 {
            request.metadata_mut().insert("authorization", v.clone());
        }
        Ok(request)
    }
}

/// One task for the evaluation threads.
struct Job {
    epoch: u64,
    task_id: u64,
    context: Arc<EvalContext>,
    genome: TaskGenome,
}

/// A finished job.
struct Done {
    epoch: u64,
    result: pb::TaskResult,
}

/// The evaluation threads, shared by every session of a worker.
struct Pool {
    jobs: std_mpsc::Sender<Job>,
    /// Jobs of older sessions are skipped.
    epoch: Arc<AtomicU64>,
}

impl Pool {
    fn start(threads: usize, batch: usize, done: mpsc::UnboundedSender<Done>) -> Pool {
        let (jobs, rx) = std_mpsc::channel::<Job>();
        let rx = Arc::new(Mutex::new(rx));
        let epoch = Arc::new(AtomicU64::new(0));
        for i in 0..threads {
            let rx = Arc::clone(&rx);
            let done = done.clone();
            let epoch = Arc::clone(&epoch);
            std::thread::Builder::new()
                .name(format!("bha-eval-{i}"))
                .spawn(move || loop {
                    let Some(taken) = take_jobs(&rx, batch) else {
                        return;
                    };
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
                                    outcome: Some(pb::task_result::Outcome::Error(
                                        panicked.to_string(),
                                    )),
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
                })
                .expect("spawning an evaluation thread");
        }
        Pool { jobs, epoch }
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

/// How a session ended.
enum SessionEnd {
    /// Told to stop.
    Shutdown,
    /// The connection was lost or the server said goodbye: dial again.
    Reconnect(String),
}

/// Serves `config.server` until `shutdown` completes or the server refuses this worker for good.
pub async fn run_worker(
    config: WorkerConfig,
    shutdown: impl Future<Output = ()>,
) -> Result<WorkerSummary, WorkerError> {
    if config.threads == 0 {
        return Err(WorkerError::Config("--threads: must be at least 1".into()));
    }
    if config.batch == 0 {
        return Err(WorkerError::Config("--batch: must be at least 1".into()));
    }
    if config.capacity < config.threads {
        return Err(WorkerError::Config(format!(
            "capacity {} is below the thread count {}",
            config.capacity, config.threads
        )));
    }
    let endpoint = endpoint(&config)?;
    let interceptor = TokenInterceptor::new(config.token.as_deref())?;
    let (done_tx, mut done_rx) = mpsc::unbounded_channel();
    let pool = Pool::start(config.threads, config.batch, done_tx);
    let mut contexts = ContextCache::new(8);
    let mut summary = WorkerSummary::default();
    tokio::pin!(shutdown);
    let mut backoff = config.initial_backoff;
    loop {
        let channel = tokio::select! {
            _ = &mut shutdown => return Ok(summary),
            c = endpoint.connect() => c,
        };
        let channel = match channel {
            Ok(c) => c,
            Err(err) => {
                tracing::info!(server = %config.server, "server not reachable ({err}); retrying in {backoff:?}");
                tokio::select! {
                    _ = &mut shutdown => return Ok(summary),
                    _ = tokio::time::sleep(backoff) => {},
                }
                backoff = (backoff * 2).min(config.max_backoff);
                continue;
            }
        };
        let client = CoordinatorClient::with_interceptor(channel, interceptor.clone())
            .max_decoding_message_size(config.max_message_bytes)
            .max_encoding_message_size(config.max_message_bytes);
        summary.sessions += 1;
        let results_before = summary.results_sent;
        let session_start = tokio::time::Instant::now();
        let epoch = pool.epoch.fetch_add(1, Ordering::AcqRel) + 1;
        let end = session(
            &config,
            client,
            &pool,
            epoch,
            &mut done_rx,
            &mut contexts,
            &mut summary,
            &mut shutdown,
        )
        .await?;
        match end {
            SessionEnd::Shutdown => return Ok(summary),
            SessionEnd::Reconnect(why) => {
                // A session that did work (or lasted) was healthy: reconnect at once. One that
                // failed straight away (e.g. plaintext against a TLS server) backs off, so a
                // misconfigured worker does not hammer the server.
                if summary.results_sent > results_before
                    || session_start.elapsed() >= config.max_backoff
                {
                    backoff = config.initial_backoff;
                }
                tracing::warn!("session ended: {why}; reconnecting in {backoff:?}");
                tokio::select! {
                    _ = &mut shutdown => return Ok(summary),
                    _ = tokio::time::sleep(backoff) => {},
                }
                backoff = (backoff * 2).min(config.max_backoff);
            }
        }
    }
}

fn endpoint(config: &WorkerConfig) -> Result<Endpoint, WorkerError> {
    let mut endpoint = Endpoint::from_shared(config.server.clone())
        .map_err(|e| WorkerError::Config(format!("--server {}: {e}", config.server)))?
        .connect_timeout(Duration::from_secs(5))
        .tcp_nodelay(true)
        .http2_keep_alive_interval(Duration::from_secs(10))
        .keep_alive_timeout(Duration::from_secs(20))
        .keep_alive_while_idle(true);
    let https = config.server.starts_with("https://");
    match (&config.tls_ca_pem, https) {
        (Some(ca), true) => {
            let mut tls = ClientTlsConfig::new().ca_certificate(Certificate::from_pem(ca));
            if let Some(domain) = &config.tls_domain {
                tls = tls.domain_name(domain.clone());
            }
            endpoint = endpoint
                .tls_config(tls)
                .map_err(|e| WorkerError::Config(format!("TLS settings: {e}")))?;
        }
        (Some(_), false) => {
            return Err(WorkerError::Config(format!(
                "--tls-ca given but --server {} is not an https:// URL",
                config.server
            )))
        }
        (None, true) => {
            return Err(WorkerError::Config(format!(
                "--server {} is https://: give the server's certificate authority with --tls-ca",
                config.server
            )))
        }
        (None, false) => {}
    }
    Ok(endpoint)
}

/// Contexts by id, the most recently used last.
struct ContextCache {
    capacity: usize,
    entries: VecDeque<(String, Arc<EvalContext>)>,
}

impl ContextCache {
    fn new(capacity: usize) -> Self {
        ContextCache {
            capacity,
            entries: VecDeque::new(),
        }
    }

    fn get(&mut self, id: &str) -> Option<Arc<EvalContext>> {
        let pos = self.entries.iter().position(|(k, _)| k == id)?;
        let entry = self.entries.remove(pos)?;
        let ctx = Arc::clone(&entry.1);
        self.entries.push_back(entry);
        Some(ctx)
    }

    fn insert(&mut self, id: String, ctx: Arc<EvalContext>) {
        if self.entries.len() >= self.capacity {
            self.entries.pop_front();
        }
        self.entries.push_back((id, ctx));
    }
}

fn fatal_status(status: &Status) -> Option<WorkerError> {
    match status.code() {
        Code::Unauthenticated | Code::PermissionDenied => {
            Some(WorkerError::Unauthenticated(status.message().to_string()))
        }
        Code::FailedPrecondition => Some(WorkerError::Refused(status.message().to_string())),
        _ => None,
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

/// One connection's life.
#[allow(clippy::too_many_arguments)]
async fn session(
    config: &WorkerConfig,
    mut client: Client,
    pool: &Pool,
    epoch: u64,
    done_rx: &mut mpsc::UnboundedReceiver<Done>,
    contexts: &mut ContextCache,
    summary: &mut WorkerSummary,
    shutdown: &mut (impl Future<Output = ()> + Unpin),
) -> Result<SessionEnd, WorkerError> {
    let (out, out_rx) = mpsc::channel::<pb::WorkerMessage>(64);
    let hello = pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Hello(pb::Hello {
            protocol: pb::PROTOCOL,
            worker_name: config.name.clone(),
            capacity: u32::try_from(config.capacity).unwrap_or(u32::MAX),
            engine_version: announced_engine_version(),
            build: bha_build_info::BUILD.commit_label(),
        })),
    };
    // The receiver is alive: it is moved into the request below.
    let _ = out.try_send(hello);
    let response = match client.work(ReceiverStream::new(out_rx)).await {
        Ok(r) => r,
        Err(status) => {
            return match fatal_status(&status) {
                Some(err) => Err(err),
                None => Ok(SessionEnd::Reconnect(format!(
                    "opening the stream: {status}"
                ))),
            }
        }
    };
    let mut inbound = response.into_inner();
    let welcome = match inbound.message().await {
        Ok(Some(pb::ServerMessage {
            kind: Some(pb::server_message::Kind::Welcome(w)),
        })) => w,
        Ok(other) => {
            return Ok(SessionEnd::Reconnect(format!(
                "expected a welcome, got {other:?}"
            )))
        }
        Err(status) => {
            return match fatal_status(&status) {
                Some(err) => Err(err),
                None => Ok(SessionEnd::Reconnect(format!("joining: {status}"))),
            }
        }
    };
    tracing::info!(
        worker_id = welcome.worker_id,
        server = %config.server,
        server_build = %welcome.server_build,
        engine_version = welcome.engine_version,
        threads = config.threads,
        capacity = config.capacity,
        "joined the server"
    );
    let interval = Duration::from_millis(u64::from(welcome.heartbeat_interval_ms.max(10)));
    let mut heartbeat = tokio::time::interval(interval);
    heartbeat.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    // Tasks received and not yet answered, in arrival order.
    let mut held: HashSet<u64> = HashSet::new();
    let end = 'session: loop {
        tokio::select! {
            _ = &mut *shutdown => break SessionEnd::Shutdown,
            msg = inbound.message() => match msg {
                Ok(Some(pb::ServerMessage { kind: Some(pb::server_message::Kind::Tasks(batch)) })) => {
                    for task in batch.tasks {
                        let task_id = task.task_id;
                        if !held.insert(task_id) {
                            continue;
                        }
                        match prepare(&mut client, contexts, &config.limits, task).await {
                            Ok((context, genome)) => {
                                let job = Job { epoch, task_id, context, genome };
                                if pool.jobs.send(job).is_err() {
                                    return Err(WorkerError::Config("the evaluation threads stopped".into()));
                                }
                            }
                            Err(why) => {
                                tracing::warn!(task_id, "cannot evaluate: {why}");
                                held.remove(&task_id);
                                let result = pb::TaskResult {
                                    task_id,
                                    outcome: Some(pb::task_result::Outcome::Error(why)),
                                    timings: None,
                                };
                                let msg = results_message(vec![result]);
                                if out.send(msg).await.is_err() {
                                    break 'session SessionEnd::Reconnect("the request stream closed".into());
                                }
                            }
                        }
                    }
                }
                Ok(Some(pb::ServerMessage { kind: Some(pb::server_message::Kind::Goodbye(g)) })) => {
                    break SessionEnd::Reconnect(format!("the server said goodbye: {}", g.reason));
                }
                Ok(Some(other)) => {
                    tracing::warn!("ignoring an unexpected message: {other:?}");
                }
                Ok(None) => break SessionEnd::Reconnect("the server closed the stream".into()),
                Err(status) => {
                    if let Some(err) = fatal_status(&status) {
                        return Err(err);
                    }
                    break SessionEnd::Reconnect(format!("stream error: {status}"));
                }
            },
            Some(first) = done_rx.recv() => {
                let mut results = Vec::new();
                let mut push = |d: Done, held: &mut HashSet<u64>| {
                    if d.epoch == epoch && held.remove(&d.result.task_id) {
                        results.push(d.result);
                    }
                };
                push(first, &mut held);
                while let Ok(d) = done_rx.try_recv() {
                    push(d, &mut held);
                }
                if !results.is_empty() {
                    let n = results.len() as u64;
                    if out.send(results_message(results)).await.is_err() {
                        break SessionEnd::Reconnect("the request stream closed".into());
                    }
                    summary.results_sent += n;
                }
            }
            _ = heartbeat.tick() => {
                let msg = pb::WorkerMessage { kind: Some(pb::worker_message::Kind::Heartbeat(pb::Heartbeat {})) };
                if out.send(msg).await.is_err() {
                    break SessionEnd::Reconnect("the request stream closed".into());
                }
            }
        }
    };
    // Whatever happens next, results of this session are of no use any more.
    pool.epoch.fetch_add(1, Ordering::AcqRel);
    if !held.is_empty() {
        let mut task_ids: Vec<u64> = held.into_iter().collect();
        task_ids.sort_unstable();
        let n = task_ids.len() as u64;
        let msg = pb::WorkerMessage {
            kind: Some(pb::worker_message::Kind::Release(pb::Release { task_ids })),
        };
        if out.send(msg).await.is_ok() {
            summary.released += n;
            tracing::info!("handed back {n} unfinished leases");
        }
    }
    // End the request stream and let the server close its side, so the release is delivered.
    drop(out);
    let _ = tokio::time::timeout(Duration::from_secs(2), async {
        while let Ok(Some(_)) = inbound.message().await {}
    })
    .await;
    Ok(end)
}

fn results_message(results: Vec<pb::TaskResult>) -> pb::WorkerMessage {
    pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Results(pb::ResultBatch {
            results,
        })),
    }
}

/// The context (fetched once, then cached) and the validated genome of a task.
async fn prepare(
    client: &mut Client,
    contexts: &mut ContextCache,
    limits: &WireLimits,
    task: pb::Task,
) -> Result<(Arc<EvalContext>, TaskGenome), String> {
    let genome = task
        .genome
        .ok_or_else(|| "task without a genome".to_string())
        .and_then(|g| wire::genome_from_wire(g, limits).map_err(|e| e.to_string()))?;
    if let Some(ctx) = contexts.get(&task.context_id) {
        return Ok((ctx, genome));
    }
    let reply = client
        .get_context(pb::ContextRequest {
            context_id: task.context_id.clone(),
        })
        .await
        .map_err(|s| format!("fetching context {}: {}", task.context_id, s.message()))?;
    let ctx = wire::context_from_wire(reply.into_inner(), limits)
        .map_err(|e| format!("context {}: {e}", task.context_id))?;
    let ctx = Arc::new(ctx);
    tracing::debug!(context_id = %task.context_id, "fetched a context");
    contexts.insert(task.context_id, Arc::clone(&ctx));
    Ok((ctx, genome))
}
