//! Determinism over the wire: the same short NEAT run gives a bit-identical `generations.csv`
//! (wall-time column aside) and best genome whether it is evaluated by embedded local workers
//! only, by one remote `bha-worker`, or by three.

use std::path::Path;

use bha_tests::{
    binary, run_result, short_run_args, start_server, start_worker, summary, Proc, RunResult,
    TIMEOUT,
};

/// Lease timeout of the remote-worker runs: long next to one simulation, so no lease expires
/// in a fault-free run (one that did would still give the same result).
const LEASE_MS: u64 = 10_000;

fn embedded_run(out: &Path) -> RunResult {
    let mut args = short_run_args(out);
    args.extend(["--local-workers".into(), "2".into()]);
    let mut server = Proc::spawn("embedded", &binary("bha-server"), &args);
    let stdout = server.wait_success(TIMEOUT);
    let s = summary(&stdout);
    assert_eq!(s["generations"], 5, "{s}");
    assert_eq!(s["evaluations"], 100, "{s}");
    assert_eq!(s["out"], out.display().to_string(), "{s}");
    assert!(s["best_fitness_voxels"].is_f64(), "{s}");
    run_result(out)
}

fn remote_run(out: &Path, workers: usize) -> RunResult {
    let mut args = short_run_args(out);
    args.extend(["--local-workers".into(), "0".into()]);
    let (mut server, addr) = start_server(&args, LEASE_MS);
    let _workers: Vec<Proc> = (0..workers)
        .map(|i| start_worker(&format!("worker{i}"), addr, 1))
        .collect();
    let s = summary(&server.wait_success(TIMEOUT));
    assert_eq!(s["evaluations"], 100, "{s}");
    run_result(out)
}

fn assert_same(reference: &RunResult, other: &RunResult, what: &str) {
    assert_eq!(
        reference.generations, other.generations,
        "generations.csv differs with {what}"
    );
    assert_eq!(
        reference.best_genome, other.best_genome,
        "best_genome.json differs with {what}"
    );
}

#[test]
fn a_run_is_bit_identical_with_embedded_one_and_three_remote_workers() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = embedded_run(&tmp.path().join("embedded"));
    // Five generations of twenty evaluations each, none lost or duplicated.
    let rows: Vec<&str> = reference.generations.lines().collect();
    assert_eq!(rows.len(), 6, "{}", reference.generations);
    assert!(
        rows[0].starts_with("generation,best,mean,median,std"),
        "{}",
        rows[0]
    );
    let again = embedded_run(&tmp.path().join("embedded-again"));
    assert_same(&reference, &again, "a second embedded run");
    let one = remote_run(&tmp.path().join("one-remote"), 1);
    assert_same(&reference, &one, "1 remote worker");
    let three = remote_run(&tmp.path().join("three-remote"), 3);
    assert_same(&reference, &three, "3 remote workers");
}
