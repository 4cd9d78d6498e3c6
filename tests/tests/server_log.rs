//! What an operator sees: the real `bha-server` binary logs, on its stderr, refused workers
//! (with their peer address), workers joining and leaving, expired leases and re-dispatched
//! tasks, and rejected results — read here from the process's stderr, not from a subscriber
//! the test installed.

use bha_tests::rogue::{evaluated, Rogue};
use bha_tests::{
    binary, short_run_args, start_server, start_worker, summary, Proc, Signal, TIMEOUT, TOKEN,
};

/// A short lease, so the tasks of the stopped worker are re-dispatched quickly.
const LEASE_MS: u64 = 1_500;

#[test]
fn the_server_logs_refusals_joins_losses_redispatches_and_rejections() {
    let tmp = tempfile::tempdir().unwrap();
    let mut args = short_run_args(&tmp.path().join("run"));
    args.extend(["--local-workers".into(), "0".into()]);
    let (mut server, addr) = start_server(&args, LEASE_MS);

    // A worker with the wrong token is refused, and the log names its peer address.
    let mut intruder = Proc::spawn(
        "intruder",
        &binary("bha-worker"),
        [
            "--server".to_string(),
            format!("http://{addr}"),
            "--token".into(),
            "not-the-token".into(),
        ],
    );
    let line = server.wait_for_stderr("refused a worker", TIMEOUT);
    assert!(line.contains("peer=127.0.0.1:"), "{line}");
    assert!(!intruder.wait(TIMEOUT).success());

    // A rogue worker takes tasks and answers one with garbage: the result is rejected.
    // Its own runtime threads keep driving the connection while the test waits below.
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let rogue = runtime.block_on(async {
        let mut rogue = Rogue::join(addr, 2, TOKEN).await;
        let tasks = rogue.tasks(1).await;
        rogue
            .send_results(vec![evaluated(tasks[0].task_id, Some(f64::NAN), "", 1)])
            .await;
        rogue
    });
    server.wait_for_stderr("invalid result", TIMEOUT);

    // Real workers join; one is stopped (SIGSTOP): its leases expire and are re-dispatched.
    let hung = start_worker("hung", addr, 1);
    let _good = start_worker("good", addr, 1);
    server.wait_for_stderr("worker joined", TIMEOUT);
    server.wait_for_stderr("generation 2/5", TIMEOUT);
    hung.signal(Signal::Stop);
    server.wait_for_stderr("lease expired: re-dispatched", TIMEOUT);
    // The rogue's stream ends: it leaves, and what it still held goes back to the queue.
    drop(rogue);
    drop(runtime);
    server.wait_for_stderr("worker left", TIMEOUT);

    let s = summary(&server.wait_success(TIMEOUT));
    assert_eq!(s["evaluations"], 100, "{s}");
    drop(hung);
}
