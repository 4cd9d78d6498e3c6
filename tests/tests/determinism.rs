//! Determinism over the wire: the same short NEAT run gives a bit-identical `generations.csv`
//! (wall-time column aside) and best genome whether it is evaluated by embedded local workers
//! only, by one remote `bha-worker`, or by three, and with the batch engine on (several tasks
//! of a generation simulated together, one per SIMD lane: the default) or off (`--batch 1`);
//! and so do HyperNEAT and GA runs, whose genomes travel in their own wire forms, and CMA-ES
//! and NEAT → CMA-ES runs (issue 16), whose phase fields travel as GA genomes.

use std::path::Path;

use bha_tests::{
    algorithm_run_args, binary, run_result, short_run_args, start_server, start_worker_with,
    summary, Proc, RunResult, TIMEOUT,
};

/// Lease timeout of the remote-worker runs: long next to one simulation, so no lease expires
/// in a fault-free run (one that did would still give the same result).
const LEASE_MS: u64 = 10_000;

fn embedded_run(out: &Path) -> RunResult {
    embedded_run_with(out, &[])
}

/// [`embedded_run`] with `extra` flags.
fn embedded_run_with(out: &Path, extra: &[&str]) -> RunResult {
    let mut args = short_run_args(out);
    args.extend(["--local-workers".into(), "2".into()]);
    args.extend(extra.iter().map(|a| a.to_string()));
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
    remote_run_with(short_run_args(out), out, workers, 100)
}

/// A run of `args` (writing to `out`) on `workers` remote workers only, which must make
/// `evaluations` evaluations.
fn remote_run_with(args: Vec<String>, out: &Path, workers: usize, evaluations: u64) -> RunResult {
    remote_run_of(args, out, workers, evaluations, &[])
}

/// [`remote_run_with`], the workers started with the `extra` worker flags.
fn remote_run_of(
    mut args: Vec<String>,
    out: &Path,
    workers: usize,
    evaluations: u64,
    extra: &[&str],
) -> RunResult {
    args.extend(["--local-workers".into(), "0".into()]);
    let (mut server, addr) = start_server(&args, LEASE_MS);
    let extra: Vec<String> = extra.iter().map(|a| a.to_string()).collect();
    let _workers: Vec<Proc> = (0..workers)
        .map(|i| start_worker_with(&format!("worker{i}"), &format!("http://{addr}"), 1, &extra))
        .collect();
    let s = summary(&server.wait_success(TIMEOUT));
    assert_eq!(s["evaluations"], evaluations, "{s}");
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
    for batch in ["1", "3", "8"] {
        let other = embedded_run_with(
            &tmp.path().join(format!("batch-{batch}")),
            &["--batch", batch],
        );
        assert_same(&reference, &other, &format!("--batch {batch}"));
    }
    let one = remote_run(&tmp.path().join("one-remote"), 1);
    assert_same(&reference, &one, "1 remote worker");
    let three = remote_run(&tmp.path().join("three-remote"), 3);
    assert_same(&reference, &three, "3 remote workers");
    let out = tmp.path().join("unbatched-remote");
    let unbatched = remote_run_of(short_run_args(&out), &out, 2, 100, &["--batch", "1"]);
    assert_same(&reference, &unbatched, "2 remote workers with --batch 1");
}

#[test]
fn hyperneat_and_ga_runs_are_bit_identical_with_embedded_and_remote_workers() {
    let tmp = tempfile::tempdir().unwrap();
    for algorithm in ["hyperneat", "ga"] {
        let out = tmp.path().join(format!("{algorithm}-embedded"));
        let mut args = algorithm_run_args(&out, algorithm, 3, 10);
        args.extend(["--local-workers".into(), "2".into()]);
        let mut server = Proc::spawn(algorithm, &binary("bha-server"), &args);
        let s = summary(&server.wait_success(TIMEOUT));
        assert_eq!(s["algorithm"], algorithm, "{s}");
        assert_eq!(s["evaluations"], 30, "{s}");
        assert_eq!(s["failed"], 0, "{s}");
        assert!(s["best_fitness_voxels"].is_f64(), "{s}");
        let reference = run_result(&out);
        assert!(
            reference.best_genome.contains(algorithm),
            "{}",
            reference.best_genome
        );
        let out = tmp.path().join(format!("{algorithm}-remote"));
        let remote = remote_run_with(algorithm_run_args(&out, algorithm, 3, 10), &out, 2, 30);
        assert_same(
            &reference,
            &remote,
            &format!("{algorithm} on 2 remote workers"),
        );
    }
}

#[test]
fn issue_16_cmaes_runs_are_bit_identical_with_one_and_two_embedded_and_two_remote_workers() {
    let tmp = tempfile::tempdir().unwrap();
    for algorithm in ["cmaes", "neat-cmaes"] {
        let embedded = |name: &str, workers: &str| {
            let out = tmp.path().join(format!("{algorithm}-{name}"));
            let mut args = algorithm_run_args(&out, algorithm, 3, 10);
            args.extend(["--local-workers".into(), workers.into()]);
            let mut server = Proc::spawn(algorithm, &binary("bha-server"), &args);
            let s = summary(&server.wait_success(TIMEOUT));
            assert_eq!(s["algorithm"], algorithm, "{s}");
            // The budget: 3 generations x 10 genomes, spent exactly.
            assert_eq!(s["evaluations"], 30, "{s}");
            assert_eq!(s["failed"], 0, "{s}");
            assert!(s["best_fitness_voxels"].is_f64(), "{s}");
            run_result(&out)
        };
        let reference = embedded("one", "1");
        assert!(
            reference.best_genome.contains(algorithm),
            "{}",
            reference.best_genome
        );
        assert_same(
            &reference,
            &embedded("two", "2"),
            &format!("{algorithm} on 2 embedded workers"),
        );
        let out = tmp.path().join(format!("{algorithm}-remote"));
        let remote = remote_run_with(algorithm_run_args(&out, algorithm, 3, 10), &out, 2, 30);
        assert_same(
            &reference,
            &remote,
            &format!("{algorithm} on 2 remote workers"),
        );
    }
}
