//! `bha-worker`: dials a bha-server, pulls tasks, simulates, returns results.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use bha_process::shutdown_signal;
use bha_worker::{run_worker, WorkerConfig, WorkerError};
use clap::{CommandFactory, FromArgMatches, Parser};

/// Serve a bha-server: pull evaluation tasks, simulate them, send the results back.
#[derive(Debug, Parser)]
#[command(name = "bha-worker", version, about, long_about = None)]
struct Args {
    /// The server's URL, e.g. http://127.0.0.1:50051 (https://... with --tls-ca).
    #[arg(long, env = "BHA_SERVER")]
    server: String,
    /// The shared token the server expects.
    #[arg(long, env = "BHA_TOKEN", hide_env_values = true)]
    token: Option<String>,
    /// File holding the shared token on one line, instead of --token: keeps it off command
    /// lines and out of the environment (a batch job's way; chmod 600 it).
    #[arg(
        long,
        env = "BHA_TOKEN_FILE",
        value_name = "FILE",
        conflicts_with = "token"
    )]
    token_file: Option<PathBuf>,
    /// Evaluation threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Tasks each thread simulates at once, one per SIMD lane of the batch engine (default: 4
    /// where the CPU has AVX2, else 2; 1 = one at a time). Results are the same bits.
    #[arg(long)]
    batch: Option<usize>,
    /// Tasks held at once, running or queued here (default: twice threads × batch).
    #[arg(long)]
    capacity: Option<usize>,
    /// PEM file of the certificate authority that signed the server's certificate (TLS).
    #[arg(long)]
    tls_ca: Option<PathBuf>,
    /// Name the server's certificate must carry (default: the host of --server).
    #[arg(long)]
    tls_domain: Option<String>,
    /// Name shown in the server's logs and dashboard (default: HOST-PID, the host's name and
    /// this process's id, so that workers on several hosts, or several on one, tell apart).
    #[arg(long)]
    name: Option<String>,
}

fn main() -> ExitCode {
    // `-V` names the commit, `--version` the whole build (as `bha-server`'s).
    let version = bha_build_info::version_texts(
        env!("CARGO_PKG_VERSION"),
        bha_sim::ENGINE_VERSION,
        bha_sim::engine_isa(),
        bha_proto::PROTOCOL_VERSION,
    );
    let command = Args::command()
        .version(version.short)
        .long_version(version.long);
    let args = match Args::from_arg_matches(&command.get_matches()) {
        Ok(parsed) => parsed,
        Err(err) => err.exit(),
    };
    bha_process::init_logging();
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> anyhow::Result<()> {
    let threads_from = if args.threads.is_some() {
        "--threads"
    } else {
        "one per CPU this process may use"
    };
    let config = config(args)?;
    // What the CPU limit gave this worker: the default thread count follows the cgroup CPU
    // quota (a container's `cpus`, a Kubernetes limit), rounded down, at least 1, and the CPU
    // affinity (e.g. a Slurm allocation).
    let limit =
        bha_process::cpu_quota().map_or_else(|why| format!("unknown ({why})"), |q| q.to_string());
    tracing::info!(
        "starting: evaluation threads {} ({threads_from}), batch {}, capacity {}; CPU limit: {limit}",
        config.threads,
        config.batch,
        config.capacity
    );
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let summary = runtime
        .block_on(run_worker(config, async {
            shutdown_signal().await;
            tracing::info!("stopping: handing back unfinished leases");
        }))
        .map_err(flag_error)?;
    tracing::info!(
        results = summary.results_sent,
        sessions = summary.sessions,
        released = summary.released,
        "stopped"
    );
    Ok(())
}

/// A worker error on the command line: a setting is named by its flag.
fn flag_error(err: WorkerError) -> anyhow::Error {
    match err {
        WorkerError::Config { setting, problem } => {
            anyhow::anyhow!("--{}: {problem}", setting.replace('_', "-"))
        }
        other => other.into(),
    }
}

fn config(args: Args) -> anyhow::Result<WorkerConfig> {
    let mut config = WorkerConfig::new(args.server);
    if let Some(threads) = args.threads {
        anyhow::ensure!(threads >= 1, "--threads: must be at least 1, got {threads}");
        config.threads = threads;
    }
    if let Some(batch) = args.batch {
        anyhow::ensure!(batch >= 1, "--batch: must be at least 1, got {batch}");
        config.batch = batch;
    }
    config.capacity = WorkerConfig::default_capacity(config.threads, config.batch);
    if let Some(capacity) = args.capacity {
        anyhow::ensure!(
            capacity >= config.threads,
            "--capacity: must be at least the thread count {}, got {capacity}",
            config.threads
        );
        config.capacity = capacity;
    }
    config.token = match &args.token_file {
        Some(path) => Some(bha_process::read_token_file(path).context("--token-file")?),
        None => args.token.filter(|t| !t.is_empty()),
    };
    if let Some(path) = args.tls_ca {
        let pem = std::fs::read(&path)
            .with_context(|| format!("--tls-ca {}: cannot read the file", path.display()))?;
        config.tls_ca_pem = Some(pem);
    }
    config.tls_domain = args.tls_domain;
    config.name = args
        .name
        .unwrap_or_else(|| bha_process::default_process_name("bha-worker"));
    Ok(config)
}
