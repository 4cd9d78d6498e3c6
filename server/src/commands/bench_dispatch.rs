//! `bha-server bench dispatch`: coordinator throughput. A coordinator listens on loopback with
//! no embedded workers; `--workers` real `bha-worker` processes (one evaluation thread each,
//! found beside this executable or given by `--worker-bin`) dial it over gRPC; a probe context
//! makes each evaluation trivial, so what is timed is the dispatch machinery: scheduling,
//! leases, encoding, the stream, the worker's pool and the results path. With `--eval-ms T`
//! every evaluation waits T ms instead (a timed probe): the ideal throughput is then
//! workers / T, and the report says which fraction of it one coordinator reaches.

use std::net::SocketAddr;
use std::path::Path;
use std::process::ExitCode;
use std::process::Stdio;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context;

use super::cpu_time::process_cpu_seconds;
use bha_eval::{EvalContext, TaskGenome};
use bha_evo::Evaluation;
use bha_server::coordinator::{Coordinator, CoordinatorConfig};
use serde::Serialize;

use crate::cli::{BenchDispatchArgs, Format};

/// Genomes per generation in the latency measurement (the paper's population).
const GENERATION_SIZE: usize = 50;
/// Generations timed in the latency measurement.
const GENERATIONS: usize = 40;
/// Tasks each worker holds at once.
const WORKER_CAPACITY: usize = 64;
/// Tasks dispatched without `--tasks`.
const DEFAULT_TASKS: usize = 20_000;
/// Tasks per worker dispatched with `--eval-ms` and without `--tasks` (2 s of ideal work at
/// 5 ms per evaluation).
const DEFAULT_TASKS_PER_WORKER_TIMED: usize = 400;
/// The longest `--eval-ms` (the wire's limit of a timed probe).
const MAX_EVAL_MS: f64 = bha_proto::convert::MAX_PROBE_WAIT_US as f64 / 1e3;

#[derive(Debug, Serialize)]
struct Report {
    workers: usize,
    tasks: usize,
    seconds: f64,
    tasks_per_second: f64,
    /// Wall time per task: 1 / throughput, in µs.
    overhead_us_per_task: f64,
    /// CPU time of the whole process (server and workers) per task, in µs, where measurable.
    cpu_us_per_task: Option<f64>,
    /// CPU time of the coordinator alone (this process) per task, in µs, where measurable:
    /// 1e6 / this is how many tasks per second one core of coordinator can dispatch.
    server_cpu_us_per_task: Option<f64>,
    /// Mean wall time of one 50-genome generation, in ms.
    ms_per_generation_of_50: f64,
    /// The wait of each evaluation, in ms (0: none).
    eval_ms: f64,
    /// With a wait: workers / eval time, the throughput of a dispatcher that costs nothing.
    ideal_tasks_per_second: Option<f64>,
    /// With a wait: tasks_per_second / ideal_tasks_per_second.
    efficiency: Option<f64>,
    /// With a wait: the mean wait the workers measured, in ms (the nominal wait plus the
    /// operating system's sleep overrun).
    measured_eval_ms: Option<f64>,
    /// With a wait: the workers' busy time (the measured waits) over workers x wall time, the
    /// fraction of the workers the coordinator kept busy whatever the sleeps overran.
    utilisation: Option<f64>,
}

