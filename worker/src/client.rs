//! The pull loop of a remote worker: dial the server (retrying with backoff until it is there),
//! open the `Work` stream, announce the capacity, evaluate the tasks the server streams on a pool
//! of threads, stream the results back in batches, send heartbeats, and on shutdown hand back
//! every unfinished lease. A lost connection is re-dialled; a refused token is fatal.
//!
//! This file does the I/O only: every decision (which task to run, which result to send, what
//! to hand back, how long to wait before dialling again) is taken by the state machine in
//! `crate::session`.

use std::future::Future;
use std::time::Duration;

use bha_proto::v1 as pb;
use bha_proto::v1::coordinator_client::CoordinatorClient;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::metadata::{Ascii, MetadataValue};
use tonic::service::interceptor::InterceptedService;
use tonic::transport::{Certificate, Channel, ClientTlsConfig, Endpoint};
use tonic::{Request, Status, Streaming};

use crate::pool::{Done, Pool};
use crate::session::{
    self, Admission, Backoff, Prepared, Received, Session, SessionEnd, WorkerState,
};
use crate::{WorkerConfig, WorkerError, WorkerSummary};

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
                    WorkerError::config(
                        "token",
                        "must be printable ASCII without control characters",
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

/// Serves `config.server` until `shutdown` completes or the server refuses this worker for good.
pub async fn run_worker(
    config: WorkerConfig,
    shutdown: impl Future<Output = ()>,
) -> Result<WorkerSummary, WorkerError> {
    config.validate()?;
    let endpoint = endpoint(&config)?;
    let interceptor = TokenInterceptor::new(config.token.as_deref())?;
    let (done_tx, done_rx) = mpsc::unbounded_channel();
    let mut worker = Worker {
        pool: Pool::start(config.threads, config.batch, done_tx)?,
        done_rx,
        state: WorkerState::new(
            config.limits.clone(),
            Backoff::new(config.initial_backoff, config.max_backoff),
        ),
        config: &config,
    };
    tokio::pin!(shutdown);
    loop {
        let channel = tokio::select! {
            _ = &mut shutdown => return Ok(worker.state.summary()),
            c = endpoint.connect() => c,
        };
        let delay = match channel {
            Ok(channel) => {
                let client = CoordinatorClient::with_interceptor(channel, interceptor.clone())
                    .max_decoding_message_size(config.max_message_bytes)
                    .max_encoding_message_size(config.max_message_bytes);
                let started = tokio::time::Instant::now();
                match worker.session(client, &mut shutdown).await? {
                    SessionEnd::Shutdown => return Ok(worker.state.summary()),
                    SessionEnd::Reconnect(why) => {
                        let delay = worker.state.redial_after(started.elapsed());
                        tracing::warn!("session ended: {why}; reconnecting in {delay:?}");
                        delay
                    }
                }
            }
            Err(err) => {
                let delay = worker.state.unreachable();
                tracing::info!(server = %config.server, "server not reachable ({err}); retrying in {delay:?}");
                delay
            }
        };
        tokio::select! {
            _ = &mut shutdown => return Ok(worker.state.summary()),
            _ = tokio::time::sleep(delay) => {},
        }
    }
}

/// What the pull loop works with across sessions.
struct Worker<'c> {
    config: &'c WorkerConfig,
    pool: Pool,
    done_rx: mpsc::UnboundedReceiver<Done>,
    state: WorkerState,
}

/// One connection's streams.
struct Link {
    client: Client,
    out: mpsc::Sender<pb::WorkerMessage>,
    inbound: Streaming<pb::ServerMessage>,
}

