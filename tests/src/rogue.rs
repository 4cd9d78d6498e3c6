//! A raw, hand-driven worker stream for tests that send what a real worker never would:
//! malformed results, oversize messages, out-of-protocol messages.

use std::net::SocketAddr;

use bha_proto::v1 as pb;
use bha_proto::v1::coordinator_client::CoordinatorClient;
use bha_worker::client::TokenInterceptor;
use tokio::sync::mpsc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::transport::{Channel, Endpoint};

/// A channel to the server at `addr` (plain HTTP/2).
pub async fn channel(addr: SocketAddr) -> Channel {
    Endpoint::from_shared(format!("http://{addr}"))
        .unwrap()
        .connect()
        .await
        .unwrap()
}

/// The hello a worker of this protocol sends, announcing `capacity`.
pub fn hello(capacity: u32) -> pb::WorkerMessage {
    pb::WorkerMessage {
        kind: Some(pb::worker_message::Kind::Hello(pb::Hello {
            protocol: pb::PROTOCOL,
            worker_name: "rogue".into(),
            capacity,
            engine_version: bha_sim::ENGINE_VERSION,
            build: String::new(),
        })),
    }
}

/// A raw, authenticated worker stream the test drives by hand.
pub struct Rogue {
    /// Messages to the server.
    pub out: mpsc::Sender<pb::WorkerMessage>,
    /// Messages from the server.
    pub inbound: tonic::Streaming<pb::ServerMessage>,
}

impl Rogue {
    /// Opens a stream with `token` and waits for the welcome.
    pub async fn join(addr: SocketAddr, capacity: u32, token: &str) -> Rogue {
        let interceptor = TokenInterceptor::new(Some(token)).unwrap();
        let mut client = CoordinatorClient::with_interceptor(channel(addr).await, interceptor);
        let (out, rx) = mpsc::channel(16);
        out.send(hello(capacity)).await.unwrap();
        let mut inbound = client
            .work(ReceiverStream::new(rx))
            .await
            .unwrap()
            .into_inner();
        let first = inbound.message().await.unwrap().unwrap();
        assert!(matches!(
            first.kind,
            Some(pb::server_message::Kind::Welcome(_))
        ));
        Rogue { out, inbound }
    }

    /// Waits for `n` tasks.
    pub async fn tasks(&mut self, n: usize) -> Vec<pb::Task> {
        let mut tasks = Vec::new();
        while tasks.len() < n {
            match self.inbound.message().await.unwrap().unwrap().kind {
                Some(pb::server_message::Kind::Tasks(b)) => tasks.extend(b.tasks),
                other => panic!("expected tasks, got {other:?}"),
            }
        }
        tasks
    }

    /// Sends one batch of results.
    pub async fn send_results(&self, results: Vec<pb::TaskResult>) {
        let msg = pb::WorkerMessage {
            kind: Some(pb::worker_message::Kind::Results(pb::ResultBatch {
                results,
            })),
        };
        self.out.send(msg).await.unwrap();
    }
}

/// An evaluated result for `task_id` with `entries` morphology results of 0.
pub fn evaluated(
    task_id: u64,
    fitness: Option<f64>,
    failure: &str,
    entries: usize,
) -> pb::TaskResult {
    pb::TaskResult {
        task_id,
        outcome: Some(pb::task_result::Outcome::Evaluated(pb::Evaluated {
            morphologies: (0..entries)
                .map(|_| pb::MorphologyResult {
                    tip_dz_voxels: 0.0,
                    diverged: false,
                    steps: 1,
                    nan_outputs: 0,
                })
                .collect(),
            fitness_voxels: fitness,
            failure: failure.into(),
        })),
        timings: None,
    }
}