pub fn run(args: BenchDispatchArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(args.workers >= 1, "--workers: must be at least 1");
    anyhow::ensure!(
        args.eval_ms.is_finite() && (0.0..=MAX_EVAL_MS).contains(&args.eval_ms),
        "--eval-ms {}: must be between 0 and {MAX_EVAL_MS}",
        args.eval_ms
    );
    let wait_us = (args.eval_ms * 1e3).round() as u64;
    let tasks = args.tasks.unwrap_or(if wait_us > 0 {
        DEFAULT_TASKS_PER_WORKER_TIMED * args.workers
    } else {
        DEFAULT_TASKS
    });
    anyhow::ensure!(tasks >= 1, "--tasks: must be at least 1");
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let worker_bin = match args.worker_bin {
        Some(path) => path,
        None => std::env::current_exe()
            .context("locate this executable")?
            .with_file_name(format!("bha-worker{}", std::env::consts::EXE_SUFFIX)),
    };
    anyhow::ensure!(
        worker_bin.is_file(),
        "--worker-bin {}: no bha-worker executable there (build it with `cargo build --release \
         -p bha-worker`, or point --worker-bin at it)",
        worker_bin.display()
    );
    let report = runtime.block_on(measure(&worker_bin, args.workers, tasks, wait_us))?;
    match args.format {
        Format::Json => println!("{}", serde_json::to_string(&report)?),
        Format::Text => {
            println!(
                "dispatch: {} tasks over {} workers in {:.3} s",
                report.tasks, report.workers, report.seconds
            );
            println!("  tasks per second:      {:.0}", report.tasks_per_second);
            if let (Some(ideal), Some(efficiency)) =
                (report.ideal_tasks_per_second, report.efficiency)
            {
                println!(
                    "  of the ideal:          {:.1} % ({ideal:.0}/s = {} workers / {} ms)",
                    efficiency * 100.0,
                    report.workers,
                    report.eval_ms
                );
            }
            if let (Some(measured), Some(utilisation)) =
                (report.measured_eval_ms, report.utilisation)
            {
                println!(
                    "  workers busy:          {:.1} % (waits measured at {measured:.3} ms)",
                    utilisation * 100.0
                );
            }
            println!(
                "  overhead per task:     {:.2} µs (wall)",
                report.overhead_us_per_task
            );
            if let Some(cpu) = report.cpu_us_per_task {
                println!("  CPU per task:          {cpu:.2} µs (server + workers)");
            }
            if let Some(cpu) = report.server_cpu_us_per_task {
                println!("  server CPU per task:   {cpu:.2} µs");
            }
            println!(
                "  50-genome generation:  {:.3} ms",
                report.ms_per_generation_of_50
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

async fn measure(
    worker_bin: &Path,
    workers: usize,
    tasks: usize,
    wait_us: u64,
) -> anyhow::Result<Report> {
    let config = CoordinatorConfig {
        listen: Some(SocketAddr::from(([127, 0, 0, 1], 0))),
        local_workers: 0,
        ..CoordinatorConfig::embedded()
    };
    let coordinator = Coordinator::start(config).await?;
    let addr = coordinator
        .local_addr()
        .context("the coordinator has no address")?;
    let mut children = Vec::with_capacity(workers);
    for i in 0..workers {
        let child = tokio::process::Command::new(worker_bin)
            .args(["--server", &format!("http://{addr}")])
            .args(["--threads", "1", "--capacity", &WORKER_CAPACITY.to_string()])
            .args(["--name", &format!("bench-{i}")])
            .env("RUST_LOG", "warn")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .kill_on_drop(true)
            .spawn()
            .with_context(|| format!("start {}", worker_bin.display()))?;
        children.push(child);
    }
    let pids: Vec<u32> = children.iter().filter_map(|c| c.id()).collect();
    let deadline = Instant::now() + Duration::from_secs(60);
    while coordinator.connected_workers() < workers {
        anyhow::ensure!(
            Instant::now() < deadline,
            "{} of {workers} workers connected within 60 s",
            coordinator.connected_workers()
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let context = Arc::new(match wait_us {
        0 => EvalContext::Probe,
        wait_us => EvalContext::TimedProbe { wait_us },
    });
    let genomes =
        |n: usize| -> Vec<TaskGenome> { (0..n).map(|i| TaskGenome::Ga(vec![i as f64])).collect() };
    // Warm up: connections, context fetch, allocations.
    coordinator
        .evaluate_generation(Arc::clone(&context), genomes(workers * WORKER_CAPACITY))
        .await?;

    let cpu0 = cpu_seconds(&pids);
    let server_cpu0 = process_cpu_seconds("self");
    let t0 = Instant::now();
    let outcomes = coordinator
        .evaluate_generation(Arc::clone(&context), genomes(tasks))
        .await?;
    let seconds = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds(&pids).zip(cpu0).map(|(b, a)| b - a);
    let server_cpu = process_cpu_seconds("self")
        .zip(server_cpu0)
        .map(|(b, a)| b - a);
    let busy_us: u64 = outcomes.iter().map(|o| o.timings.simulate_us).sum();
    for (i, o) in outcomes.iter().enumerate() {
        anyhow::ensure!(
            o.evaluation == Evaluation::Fitness(i as f64),
            "task {i} came back wrong: {:?}",
            o.evaluation
        );
    }

    let t1 = Instant::now();
    for _ in 0..GENERATIONS {
        coordinator
            .evaluate_generation(Arc::clone(&context), genomes(GENERATION_SIZE))
            .await?;
    }
    let ms_per_generation_of_50 = t1.elapsed().as_secs_f64() * 1e3 / GENERATIONS as f64;

    coordinator.shutdown().await;
    for mut child in children {
        let _ = child.kill().await;
    }
    let tasks_per_second = tasks as f64 / seconds;
    let eval_ms = wait_us as f64 / 1e3;
    let ideal_tasks_per_second = (wait_us > 0).then(|| workers as f64 * 1e6 / wait_us as f64);
    Ok(Report {
        workers,
        tasks,
        seconds,
        tasks_per_second,
        overhead_us_per_task: seconds * 1e6 / tasks as f64,
        cpu_us_per_task: cpu.map(|c| c * 1e6 / tasks as f64),
        server_cpu_us_per_task: server_cpu.map(|c| c * 1e6 / tasks as f64),
        ms_per_generation_of_50,
        eval_ms,
        ideal_tasks_per_second,
        efficiency: ideal_tasks_per_second.map(|ideal| tasks_per_second / ideal),
        measured_eval_ms: (wait_us > 0).then(|| busy_us as f64 / 1e3 / tasks as f64),
        utilisation: (wait_us > 0).then(|| busy_us as f64 / 1e6 / (workers as f64 * seconds)),
    })
}

/// User plus system CPU time of this process and of the worker processes `pids`, from
/// `/proc/PID/stat` (Linux; `None` elsewhere).
fn cpu_seconds(pids: &[u32]) -> Option<f64> {
    let mut total = process_cpu_seconds("self")?;
    for pid in pids {
        total += process_cpu_seconds(&pid.to_string())?;
    }
    Some(total)
}