impl Worker<'_> {
    /// One connection's life: join, serve, hand back what is left.
    async fn session(
        &mut self,
        mut client: Client,
        shutdown: &mut (impl Future<Output = ()> + Unpin),
    ) -> Result<SessionEnd, WorkerError> {
        let mut session = self.state.begin();
        self.pool.set_epoch(session.epoch());
        let (out, out_rx) = mpsc::channel::<pb::WorkerMessage>(64);
        // The receiver is alive: it is moved into the request below.
        let _ = out.try_send(session::hello(&self.config.name, self.config.capacity));
        let inbound = match client.work(ReceiverStream::new(out_rx)).await {
            Ok(response) => response.into_inner(),
            Err(status) => {
                return self.ended(&session, session::failed("opening the stream", &status))
            }
        };
        let mut link = Link {
            client,
            out,
            inbound,
        };
        let welcome = match session::join(link.inbound.message().await)? {
            Ok(welcome) => welcome,
            Err(end) => return self.ended(&session, Ok(end)),
        };
        tracing::info!(
            worker_id = welcome.worker_id,
            server = %self.config.server,
            server_build = %welcome.server_build,
            engine_version = welcome.engine_version,
            threads = self.config.threads,
            capacity = self.config.capacity,
            "joined the server"
        );
        let heartbeat = session::heartbeat_interval(&welcome);
        let end = self
            .serve(&mut session, &mut link, heartbeat, shutdown)
            .await?;
        self.close(session, link).await;
        Ok(end)
    }

    /// A session that ended before it held anything.
    fn ended(
        &mut self,
        session: &Session,
        end: Result<SessionEnd, WorkerError>,
    ) -> Result<SessionEnd, WorkerError> {
        self.pool.set_epoch(self.state.end(session));
        end
    }

    /// Admits tasks, runs them, streams results and heartbeats until the session ends.
    async fn serve(
        &mut self,
        session: &mut Session,
        link: &mut Link,
        heartbeat: Duration,
        shutdown: &mut (impl Future<Output = ()> + Unpin),
    ) -> Result<SessionEnd, WorkerError> {
        let mut heartbeat = tokio::time::interval(heartbeat);
        heartbeat.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        loop {
            tokio::select! {
                _ = &mut *shutdown => return Ok(SessionEnd::Shutdown),
                msg = link.inbound.message() => match session::receive(msg)? {
                    Received::Tasks(tasks) => {
                        if let Some(end) = self.admit(session, link, tasks).await? {
                            return Ok(end);
                        }
                    }
                    Received::Ignored(other) => {
                        tracing::warn!("ignoring an unexpected message: {other:?}");
                    }
                    Received::Ended(end) => return Ok(end),
                },
                Some(first) = self.done_rx.recv() => {
                    let mut results: Vec<pb::TaskResult> = session.finished(first).into_iter().collect();
                    while let Ok(done) = self.done_rx.try_recv() {
                        results.extend(session.finished(done));
                    }
                    if !results.is_empty() {
                        let n = results.len();
                        if link.out.send(session::results_message(results)).await.is_err() {
                            return Ok(SessionEnd::stream_closed());
                        }
                        session.sent(n);
                    }
                }
                _ = heartbeat.tick() => {
                    if link.out.send(session::heartbeat_message()).await.is_err() {
                        return Ok(SessionEnd::stream_closed());
                    }
                }
            }
        }
    }

    /// Admits tasks in order: runs those it can, fetching contexts it lacks, and answers the
    /// others with an error. `Some` if the session ended meanwhile.
    async fn admit(
        &mut self,
        session: &mut Session,
        link: &mut Link,
        tasks: Vec<pb::Task>,
    ) -> Result<Option<SessionEnd>, WorkerError> {
        for task in tasks {
            let prepared = match self.state.admit(session, task) {
                Admission::Duplicate => continue,
                Admission::Ready(prepared) => prepared,
                Admission::NeedsContext(pending) => {
                    let request = pb::ContextRequest {
                        context_id: pending.context_id().to_string(),
                    };
                    let reply = link.client.get_context(request).await;
                    self.state.context_fetched(
                        session,
                        pending,
                        reply.map(tonic::Response::into_inner),
                    )
                }
            };
            match prepared {
                Prepared::Run(job) => self.pool.run(job)?,
                Prepared::Reject { task_id, why } => {
                    tracing::warn!(task_id, "cannot evaluate: {why}");
                    if link
                        .out
                        .send(session::rejection_message(task_id, why))
                        .await
                        .is_err()
                    {
                        return Ok(Some(SessionEnd::stream_closed()));
                    }
                }
            }
        }
        Ok(None)
    }

    /// Ends a session: its queued jobs are skipped from now on, its unfinished leases handed
    /// back, and the server is given time to close its side so the release is delivered.
    async fn close(&mut self, mut session: Session, link: Link) {
        self.pool.set_epoch(self.state.end(&session));
        let task_ids = session.release();
        let Link {
            out, mut inbound, ..
        } = link;
        if !task_ids.is_empty() {
            let n = task_ids.len() as u64;
            if out.send(session::release_message(task_ids)).await.is_ok() {
                self.state.released(n);
                tracing::info!("handed back {n} unfinished leases");
            }
        }
        // End the request stream and let the server close its side.
        drop(out);
        let _ = tokio::time::timeout(Duration::from_secs(2), async {
            while let Ok(Some(_)) = inbound.message().await {}
        })
        .await;
    }
}

fn endpoint(config: &WorkerConfig) -> Result<Endpoint, WorkerError> {
    let mut endpoint = Endpoint::from_shared(config.server.clone())
        .map_err(|e| WorkerError::config("server", format!("{}: {e}", config.server)))?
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
                .map_err(|e| WorkerError::config("tls_ca", format!("the TLS settings: {e}")))?;
        }
        (Some(_), false) => {
            return Err(WorkerError::config(
                "tls_ca",
                format!(
                    "given, but the server {} is not an https:// URL",
                    config.server
                ),
            ))
        }
        (None, true) => {
            return Err(WorkerError::config(
                "tls_ca",
                format!(
                    "missing: the server {} is https://, so the server's certificate \
                     authority is needed",
                    config.server
                ),
            ))
        }
        (None, false) => {}
    }
    Ok(endpoint)
}
