//! Security: workers with a wrong or missing token are refused and the refusal is logged; an
//! oversize, undecodable or malformed message is rejected without harming the run: the
//! generation in progress still ends with every correct result.
//!
//! The coordinator runs in this process (its log is captured); the refused workers are real
//! `bha-worker` processes, the misbehaving ones raw gRPC clients.

use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use bha_eval::{EvalContext, TaskGenome, TaskOutcome};
use bha_evo::Evaluation;
use bha_proto::v1 as pb;
use bha_proto::v1::coordinator_client::CoordinatorClient;
use bha_server::coordinator::{Coordinator, CoordinatorConfig};
use bha_tests::rogue::{channel, evaluated, hello, Rogue};
use bha_worker::client::TokenInterceptor;
use bha_worker::{run_worker, WorkerConfig};
use prost::Message;

const TOKEN: &str = "open-sesame";
/// Generous bound on anything that should take well under a second.
const HANG: Duration = Duration::from_secs(60);

// ---------------------------------------------------------------------------------------------
// Helpers

/// Everything the coordinator logs in this test binary.
fn log() -> &'static Arc<Mutex<Vec<u8>>> {
    static LOG: OnceLock<Arc<Mutex<Vec<u8>>>> = OnceLock::new();
    LOG.get_or_init(|| {
        let buf = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&buf);
        let subscriber = tracing_subscriber::fmt()
            .with_ansi(false)
            .with_max_level(tracing::Level::INFO)
            .with_writer(move || LogSink(Arc::clone(&sink)))
            .finish();
        tracing::subscriber::set_global_default(subscriber).expect("one global subscriber");
        buf
    })
}

struct LogSink(Arc<Mutex<Vec<u8>>>);

