//! Flood: a worker with the token that sends, as fast as it can, the largest messages the server
//! accepts — full of garbage (results for tasks that do not exist, one huge string) or of
//! detectably wrong results for the tasks it was leased (a fitness that is not the mean of its
//! entries, a non-finite one, the wrong number of entries, a fitness and a failure at once, no
//! outcome) — and, to end each of its streams, one message over the limit. Two honest workers
//! run the short run meanwhile.
//!
//! * It loses only its own leases: the run finishes with every genome evaluated, bit-identical to
//!   the fault-free run on one embedded worker (no task fails because of it).
//! * The server's memory stays bounded: its VmRSS never grows by more than a bound set by the
//!   message size limit, however many gigabytes the flood sends (the figures are printed on
//!   stderr).
//!
//! What no server can catch without evaluating twice is a plausible lie (a made-up fitness that
//! is the mean of made-up entries): authorised workers are trusted with that (DESIGN.md).
//!
//! The short form (the default, for CI) floods the short run from one connection; `BHA_FLOOD=long`
//! floods a run four times as long from two connections at once, with streams twice as long.
//! Both print their figures (streams, messages, volume, leases lost, RSS) on stderr
//! (`--nocapture`).

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use bha_proto::v1 as pb;
use bha_proto::v1::coordinator_client::CoordinatorClient;
use bha_tests::rogue::{channel, evaluated, hello};
use bha_tests::{
    binary, run_args, run_result, start_server, start_worker, summary, Proc, TIMEOUT, TOKEN,
};
use bha_worker::client::TokenInterceptor;
use prost::Message;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;

/// The server's message limit (`CoordinatorConfig::embedded`, what `bha-server` uses).
const MAX_MESSAGE: usize = 16 << 20;
/// Lease timeout of the flooded server.
const LEASE_MS: u64 = 1_500;
/// How much the server's RSS may grow over its idle size per flooding connection, whatever the
/// volume of the flood: one message being read and its decoded form (a message of the smallest
/// results decodes to about seven times its size, and the vector holding them grows by
/// doubling), plus the allocator's slack.
const RSS_BOUND_PER_CONNECTION_KIB: u64 = (24 * MAX_MESSAGE / 1024) as u64;
/// Most lines the server may log per message it receives: the problems of one batch that are
/// logged one by one (16), the line counting the others, and the end of a stream.
const LOG_LINES_PER_MESSAGE: u64 = 20;
/// Lines the server logs whatever the flood (start-up, the run's progress, shutdown).
const LOG_LINES_OF_THE_RUN: u64 = 1_000;

/// The sizes of one flood.
#[derive(Clone, Copy, Debug)]
struct Plan {
    /// Generations of the run the flood runs beside.
    generations: u32,
    /// Genomes per generation.
    population: u32,
    /// Flooding connections at once, each opening one stream after another.
    connections: usize,
    /// Messages of one stream before the oversize one that ends it.
    per_stream: u64,
    /// How long each of the two runs may take.
    timeout: Duration,
}

/// The short run ([`bha_tests::short_run_args`]) and one flooding connection.
const SHORT: Plan = Plan {
    generations: 5,
    population: 20,
    connections: 1,
    per_stream: 40,
    timeout: TIMEOUT,
};

/// Four times the run, from two connections at once: on two cores the flood takes most of the
/// CPU, so the run takes minutes.
const LONG: Plan = Plan {
    generations: 20,
    population: 20,
    connections: 2,
    per_stream: 80,
    timeout: Duration::from_secs(1_800),
};

fn plan() -> Plan {
    match std::env::var("BHA_FLOOD").as_deref() {
        Ok("long") => LONG,
        _ => SHORT,
    }
}

/// What the flood sent.
#[derive(Debug, Default)]
struct Flooded {
    streams: u64,
    messages: u64,
    bytes: u64,
    /// Tasks leased to the flooder; it returns none of them correctly, so it loses every one.
    leases: u64,
}

impl Flooded {
    fn add(&mut self, other: &Flooded) {
        self.streams += other.streams;
        self.messages += other.messages;
        self.bytes += other.bytes;
        self.leases += other.leases;
    }
}

