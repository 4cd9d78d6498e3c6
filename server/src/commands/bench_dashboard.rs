//! `bha-server bench dashboard`: what watching a run costs it. The same NEAT run (embedded
//! workers, fixed seed) is timed in rounds that alternate between no dashboard client and
//! `--clients` clients attached (each holds the live event stream open and reads it, as an open
//! page does, and fetches the state, the metrics and the best controller's pictures every
//! second); the with-clients rounds also hold one client that sends its request and never reads
//! a byte. The report gives the evaluations per second of both kinds of round (median), their
//! ratio, and the process's resident memory before and after each with-clients round: a client
//! that never reads must not make it grow.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context;
use bha_lab::experiment::CellId;
use bha_lab::input;
use bha_lab::run::designer::{AlgorithmKind, Designer};
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{plan_run, DesignerOptions, RunParams};
use bha_lab::run::progress::Progress;
use bha_lab::run::session::Session;
use bha_lab::run::watch::{RunWatch, SharedWatch, TrialStart, TrialState};
use bha_server::dashboard::{Board, DashboardSettings, RunInfo, TrialPlan};
use bha_sim::Profile;
use serde::Serialize;

use crate::cli::{BenchDashboardArgs, Format};
use crate::serve::{Served, Workers};

/// One timed round.
#[derive(Debug, Serialize)]
struct Round {
    clients: usize,
    evaluations_per_second: f64,
    seconds: f64,
    /// Resident memory (VmRSS) at the start and the end of the round, KiB.
    rss_start_kib: Option<u64>,
    rss_end_kib: Option<u64>,
    /// Bytes the reading clients received in the round.
    bytes_read: u64,
}

#[derive(Debug, Serialize)]
struct Report {
    generations: u32,
    population: usize,
    clients: usize,
    rounds: Vec<Round>,
    /// Median evaluations per second without clients and with them.
    without_clients: f64,
    with_clients: f64,
    /// with / without.
    ratio: f64,
    /// Largest RSS growth over one with-clients round (a client never read meanwhile), KiB.
    max_rss_growth_kib: Option<i64>,
}

/// The process's resident memory, KiB (Linux).
fn rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Sends `GET path` and returns the open stream.
fn request(addr: SocketAddr, path: &str) -> std::io::Result<TcpStream> {
    let mut s = TcpStream::connect(addr)?;
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )?;
    Ok(s)
}

/// A page left open: reads the event stream until `stop`, and fetches the state, the metrics
/// and the pictures every second. Returns the bytes read.
fn page_client(addr: SocketAddr, stop: Arc<AtomicBool>) -> u64 {
    let mut read = 0u64;
    let Ok(mut events) = request(addr, "/api/events") else {
        return 0;
    };
    let _ = events.set_read_timeout(Some(Duration::from_millis(200)));
    let mut buf = vec![0u8; 64 * 1024];
    let mut last_fetch = Instant::now() - Duration::from_secs(2);
    while !stop.load(Ordering::Relaxed) {
        match events.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => read += n as u64,
            Err(_) => {}
        }
        if last_fetch.elapsed() >= Duration::from_secs(1) {
            last_fetch = Instant::now();
            for path in ["/api/state", "/metrics", "/api/best.svg", "/api/cppn.svg"] {
                if let Ok(mut s) = request(addr, path) {
                    let mut body = Vec::new();
                    let _ = s.read_to_end(&mut body);
                    read += body.len() as u64;
                }
            }
        }
    }
    read
}