impl Write for LogSink {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn logged(needle: &str) -> bool {
    String::from_utf8_lossy(&log().lock().unwrap()).contains(needle)
}

async fn coordinator(local_workers: usize, max_message_bytes: usize) -> Coordinator {
    log();
    Coordinator::start(CoordinatorConfig {
        listen: Some(SocketAddr::from(([127, 0, 0, 1], 0))),
        token: Some(TOKEN.into()),
        local_workers,
        max_message_bytes,
        ..CoordinatorConfig::embedded()
    })
    .await
    .unwrap()
}

fn genomes(n: usize) -> Vec<TaskGenome> {
    (0..n)
        .map(|i| TaskGenome::Ga(vec![i as f64, 1.0]))
        .collect()
}

fn assert_all_correct(outcomes: &[TaskOutcome]) {
    for (i, o) in outcomes.iter().enumerate() {
        assert_eq!(
            o.evaluation,
            Evaluation::Fitness((i as f64 + 1.0) / 2.0),
            "genome {i}"
        );
    }
}

/// After refused connections: nobody is connected, the embedded workers still evaluate a
/// generation correctly; then stops the coordinator.
async fn assert_unharmed_then_stop(c: Coordinator) {
    assert_eq!(c.connected_workers(), 0);
    let outcomes = c
        .evaluate_generation(Arc::new(EvalContext::Probe), genomes(10))
        .await
        .unwrap();
    assert_all_correct(&outcomes);
    c.shutdown().await;
}

/// A well-behaved in-process worker until the returned sender is dropped or set.
fn good_worker(addr: SocketAddr) -> tokio::sync::watch::Sender<bool> {
    let (stop, mut rx) = tokio::sync::watch::channel(false);
    let mut config = WorkerConfig::new(format!("http://{addr}"));
    config.threads = 1;
    config.capacity = 8;
    config.token = Some(TOKEN.into());
    tokio::spawn(run_worker(config, async move {
        let _ = rx.wait_for(|s| *s).await;
    }));
    stop
}

/// The built `bha-worker` binary, next to this test's directory (target/<profile>/).
fn worker_binary() -> PathBuf {
    let exe = std::env::current_exe().expect("the test's own path");
    let dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps/<test>");
    let bin = dir.join(format!("bha-worker{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "{} is missing: build it first (cargo test --workspace builds it)",
        bin.display()
    );
    bin
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_processes_with_a_wrong_or_missing_token_are_refused_and_logged() {
    let c = coordinator(1, 16 << 20).await;
    let addr = c.local_addr().unwrap();
    let bin = worker_binary();
    for (token, reason) in [
        (Some("wrong-token"), "wrong token"),
        (None, "no token presented"),
    ] {
        let mut cmd = Command::new(&bin);
        cmd.args(["--server", &format!("http://{addr}"), "--threads", "1"])
            .env_remove("BHA_TOKEN")
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        if let Some(t) = token {
            cmd.args(["--token", t]);
        }
        let mut child = cmd.spawn().unwrap();
        let t0 = Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if t0.elapsed() > HANG {
                child.kill().unwrap();
                panic!("a refused worker should stop by itself");
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        };
        let mut stderr = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
        assert!(
            !status.success(),
            "token {token:?}: the worker must exit non-zero"
        );
        assert!(stderr.contains("refused"), "token {token:?}: {stderr}");
        assert!(
            logged(&format!("refused a worker: {reason}")),
            "the refusal is logged"
        );
    }
    assert_unharmed_then_stop(c).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_oversize_message_ends_only_its_own_stream() {
    let c = coordinator(0, 64 << 10).await;
    let addr = c.local_addr().unwrap();
    let context = Arc::new(EvalContext::Probe);
    let generation = tokio::spawn({
        let context = Arc::clone(&context);
        async move {
            let outcomes = c.evaluate_generation(context, genomes(40)).await;
            (c, outcomes)
        }
    });
    let mut rogue = Rogue::join(addr, 4, TOKEN).await;
    let tasks = rogue.tasks(4).await;
    // A result with a 1 MiB failure reason: far above the 64 KiB limit.
    let huge = evaluated(tasks[0].task_id, None, &"x".repeat(1 << 20), 0);
    rogue.send_results(vec![huge]).await;
    let end = tokio::time::timeout(HANG, async {
        loop {
            match rogue.inbound.message().await {
                Ok(Some(_)) => continue,
                other => break other,
            }
        }
    })
    .await
    .expect("the server ends the oversize stream");
    assert!(!matches!(end, Ok(Some(_))));
    let stop = good_worker(addr);
    let (c, outcomes) = tokio::time::timeout(HANG, generation)
        .await
        .unwrap()
        .unwrap();
    assert_all_correct(&outcomes.unwrap());
    assert!(
        logged("unfinished leases (re-dispatched)"),
        "the lost leases are logged"
    );
    stop.send_replace(true);
    c.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_results_are_rejected_and_the_run_is_unharmed() {
    let c = coordinator(0, 16 << 20).await;
    let addr = c.local_addr().unwrap();
    let generation = tokio::spawn(async move {
        let outcomes = c
            .evaluate_generation(Arc::new(EvalContext::Probe), genomes(30))
            .await;
        (c, outcomes)
    });
    let mut rogue = Rogue::join(addr, 8, TOKEN).await;
    let t: Vec<u64> = rogue.tasks(8).await.iter().map(|t| t.task_id).collect();
    rogue
        .send_results(vec![
            evaluated(t[0], Some(f64::NAN), "", 0),
            evaluated(t[1], Some(12345.0), "", 0),
            evaluated(t[2], Some(0.5), "", 1),
            pb::TaskResult {
                task_id: t[3],
                outcome: None,
                timings: None,
            },
            evaluated(t[4], Some(1.0), "both", 0),
            evaluated(999_999_999, Some(1.0), "", 0),
            evaluated(0, Some(1.0), "", 0),
            pb::TaskResult {
                task_id: t[5],
                outcome: Some(pb::task_result::Outcome::Error("no such context".into())),
                timings: None,
            },
        ])
        .await;
    // A second hello and an empty message are ignored.
    rogue.out.send(hello(3)).await.unwrap();
    rogue
        .out
        .send(pb::WorkerMessage { kind: None })
        .await
        .unwrap();
    // Hand back the two tasks it never answered.
    rogue
        .out
        .send(pb::WorkerMessage {
            kind: Some(pb::worker_message::Kind::Release(pb::Release {
                task_ids: vec![t[6], t[7], 424_242],
            })),
        })
        .await
        .unwrap();
    let stop = good_worker(addr);
    let (c, outcomes) = tokio::time::timeout(HANG, generation)
        .await
        .unwrap()
        .unwrap();
    let outcomes = outcomes.unwrap();
    assert_all_correct(&outcomes);
    for needle in [
        "invalid result",
        "probe fitness 12345",
        "1 entries, the context has 0 morphologies",
        "no outcome",
        "both a fitness and a failure reason",
        "task 999999999: no such task",
        "could not evaluate: no such context",
        "ignored an unexpected message",
    ] {
        assert!(logged(needle), "the log mentions {needle:?}");
    }
    drop(rogue);
    stop.send_replace(true);
    c.shutdown().await;
}

/// Sends raw bytes as messages, to reach the server's decoder with garbage.
#[derive(Clone, Copy)]
struct RawCodec;

struct RawEncoder;
struct ServerMessageDecoder;

impl tonic::codec::Encoder for RawEncoder {
    type Item = Vec<u8>;
    type Error = tonic::Status;
    fn encode(
        &mut self,
        item: Vec<u8>,
        dst: &mut tonic::codec::EncodeBuf<'_>,
    ) -> Result<(), tonic::Status> {
        prost::bytes::BufMut::put_slice(dst, &item);
        Ok(())
    }
}

impl tonic::codec::Decoder for ServerMessageDecoder {
    type Item = pb::ServerMessage;
    type Error = tonic::Status;
    fn decode(
        &mut self,
        src: &mut tonic::codec::DecodeBuf<'_>,
    ) -> Result<Option<pb::ServerMessage>, tonic::Status> {
        pb::ServerMessage::decode(src)
            .map(Some)
            .map_err(|e| tonic::Status::internal(e.to_string()))
    }
}

impl tonic::codec::Codec for RawCodec {
    type Encode = Vec<u8>;
    type Decode = pb::ServerMessage;
    type Encoder = RawEncoder;
    type Decoder = ServerMessageDecoder;
    fn encoder(&mut self) -> RawEncoder {
        RawEncoder
    }
    fn decoder(&mut self) -> ServerMessageDecoder {
        ServerMessageDecoder
    }
}

/// Opens a `Work` stream whose first message is `first` (raw bytes); returns the status the
/// server ends it with.
async fn open_with(addr: SocketAddr, first: Vec<u8>) -> tonic::Status {
    let mut grpc = tonic::client::Grpc::new(channel(addr).await);
    grpc.ready().await.unwrap();
    let mut request = tonic::Request::new(tokio_stream::iter(vec![first]));
    request
        .metadata_mut()
        .insert("authorization", format!("Bearer {TOKEN}").parse().unwrap());
    let path = tonic::codegen::http::uri::PathAndQuery::from_static("/bha.v1.Coordinator/Work");
    match grpc.streaming(request, path, RawCodec).await {
        Err(status) => status,
        Ok(response) => match response.into_inner().message().await {
            Ok(Some(msg)) => panic!("the server accepted a bad stream: {msg:?}"),
            Ok(None) => panic!("the stream ended without an error"),
            Err(status) => status,
        },
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn undecodable_and_out_of_protocol_streams_are_refused() {
    let c = coordinator(1, 16 << 20).await;
    let addr = c.local_addr().unwrap();
    let cases: Vec<(Vec<u8>, tonic::Code)> = vec![
        (vec![0xff; 16], tonic::Code::Internal),
        (
            pb::WorkerMessage {
                kind: Some(pb::worker_message::Kind::Heartbeat(pb::Heartbeat {})),
            }
            .encode_to_vec(),
            tonic::Code::InvalidArgument,
        ),
        (hello(0).encode_to_vec(), tonic::Code::InvalidArgument),
        (
            hello(1_000_000).encode_to_vec(),
            tonic::Code::InvalidArgument,
        ),
        (
            pb::WorkerMessage {
                kind: Some(pb::worker_message::Kind::Hello(pb::Hello {
                    protocol: 99,
                    worker_name: "future".into(),
                    capacity: 1,
                    engine_version: bha_sim::ENGINE_VERSION,
                    build: String::new(),
                })),
            }
            .encode_to_vec(),
            tonic::Code::FailedPrecondition,
        ),
    ];
    for (bytes, code) in cases {
        let status = tokio::time::timeout(HANG, open_with(addr, bytes))
            .await
            .unwrap();
        assert_eq!(status.code(), code, "{status:?}");
    }
    assert_unharmed_then_stop(c).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_unknown_context_is_not_found_and_needs_the_token() {
    let c = coordinator(1, 16 << 20).await;
    let addr = c.local_addr().unwrap();
    let mut anonymous = CoordinatorClient::new(channel(addr).await);
    let status = anonymous
        .get_context(pb::ContextRequest {
            context_id: "00".into(),
        })
        .await
        .unwrap_err();
    assert_eq!(status.code(), tonic::Code::Unauthenticated);
    let interceptor = TokenInterceptor::new(Some(TOKEN)).unwrap();
    let mut client = CoordinatorClient::with_interceptor(channel(addr).await, interceptor);
    let status = client
        .get_context(pb::ContextRequest {
            context_id: "00".into(),
        })
        .await
        .unwrap_err();
    assert_eq!(status.code(), tonic::Code::NotFound);
    c.shutdown().await;
}