/// A detectably wrong result for `task`, one of six kinds.
fn wrong_result(task: u64, kind: usize) -> pb::TaskResult {
    match kind % 6 {
        // 0.5 is not the mean of one entry of 0.
        0 => evaluated(task, Some(0.5), "", 1),
        1 => evaluated(task, Some(f64::NAN), "", 1),
        // The context of the short run has one morphology.
        2 => evaluated(task, Some(0.0), "", 5),
        3 => evaluated(task, Some(0.0), "and a failure", 1),
        4 => pb::TaskResult {
            task_id: task,
            outcome: None,
            timings: None,
        },
        _ => {
            let mut r = evaluated(task, Some(0.0), "", 1);
            if let Some(pb::task_result::Outcome::Evaluated(e)) = &mut r.outcome {
                e.morphologies[0].diverged = true;
            }
            r
        }
    }
}

fn results(results: Vec<pb::TaskResult>) -> pb::WorkerMessage {
    pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Results(pb::ResultBatch {
            results,
        })),
    }
}

/// A message just under `limit` bytes: wrong results for `tasks`, then garbage — a million
/// results for tasks that do not exist (`round` even) or one result with a huge string.
fn largest(tasks: &[u64], round: u64, limit: usize) -> pb::WorkerMessage {
    let mut batch: Vec<pb::TaskResult> = tasks
        .iter()
        .enumerate()
        .map(|(i, &t)| wrong_result(t, i + round as usize))
        .collect();
    let used = results(batch.clone()).encoded_len();
    let room = limit.saturating_sub(used + 64);
    if round.is_multiple_of(2) {
        let one = pb::TaskResult {
            task_id: u64::MAX,
            outcome: Some(pb::task_result::Outcome::Error(String::new())),
            timings: None,
        };
        let each = one.encoded_len() + 1;
        batch.extend((0..room / (each + 1)).map(|i| pb::TaskResult {
            task_id: u64::MAX - i as u64,
            ..one.clone()
        }));
    } else {
        batch.push(pb::TaskResult {
            task_id: u64::MAX,
            outcome: Some(pb::task_result::Outcome::Error("x".repeat(room))),
            timings: None,
        });
    }
    let message = results(batch);
    assert!(message.encoded_len() <= limit, "the garbage fits the limit");
    message
}

/// Floods the server at `addr` from one connection until `stop`. Each stream sends, as fast as
/// the connection takes them, wrong results for the tasks just leased and largest messages of
/// garbage, alternately, and after `per_stream` messages one over the limit, which ends the
/// stream; then the next stream starts.
async fn flood(addr: SocketAddr, per_stream: u64, stop: Arc<AtomicBool>) -> Flooded {
    let channel = channel(addr).await;
    let mut sent = Flooded::default();
    let mut round = 0u64;
    while !stop.load(Ordering::Relaxed) {
        let interceptor = TokenInterceptor::new(Some(TOKEN)).unwrap();
        let mut client = CoordinatorClient::with_interceptor(channel.clone(), interceptor)
            .max_encoding_message_size(4 * MAX_MESSAGE)
            .max_decoding_message_size(4 * MAX_MESSAGE);
        let (out, rx) = mpsc::channel(2);
        if out.send(hello(4)).await.is_err() {
            continue;
        }
        let Ok(response) = client.work(ReceiverStream::new(rx)).await else {
            continue;
        };
        sent.streams += 1;
        let mut inbound = response.into_inner();
        for n in 0..=per_stream {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            round += 1;
            let mut tasks = Vec::new();
            while let Ok(Ok(Some(m))) =
                tokio::time::timeout(Duration::from_millis(20), inbound.message()).await
            {
                if let Some(pb::server_message::Kind::Tasks(b)) = m.kind {
                    tasks.extend(b.tasks.into_iter().map(|t| t.task_id));
                }
            }
            sent.leases += tasks.len() as u64;
            let message = if n == per_stream {
                largest(&tasks, round, MAX_MESSAGE + (1 << 20))
            } else if n % 2 == 0 {
                results(
                    tasks
                        .iter()
                        .enumerate()
                        .map(|(i, &t)| wrong_result(t, i + round as usize))
                        .collect(),
                )
            } else {
                largest(&tasks, round, MAX_MESSAGE - 1024)
            };
            let len = message.encoded_len() as u64;
            if out.send(message).await.is_err() {
                break;
            }
            sent.messages += 1;
            sent.bytes += len;
        }
        // The oversize message ends the stream.
        let _ = tokio::time::timeout(Duration::from_secs(5), async {
            while let Ok(Some(_)) = inbound.message().await {}
        })
        .await;
    }
    sent
}