fn one_round(
    args: &BenchDashboardArgs,
    workers: &Workers,
    clients: usize,
    round: usize,
) -> anyhow::Result<Round> {
    let spec = args.morphology.clone();
    let morphology = input::load_morphology(&spec)
        .with_context(|| format!("--morphology {spec}"))?
        .morphology;
    let params = RunParams {
        algorithm: AlgorithmKind::Neat,
        seed: args.seed,
        generations: args.generations,
        population: Some(args.population),
        profile: Profile::Paper,
        environment: bha_sim::Environment::none(),
        options: DesignerOptions::default(),
    };
    let config = plan_run(
        &params,
        std::slice::from_ref(&spec),
        std::slice::from_ref(&morphology),
    )?;
    let dir: PathBuf = std::env::temp_dir().join(format!(
        "bha-bench-dashboard-{}-{round}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let designer = Designer::new(&config.designer, config.run.seed)?;
    let simulation = config.simulation.clone();
    let mut session = Session::create(
        RunDir::create(&dir)?,
        config,
        vec![morphology.clone()],
        designer,
    )?;
    let quiet = Progress::observed("bench", Arc::new(|_| {}));
    let served = Served::start(workers, &quiet)?;
    let label = "bench".to_string();
    let board = Arc::new(Board::new(
        RunInfo {
            command: "evolve".into(),
            name: label.clone(),
            algorithms: vec![AlgorithmKind::Neat],
            morphologies: vec![spec.clone()],
            profile: Profile::Paper,
            seed: args.seed,
            population: args.population,
        },
        vec![TrialPlan {
            label: label.clone(),
            cell: CellId::new(AlgorithmKind::Neat, morphology.name.as_str()),
            seed: args.seed,
            generations: args.generations,
            simulations_per_genome: 1,
            morphology: Arc::new(morphology),
        }],
    ));
    board.trial_started(
        &label,
        TrialStart {
            history: &[],
            total_generations: args.generations,
            best: None,
            state: TrialState::Running,
        },
    );
    let settings = DashboardSettings::parse("127.0.0.1:0", None)?;
    let addr = served.serve_dashboard(&settings, Arc::clone(&board), simulation, &|_| {})?;
    let stop = Arc::new(AtomicBool::new(false));
    let readers: Vec<_> = (0..clients)
        .map(|_| {
            let stop = Arc::clone(&stop);
            std::thread::spawn(move || page_client(addr, stop))
        })
        .collect();
    // The client that never reads (with-clients rounds only).
    let stalled = (clients > 0)
        .then(|| request(addr, "/api/events"))
        .transpose()?;
    let rss_start_kib = rss_kib();
    let progress = quiet.watched(label, Arc::clone(&board) as SharedWatch);
    let start = Instant::now();
    session.run(&served.evaluator, &progress)?;
    let seconds = start.elapsed().as_secs_f64();
    let rss_end_kib = rss_kib();
    stop.store(true, Ordering::Relaxed);
    let bytes_read = readers.into_iter().map(|h| h.join().unwrap_or(0)).sum();
    drop(stalled);
    served.shutdown();
    let _ = std::fs::remove_dir_all(&dir);
    let evaluations = f64::from(args.generations) * args.population as f64;
    Ok(Round {
        clients,
        evaluations_per_second: evaluations / seconds,
        seconds,
        rss_start_kib,
        rss_end_kib,
        bytes_read,
    })
}

pub fn run(args: BenchDashboardArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(args.generations >= 1, "--generations: at least 1");
    anyhow::ensure!(args.population >= 2, "--population: at least 2");
    anyhow::ensure!(args.rounds >= 1, "--rounds: at least 1");
    anyhow::ensure!(
        (1..=bha_server::dashboard::MAX_STREAMS - 1).contains(&args.clients),
        "--clients {}: between 1 and {} (the dashboard's cap on streams, one kept for the \
         client that never reads)",
        args.clients,
        bha_server::dashboard::MAX_STREAMS - 1
    );
    let workers = Workers {
        local: std::thread::available_parallelism().map_or(1, |n| n.get()),
        batch: bha_sim::World::batch_lanes(),
        listen: None,
        token: None,
        lease_timeout: None,
        tls: None,
    };
    let mut rounds = Vec::new();
    for r in 0..2 * args.rounds {
        let clients = if r % 2 == 0 { 0 } else { args.clients };
        let round = one_round(&args, &workers, clients, r)?;
        eprintln!(
            "round {}/{}: {clients} clients, {:.1} evals/s in {:.1} s",
            r + 1,
            2 * args.rounds,
            round.evaluations_per_second,
            round.seconds
        );
        rounds.push(round);
    }
    let rate = |with: bool| {
        median(
            rounds
                .iter()
                .filter(|r| (r.clients > 0) == with)
                .map(|r| r.evaluations_per_second)
                .collect(),
        )
    };
    let (without_clients, with_clients) = (rate(false), rate(true));
    let max_rss_growth_kib = rounds
        .iter()
        .filter(|r| r.clients > 0)
        .filter_map(|r| Some(r.rss_end_kib? as i64 - r.rss_start_kib? as i64))
        .max();
    let report = Report {
        generations: args.generations,
        population: args.population,
        clients: args.clients,
        rounds,
        without_clients,
        with_clients,
        ratio: with_clients / without_clients,
        max_rss_growth_kib,
    };
    match args.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&report)?),
        Format::Text => {
            println!(
                "dashboard: {} generations x {} genomes, rounds alternating 0 and {} clients \
                 (+1 that never reads)",
                report.generations, report.population, report.clients
            );
            println!(
                "  evals/s without clients {:.1}, with {:.1}: ratio {:.3}",
                report.without_clients, report.with_clients, report.ratio
            );
            if let Some(g) = report.max_rss_growth_kib {
                println!("  largest RSS growth over a with-clients round: {g} KiB");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
