//! Faults: a worker killed with `kill -9` in mid-generation, and a worker that stops answering
//! (SIGSTOP), do not change the run: it finishes, every genome is evaluated exactly once in the
//! results, and the outcome is bit-identical to the fault-free run.

use std::path::Path;
use std::sync::OnceLock;

use bha_tests::{
    binary, run_result, short_run_args, start_server, start_worker, summary, Proc, RunResult,
    Signal, TIMEOUT,
};

/// A short lease, so the tasks a hung worker holds are given to another worker quickly.
const LEASE_MS: u64 = 1_500;

/// The fault-free run, computed once per test binary.
fn reference() -> &'static RunResult {
    static REFERENCE: OnceLock<RunResult> = OnceLock::new();
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let dir = DIR.get_or_init(|| tempfile::tempdir().unwrap());
        let out = dir.path().join("reference");
        let mut args = short_run_args(&out);
        args.extend(["--local-workers".into(), "1".into()]);
        Proc::spawn("reference", &binary("bha-server"), &args).wait_success(TIMEOUT);
        run_result(&out)
    })
}

/// Runs the short run on two remote workers and applies `fault` to the first one once the
/// server has finished generation 2 (so generation 3 is being evaluated).
fn run_with_fault(out: &Path, fault: Signal) -> RunResult {
    let mut args = short_run_args(out);
    args.extend(["--local-workers".into(), "0".into()]);
    let (mut server, addr) = start_server(&args, LEASE_MS);
    let victim = start_worker("victim", addr, 1);
    let _survivor = start_worker("survivor", addr, 1);
    server.wait_for_stderr("generation 2/5", TIMEOUT);
    victim.signal(fault);
    let s = summary(&server.wait_success(TIMEOUT));
    assert_eq!(s["generations"], 5, "{s}");
    assert_eq!(s["evaluations"], 100, "{s}");
    // `victim` is killed (and a stopped one continued by SIGKILL) when dropped.
    drop(victim);
    run_result(out)
}

fn assert_rows_complete(result: &RunResult) {
    // Every generation has exactly 20 evaluations: nothing lost, nothing counted twice.
    let header: Vec<&str> = result
        .generations
        .lines()
        .next()
        .unwrap()
        .split(',')
        .collect();
    let col = header.iter().position(|c| *c == "evaluations").unwrap();
    for row in result.generations.lines().skip(1) {
        assert_eq!(row.split(',').nth(col), Some("20"), "{row}");
    }
}

#[test]
fn a_worker_killed_mid_generation_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let result = run_with_fault(&tmp.path().join("killed"), Signal::Kill);
    assert_rows_complete(&result);
    assert_eq!(&result, reference());
}

#[test]
fn a_worker_that_stops_answering_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let result = run_with_fault(&tmp.path().join("stopped"), Signal::Stop);
    assert_rows_complete(&result);
    assert_eq!(&result, reference());
}

#[test]
fn a_worker_that_joins_late_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("late");
    let mut args = short_run_args(&out);
    args.extend(["--local-workers".into(), "1".into()]);
    let (mut server, addr) = start_server(&args, LEASE_MS);
    server.wait_for_stderr("generation 1/5", TIMEOUT);
    let _late = start_worker("late", addr, 1);
    server.wait_success(TIMEOUT);
    assert_eq!(&run_result(&out), reference());
}
