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

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use bha_proto::v1 as pb;
use bha_proto::v1::coordinator_client::CoordinatorClient;
use bha_tests::rogue::{channel, evaluated, hello};
use bha_tests::{
    binary, run_result, short_run_args, start_server, start_worker, summary, Proc, TIMEOUT, TOKEN,
};
use bha_worker::client::TokenInterceptor;
use prost::Message;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;

/// The server's message limit (`CoordinatorConfig::embedded`, what `bha-server` uses).
const MAX_MESSAGE: usize = 16 << 20;
/// Lease timeout of the flooded server.
const LEASE_MS: u64 = 1_500;
/// How much the server's RSS may grow over its idle size, whatever the volume of the flood: one
/// message being read and its decoded form (a message of the smallest results decodes to about
/// seven times its size, and the vector holding them grows by doubling), plus the allocator's
/// slack.
const RSS_BOUND_KIB: u64 = (24 * MAX_MESSAGE / 1024) as u64;

/// What the flood sent.
#[derive(Debug, Default)]
struct Flooded {
    streams: u64,
    messages: u64,
    bytes: u64,
    leases: u64,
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

/// Floods the server at `addr` until `stop`. Each stream sends, as fast as the connection
/// takes them, wrong results for the tasks just leased and largest messages of garbage,
/// alternately, and after 40 messages one over the limit, which ends the stream; then the next
/// stream starts.
async fn flood(addr: SocketAddr, stop: Arc<AtomicBool>) -> Flooded {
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
        for n in 0..=40u64 {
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
            let message = if n == 40 {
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
    let tmp = tempfile::tempdir().unwrap();
    let reference_dir = tmp.path().join("reference");
    let reference = tokio::task::spawn_blocking(move || {
        let mut args = short_run_args(&reference_dir);
        args.extend(["--local-workers".into(), "1".into()]);
        Proc::spawn("reference", &binary("bha-server"), &args).wait_success(TIMEOUT);
        run_result(&reference_dir)
    })
    .await
    .unwrap();

    let out = tmp.path().join("flooded");
    let mut args = short_run_args(&out);
    args.extend(["--local-workers".into(), "0".into()]);
    let (server, addr) = start_server(&args, LEASE_MS);
    let pid = server.pid();
    let idle = rss_kib(pid).expect("the server's VmRSS");
    let stop = Arc::new(AtomicBool::new(false));
    let flooder = tokio::spawn(flood(addr, Arc::clone(&stop)));
    let sampler = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            let mut peak = 0;
            while !stop.load(Ordering::Relaxed) {
                peak = rss_kib(pid).map_or(peak, |r| r.max(peak));
                std::thread::sleep(Duration::from_millis(20));
            }
            peak
        })
    };
    let honest = [
        start_worker("honest-1", addr, 1),
        start_worker("honest-2", addr, 1),
    ];
    let (server, stdout) = tokio::task::spawn_blocking(move || {
        let mut server = server;
        let stdout = server.wait_success(TIMEOUT);
        (server, stdout)
    })
    .await
    .unwrap();
    stop.store(true, Ordering::Relaxed);
    let sent = flooder.await.unwrap();
    let peak = sampler.join().unwrap();
    drop(honest);
    eprintln!(
        "flood: {} streams, {} messages, {:.1} MiB sent, {} leases taken; server RSS idle {idle} \
         KiB, peak {peak} KiB (+{} KiB)",
        sent.streams,
        sent.messages,
        sent.bytes as f64 / f64::from(1 << 20),
        sent.leases,
        peak.saturating_sub(idle)
    );

    let s = summary(&stdout);
    assert_eq!(s["evaluations"], 100, "{s}");
    assert_eq!(s["failed"], 0, "no task failed because of the flood: {s}");
    assert_eq!(run_result(&out), reference, "the flood changed the run");
    assert!(sent.leases > 0, "the flooding worker was leased tasks");
    assert!(
        sent.messages > 8,
        "the flood sent {} messages",
        sent.messages
    );
    assert!(
        peak <= idle + RSS_BOUND_KIB,
        "server memory grew by {} KiB under the flood (bound {RSS_BOUND_KIB} KiB)",
        peak - idle
    );
    let log = server.stderr_text();
    assert!(
        log.lines().count() < 20_000,
        "the flood flooded the server's log ({} lines)",
        log.lines().count()
    );
}
