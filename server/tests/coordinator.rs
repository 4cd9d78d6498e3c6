//! The coordinator in process: embedded workers, remote workers over loopback gRPC, tokens,
//! health and shutdown. Every evaluation uses the probe context (no simulation), so each test
//! takes a fraction of a second.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use bha_eval::{EvalContext, TaskGenome};
use bha_evo::Evaluation;
use bha_server::coordinator::{Coordinator, CoordinatorConfig, CoordinatorError};
use bha_worker::{run_worker, WorkerConfig, WorkerError};
use tokio::sync::watch;

/// Generous bound on anything that should take milliseconds: a hang fails instead of blocking.
const HANG: Duration = Duration::from_secs(60);

fn genomes(n: usize) -> Vec<TaskGenome> {
    (0..n)
        .map(|i| TaskGenome::Ga(vec![i as f64, 0.5]))
        .collect()
}

fn loopback(local_workers: usize, token: Option<&str>) -> CoordinatorConfig {
    CoordinatorConfig {
        listen: Some(SocketAddr::from(([127, 0, 0, 1], 0))),
        token: token.map(String::from),
        local_workers,
        ..CoordinatorConfig::embedded()
    }
}

/// Remote workers running in this process until `stop` is set.
struct Workers {
    stop: watch::Sender<bool>,
    handles: Vec<tokio::task::JoinHandle<Result<bha_worker::WorkerSummary, WorkerError>>>,
}

impl Workers {
    fn start(addr: SocketAddr, n: usize, token: Option<&str>) -> Self {
        let (stop, rx) = watch::channel(false);
        let handles = (0..n)
            .map(|i| {
                let mut config = WorkerConfig::new(format!("http://{addr}"));
                config.threads = 1;
                config.capacity = 4;
                config.token = token.map(String::from);
                config.name = format!("test-{i}");
                let mut rx = rx.clone();
                tokio::spawn(run_worker(config, async move {
                    let _ = rx.wait_for(|s| *s).await;
                }))
            })
            .collect();
        Workers { stop, handles }
    }

    async fn stop(self) -> Vec<Result<bha_worker::WorkerSummary, WorkerError>> {
        self.stop.send_replace(true);
        let mut out = Vec::new();
        for h in self.handles {
            out.push(h.await.expect("worker task"));
        }
        out
    }
}

