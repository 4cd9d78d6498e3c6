//! `deploy/local-cluster.sh`: the compose topology as plain processes on loopback (a server
//! with remote workers only, three `bha-worker` processes) gives the same run as the embedded
//! workers, bit for bit: generations.csv without its wall-time column, the best genome, and the
//! summary but for its timings and directory.

use std::path::Path;

use bha_tests::{bin_dir, binary, comparable_summary, run_result, summary, Proc, TIMEOUT};

/// The short run both sides evolve: the default designer and morphology (the README's main
/// job), smaller.
fn run_args(out: &Path) -> Vec<String> {
    [
        "--generations",
        "8",
        "--population",
        "20",
        "--seed",
        "11",
        "--format",
        "json",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

#[test]
fn local_cluster_with_three_workers_equals_the_embedded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let embedded = tmp.path().join("embedded");
    let mut args = vec!["evolve".to_string()];
    args.extend(run_args(&embedded));
    args.extend(["--local-workers".into(), "1".into()]);
    Proc::spawn("embedded", &binary("bha-server"), &args).wait_success(TIMEOUT);

    let clustered = tmp.path().join("cluster");
    let logs = tmp.path().join("logs");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy/local-cluster.sh");
    let mut args: Vec<String> = vec![
        "--workers".into(),
        "3".into(),
        "--bin-dir".into(),
        bin_dir().display().to_string(),
        "--log-dir".into(),
        logs.display().to_string(),
        "--".into(),
    ];
    args.extend(run_args(&clustered));
    let mut cluster = Proc::spawn("local-cluster", &script, &args);
    let stdout = cluster.wait_success(TIMEOUT);
    let printed = summary(&stdout);
    assert_eq!(printed["evaluations"], 160, "{printed}");

    // Every evaluation was remote: the server had no local workers, and workers joined.
    let server_log = std::fs::read_to_string(logs.join("server.log")).unwrap();
    assert!(
        server_log.contains("worker joined"),
        "no worker joined:\n{server_log}"
    );
    let worker_logs = (1..=3)
        .filter(|i| logs.join(format!("worker-{i}.log")).is_file())
        .count();
    assert_eq!(worker_logs, 3, "the script started three workers");

    assert_eq!(run_result(&clustered), run_result(&embedded));
    assert_eq!(
        comparable_summary(&clustered),
        comparable_summary(&embedded)
    );
}
