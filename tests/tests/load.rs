//! Load: 32 remote workers at once and 20 000 trivial tasks through one coordinator over
//! loopback gRPC. Every task gets exactly one result (the right one), and no task is evaluated
//! twice: the workers' result counts add up to exactly the number of tasks.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use bha_eval::{EvalContext, TaskGenome};
use bha_evo::Evaluation;
use bha_server::coordinator::{Coordinator, CoordinatorConfig, SchedulerSettings};
use bha_worker::{run_worker, WorkerConfig};

const WORKERS: usize = 32;
const TASKS: usize = 20_000;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn thirty_two_workers_and_twenty_thousand_tasks_each_exactly_once() {
    let coordinator = Coordinator::start(CoordinatorConfig {
        listen: Some(SocketAddr::from(([127, 0, 0, 1], 0))),
        token: Some("load-test".into()),
        local_workers: 0,
        // Long leases: on a loaded 2-core machine no lease may expire, or a task would
        // (correctly) be evaluated twice and the exact count below would not hold.
        scheduler: SchedulerSettings {
            lease_timeout: Duration::from_secs(120),
            ..SchedulerSettings::default()
        },
        ..CoordinatorConfig::embedded()
    })
    .await
    .unwrap();
    let addr = coordinator.local_addr().unwrap();
    let (stop, stop_rx) = tokio::sync::watch::channel(false);
    let workers: Vec<_> = (0..WORKERS)
        .map(|i| {
            let mut config = WorkerConfig::new(format!("http://{addr}"));
            config.threads = 1;
            config.capacity = 16;
            config.token = Some("load-test".into());
            config.name = format!("load-{i}");
            let mut rx = stop_rx.clone();
            tokio::spawn(run_worker(config, async move {
                let _ = rx.wait_for(|s| *s).await;
            }))
        })
        .collect();
    tokio::time::timeout(Duration::from_secs(120), async {
        while coordinator.connected_workers() < WORKERS {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    })
    .await
    .expect("all 32 workers connect");
    assert_eq!(coordinator.remote_workers().len(), WORKERS);

    let genomes: Vec<TaskGenome> = (0..TASKS).map(|i| TaskGenome::Ga(vec![i as f64])).collect();
    let outcomes = tokio::time::timeout(
        Duration::from_secs(600),
        coordinator.evaluate_generation(Arc::new(EvalContext::Probe), genomes),
    )
    .await
    .expect("the generation finishes")
    .unwrap();
    assert_eq!(outcomes.len(), TASKS);
    for (i, o) in outcomes.iter().enumerate() {
        assert_eq!(o.evaluation, Evaluation::Fitness(i as f64), "task {i}");
    }

    stop.send_replace(true);
    let mut sent = 0;
    let mut busy = 0;
    for w in workers {
        let summary = w.await.unwrap().unwrap();
        sent += summary.results_sent;
        busy += usize::from(summary.results_sent > 0);
        assert_eq!(summary.sessions, 1, "no worker had to reconnect");
    }
    assert_eq!(sent, TASKS as u64, "every task evaluated exactly once");
    assert!(
        busy > 1,
        "the work was spread over several workers ({busy})"
    );
    coordinator.shutdown().await;
}
