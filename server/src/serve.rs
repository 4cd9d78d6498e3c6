//! Serving evaluations: the worker flags validated into [`Workers`], and [`Served`], a running
//! coordinator on its own async runtime that runs see as their [`bha_lab::Evaluator`]. Shared
//! by every command that evaluates (`evolve`, `experiment`).

use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{bail, Context};
use bha_lab::run::progress::Progress;
use bha_process::shutdown_signal;
use bha_server::coordinator::{Coordinator, CoordinatorConfig, CoordinatorEvaluator, TlsIdentity};
use bha_server::dashboard::{self, Board, DashboardSettings};

use crate::cli::WorkerArgs;

/// The largest `--batch`: tasks an embedded worker holds at once.
pub const MAX_BATCH: usize = 64;

/// Where evaluations run.
#[derive(Clone, Debug)]
pub struct Workers {
    /// Embedded local worker threads.
    pub local: usize,
    /// Tasks each embedded worker simulates at once.
    pub batch: usize,
    /// Address to accept remote workers on.
    pub listen: Option<SocketAddr>,
    /// Token remote workers must present.
    pub token: Option<String>,
    /// How long a remote worker may hold a task before it is re-dispatched.
    pub lease_timeout: Option<Duration>,
    /// Serve TLS with this certificate and key.
    pub tls: Option<TlsIdentity>,
}

impl Workers {
    /// Validates the worker flags: every check happens before anything starts.
    pub fn from_args(args: &WorkerArgs) -> anyhow::Result<Workers> {
        let listen = match &args.listen {
            None => None,
            Some(text) => Some(
                text.to_socket_addrs()
                    .ok()
                    .and_then(|mut a| a.next())
                    .with_context(|| {
                        format!("--listen {text}: not an address like 0.0.0.0:50051 or 127.0.0.1:0")
                    })?,
            ),
        };
        let token = match &args.token_file {
            Some(path) => Some(bha_process::read_token_file(path).context("--token-file")?),
            None => args.token.clone(),
        };
        if listen.is_some() {
            match &token {
                None => {
                    bail!(
                        "--listen needs --token or --token-file (or BHA_TOKEN, BHA_TOKEN_FILE): \
                         remote workers must authenticate"
                    )
                }
                Some(t) if t.trim().is_empty() => bail!("--token: the token is empty"),
                Some(_) => {}
            }
        }
        let local = args.local_workers.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        });
        if local == 0 && listen.is_none() {
            bail!("--local-workers 0 leaves no worker: add --listen ADDR --token T for remote workers");
        }
        let batch = args.batch.unwrap_or_else(bha_sim::World::batch_lanes);
        if !(1..=MAX_BATCH).contains(&batch) {
            bail!("--batch {batch}: must be in 1..={MAX_BATCH} (tasks simulated at once)");
        }
        if args.lease_timeout_ms == Some(0) {
            bail!("--lease-timeout-ms 0: a lease must last at least 1 ms");
        }
        let tls = match (&args.tls_cert, &args.tls_key) {
            (Some(cert), Some(key)) => Some(TlsIdentity::from_files(cert, key)?),
            _ => None,
        };
        Ok(Workers {
            local,
            batch,
            listen,
            token,
            lease_timeout: args.lease_timeout_ms.map(Duration::from_millis),
            tls,
        })
    }
}

/// A running coordinator (embedded workers, and a gRPC endpoint with `--listen`) on its own
/// async runtime, seen by runs as an evaluator; SIGINT/SIGTERM interrupt it.
pub struct Served {
    runtime: tokio::runtime::Runtime,
    coordinator: Arc<Coordinator>,
    /// What runs evaluate with.
    pub evaluator: CoordinatorEvaluator,
}

impl Served {
    /// Starts the coordinator for `workers`, and says where it listens.
    pub fn start(workers: &Workers, progress: &Progress) -> anyhow::Result<Self> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .build()
            .context("start the async runtime")?;
        let mut config = CoordinatorConfig {
            listen: workers.listen,
            token: workers.token.clone(),
            tls: workers.tls.clone(),
            local_workers: workers.local,
            local_batch: workers.batch,
            ..CoordinatorConfig::embedded()
        };
        if let Some(t) = workers.lease_timeout {
            config.scheduler.lease_timeout = t;
        }
        let coordinator = Arc::new(
            runtime
                .block_on(Coordinator::start(config))
                .context("start the coordinator")?,
        );
        if let Some(addr) = coordinator.local_addr() {
            let tls = if workers.tls.is_some() { " (TLS)" } else { "" };
            progress.message(&format!("listening on {addr}{tls}"));
        }
        let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
        runtime.spawn(async move {
            shutdown_signal().await;
            stop_tx.send_replace(true);
        });
        let evaluator =
            CoordinatorEvaluator::new(Arc::clone(&coordinator), runtime.handle().clone(), stop_rx);
        Ok(Served {
            runtime,
            coordinator,
            evaluator,
        })
    }

    /// Serves the dashboard of `board` beside the coordinator (until it stops), and says where.
    pub fn serve_dashboard(
        &self,
        settings: &DashboardSettings,
        board: Arc<Board>,
        simulation: bha_sim::SimSettings,
        progress: &dyn Fn(&str),
    ) -> anyhow::Result<SocketAddr> {
        let addr = dashboard::serve(
            self.runtime.handle(),
            settings,
            board,
            self.coordinator.telemetry(),
            simulation,
        )?;
        progress(&format!("dashboard on http://{addr}/"));
        Ok(addr)
    }

    /// Says goodbye to every worker and stops the server.
    pub fn shutdown(self) {
        let Served {
            runtime,
            coordinator,
            evaluator,
        } = self;
        drop(evaluator);
        match Arc::try_unwrap(coordinator) {
            Ok(coordinator) => runtime.block_on(coordinator.shutdown()),
            // Someone still holds it: dropping the runtime stops its tasks all the same.
            Err(_) => tracing::warn!("the coordinator is still in use at shutdown"),
        }
    }
}