/// VmRSS of process `pid`, in KiB.
fn rss_kib(pid: u32) -> Option<u64> {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()?
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_flooding_worker_loses_only_its_own_leases() {
    let plan = plan();
    let tmp = tempfile::tempdir().unwrap();
    let reference_dir = tmp.path().join("reference");
    let reference = tokio::task::spawn_blocking(move || {
        let mut args = run_args(&reference_dir, plan.generations, plan.population);
        args.extend(["--local-workers".into(), "1".into()]);
        Proc::spawn("reference", &binary("bha-server"), &args).wait_success(plan.timeout);
        run_result(&reference_dir)
    })
    .await
    .unwrap();

    let out = tmp.path().join("flooded");
    let mut args = run_args(&out, plan.generations, plan.population);
    args.extend(["--local-workers".into(), "0".into()]);
    let (server, addr) = start_server(&args, LEASE_MS);
    let pid = server.pid();
    let idle = rss_kib(pid).expect("the server's VmRSS");
    let stop = Arc::new(AtomicBool::new(false));
    let flooders: Vec<_> = (0..plan.connections)
        .map(|_| tokio::spawn(flood(addr, plan.per_stream, Arc::clone(&stop))))
        .collect();
    // The server's VmRSS, sampled until it exits: the peak, and the last sample (the end).
    let sampler = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            let (mut peak, mut last) = (idle, idle);
            while !stop.load(Ordering::Relaxed) {
                if let Some(r) = rss_kib(pid) {
                    peak = peak.max(r);
                    last = r;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            (peak, last)
        })
    };
    let honest = [
        start_worker("honest-1", addr, 1),
        start_worker("honest-2", addr, 1),
    ];
    let (server, stdout) = tokio::task::spawn_blocking(move || {
        let mut server = server;
        let stdout = server.wait_success(plan.timeout);
        (server, stdout)
    })
    .await
    .unwrap();
    stop.store(true, Ordering::Relaxed);
    let mut sent = Flooded::default();
    for flooder in flooders {
        sent.add(&flooder.await.unwrap());
    }
    let (peak, end) = sampler.join().unwrap();
    drop(honest);
    let bound = plan.connections as u64 * RSS_BOUND_PER_CONNECTION_KIB;
    let unchanged = run_result(&out) == reference;
    let log_lines = server.stderr_text().lines().count() as u64;
    eprintln!(
        "flood: {} connections, {} streams, {} messages, {:.2} GiB sent, {} leases taken and \
         lost by the flooder; {} log lines; server RSS idle {idle} KiB, peak {peak} KiB (+{} \
         KiB, bound +{bound} KiB), end {end} KiB; run ({} generations × {}) unchanged: {}",
        plan.connections,
        sent.streams,
        sent.messages,
        sent.bytes as f64 / f64::from(1 << 30),
        sent.leases,
        log_lines,
        peak.saturating_sub(idle),
        plan.generations,
        plan.population,
        if unchanged { "yes" } else { "no" },
    );

    let s = summary(&stdout);
    assert_eq!(
        s["evaluations"],
        u64::from(plan.generations * plan.population),
        "{s}"
    );
    assert_eq!(s["failed"], 0, "no task failed because of the flood: {s}");
    assert!(unchanged, "the flood changed the run");
    assert!(sent.leases > 0, "the flooding worker was leased tasks");
    assert!(
        sent.messages > 8,
        "the flood sent {} messages",
        sent.messages
    );
    assert!(
        peak <= idle + bound,
        "server memory grew by {} KiB under the flood (bound {bound} KiB)",
        peak - idle
    );
    assert!(
        log_lines <= LOG_LINES_PER_MESSAGE * sent.messages + LOG_LINES_OF_THE_RUN,
        "the flood flooded the server's log ({log_lines} lines for {} messages)",
        sent.messages
    );
}