async fn wait_for_workers(c: &Coordinator, n: usize) {
    tokio::time::timeout(HANG, async {
        while c.connected_workers() < n {
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    })
    .await
    .expect("workers connect");
}

fn fitness_bits(outcomes: &[bha_eval::TaskOutcome]) -> Vec<u64> {
    outcomes
        .iter()
        .map(|o| match o.evaluation {
            Evaluation::Fitness(f) => f.to_bits(),
            Evaluation::Failed { ref reason } => panic!("unexpected failure: {reason}"),
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn embedded_workers_return_one_outcome_per_genome_in_order() {
    let c = Coordinator::start(CoordinatorConfig {
        local_workers: 3,
        ..CoordinatorConfig::embedded()
    })
    .await
    .unwrap();
    assert_eq!(c.local_addr(), None);
    assert_eq!(c.workers().local, 3);
    let mut seen = Vec::new();
    let outcomes = c
        .evaluate_generation_with_progress(Arc::new(EvalContext::Probe), genomes(300), |p| {
            seen.push(p.finished)
        })
        .await
        .unwrap();
    assert_eq!(outcomes.len(), 300);
    for (i, o) in outcomes.iter().enumerate() {
        assert_eq!(o.evaluation, Evaluation::Fitness((i as f64 + 0.5) / 2.0));
    }
    assert_eq!(seen.first(), Some(&0));
    assert_eq!(seen.last(), Some(&300));
    assert!(
        seen.windows(2).all(|w| w[0] <= w[1]),
        "progress never goes back"
    );
    // An empty generation is fine too.
    assert!(c
        .evaluate_generation(Arc::new(EvalContext::Probe), Vec::new())
        .await
        .unwrap()
        .is_empty());
    c.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn remote_workers_give_the_same_results_as_embedded_ones() {
    let embedded = Coordinator::start(CoordinatorConfig {
        local_workers: 1,
        ..CoordinatorConfig::embedded()
    })
    .await
    .unwrap();
    let context = Arc::new(EvalContext::Probe);
    let reference = embedded
        .evaluate_generation(Arc::clone(&context), genomes(500))
        .await
        .unwrap();
    embedded.shutdown().await;

    let c = Coordinator::start(loopback(0, Some("t0ken")))
        .await
        .unwrap();
    let addr = c.local_addr().unwrap();
    assert_ne!(addr.port(), 0);
    let workers = Workers::start(addr, 3, Some("t0ken"));
    wait_for_workers(&c, 3).await;
    for _ in 0..3 {
        let outcomes = tokio::time::timeout(
            HANG,
            c.evaluate_generation(Arc::clone(&context), genomes(500)),
        )
        .await
        .unwrap()
        .unwrap();
        assert_eq!(fitness_bits(&outcomes), fitness_bits(&reference));
    }
    let summaries = workers.stop().await;
    let sent: u64 = summaries
        .iter()
        .map(|s| s.as_ref().unwrap().results_sent)
        .sum();
    assert!(
        sent >= 1500,
        "every result came from a remote worker ({sent})"
    );
    c.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_generation_waits_for_a_worker_to_join() {
    let c = Coordinator::start(loopback(0, None)).await.unwrap();
    let addr = c.local_addr().unwrap();
    let context = Arc::new(EvalContext::Probe);
    let generation = c.evaluate_generation(Arc::clone(&context), genomes(20));
    let late = async {
        tokio::time::sleep(Duration::from_millis(50)).await;
        Workers::start(addr, 1, None)
    };
    let (outcomes, workers) = tokio::time::timeout(HANG, async { tokio::join!(generation, late) })
        .await
        .unwrap();
    assert_eq!(outcomes.unwrap().len(), 20);
    workers.stop().await;
    c.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn workers_with_a_wrong_or_missing_token_are_refused() {
    let c = Coordinator::start(loopback(1, Some("right")))
        .await
        .unwrap();
    let addr = c.local_addr().unwrap();
    for token in [Some("wrong"), None] {
        let mut config = WorkerConfig::new(format!("http://{addr}"));
        config.threads = 1;
        config.capacity = 1;
        config.token = token.map(String::from);
        let result = tokio::time::timeout(HANG, run_worker(config, std::future::pending()))
            .await
            .expect("a refused worker stops");
        assert!(
            matches!(result, Err(WorkerError::Unauthenticated(_))),
            "token {token:?}: {result:?}"
        );
    }
    assert_eq!(c.connected_workers(), 0);
    // The embedded worker still serves.
    let outcomes = c
        .evaluate_generation(Arc::new(EvalContext::Probe), genomes(5))
        .await
        .unwrap();
    assert_eq!(outcomes.len(), 5);
    c.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn settings_that_cannot_work_are_refused() {
    let no_workers = CoordinatorConfig {
        local_workers: 0,
        ..CoordinatorConfig::embedded()
    };
    assert!(matches!(
        Coordinator::start(no_workers).await,
        Err(CoordinatorError::Config(_))
    ));
    let open_without_token = CoordinatorConfig {
        listen: Some(SocketAddr::from(([0, 0, 0, 0], 0))),
        ..CoordinatorConfig::embedded()
    };
    let err = Coordinator::start(open_without_token).await.err().unwrap();
    assert!(err.to_string().contains("token"), "{err}");
    let c = Coordinator::start(CoordinatorConfig::embedded())
        .await
        .unwrap();
    let huge = TaskGenome::Ga(vec![0.0; (1 << 20) + 1]);
    let err = c
        .evaluate_generation(Arc::new(EvalContext::Probe), vec![huge])
        .await
        .unwrap_err();
    assert!(
        matches!(err, CoordinatorError::InvalidGenome { index: 0, .. }),
        "{err}"
    );
    c.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_is_serving_while_running_and_shutdown_ends_worker_streams() {
    use tonic_health::pb::health_check_response::ServingStatus;
    use tonic_health::pb::health_client::HealthClient;
    use tonic_health::pb::HealthCheckRequest;

    let c = Coordinator::start(loopback(0, Some("k"))).await.unwrap();
    let addr = c.local_addr().unwrap();
    let channel = tonic::transport::Endpoint::from_shared(format!("http://{addr}"))
        .unwrap()
        .connect()
        .await
        .unwrap();
    let mut health = HealthClient::new(channel);
    let status = health
        .check(HealthCheckRequest {
            service: "bha.v1.Coordinator".into(),
        })
        .await
        .unwrap()
        .into_inner()
        .status;
    assert_eq!(status, ServingStatus::Serving as i32);
    let workers = Workers::start(addr, 2, Some("k"));
    wait_for_workers(&c, 2).await;
    // With workers connected, shutdown still completes: the streams are ended explicitly.
    tokio::time::timeout(HANG, c.shutdown())
        .await
        .expect("shutdown completes");
    workers.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dropped_generation_is_cancelled_and_the_next_one_works() {
    let c = Coordinator::start(loopback(0, None)).await.unwrap();
    let addr = c.local_addr().unwrap();
    let context = Arc::new(EvalContext::Probe);
    // No worker yet: the generation cannot finish; drop it after a moment.
    let dropped = tokio::time::timeout(
        Duration::from_millis(50),
        c.evaluate_generation(Arc::clone(&context), genomes(10)),
    )
    .await;
    assert!(dropped.is_err());
    let workers = Workers::start(addr, 1, None);
    let outcomes = tokio::time::timeout(HANG, c.evaluate_generation(context, genomes(7)))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(outcomes.len(), 7);
    workers.stop().await;
    c.shutdown().await;
}

/// The services a `grpc.reflection.v1alpha` client (the version grpcio's Python reflection
/// client and older grpcurl releases speak) lists on `addr`, without a token.
async fn services_listed_by_v1alpha_reflection(addr: SocketAddr) -> Vec<String> {
    use tonic_reflection::pb::v1alpha::server_reflection_client::ServerReflectionClient;
    use tonic_reflection::pb::v1alpha::server_reflection_request::MessageRequest;
    use tonic_reflection::pb::v1alpha::server_reflection_response::MessageResponse;
    use tonic_reflection::pb::v1alpha::ServerReflectionRequest;
    let channel = tonic::transport::Endpoint::from_shared(format!("http://{addr}"))
        .unwrap()
        .connect()
        .await
        .expect("connect the reflection client");
    let request = ServerReflectionRequest {
        host: String::new(),
        message_request: Some(MessageRequest::ListServices(String::new())),
    };
    let mut responses = ServerReflectionClient::new(channel)
        .server_reflection_info(tokio_stream::iter([request]))
        .await
        .expect("the v1alpha reflection call is served")
        .into_inner();
    let response = responses
        .message()
        .await
        .expect("a reflection response")
        .expect("a reflection response");
    match response.message_response {
        Some(MessageResponse::ListServicesResponse(list)) => {
            list.service.into_iter().map(|s| s.name).collect()
        }
        other => panic!("unexpected reflection answer {other:?}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_v1alpha_reflection_client_lists_the_services() {
    let c = Coordinator::start(loopback(0, Some("k"))).await.unwrap();
    let addr = c.local_addr().unwrap();
    let mut services = tokio::time::timeout(HANG, services_listed_by_v1alpha_reflection(addr))
        .await
        .expect("the reflection answer comes");
    services.sort();
    // Each reflection service names itself (tonic-reflection's v1alpha lists v1alpha), beside
    // the coordinator and health services.
    assert_eq!(
        services,
        [
            "bha.v1.Coordinator",
            "grpc.health.v1.Health",
            "grpc.reflection.v1alpha.ServerReflection",
        ]
    );
    c.shutdown().await;
}
