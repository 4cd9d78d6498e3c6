//! Faults: a worker killed with `kill -9` in mid-run, a worker that stops answering (SIGSTOP)
//! and a worker that joins late do not change the run: every generation has all its
//! evaluations, and the run is bit-identical to the fault-free embedded one.
//!
//! The faults land by construction (`bha_tests::open_ended`): the run is open-ended, each fault
//! is set off by `generation N/…` and confirmed by the server's line about that worker (`worker
//! left`, `lease expired: re-dispatched`, `worker joined`), the test waits for one more
//! generation (evaluated after the fault) and then ends the run and compares it with the
//! embedded run on the generations both completed.

use std::path::Path;

use bha_lab::run::history::CSV_HEADER;
use bha_tests::open_ended::{
    about_worker, assert_same_prefix, completed_generations, end_run, worker_field, Reference,
    OPEN_ENDED_GENERATIONS,
};
use bha_tests::{drop_column, run_args, start_server, start_worker, Proc, Signal, TIMEOUT};

/// A short lease, so the tasks a hung worker holds are given to another worker quickly.
const LEASE_MS: u64 = 1_500;

/// The open-ended run of these tests, into `out`.
fn evolve(out: &Path) -> Vec<String> {
    run_args(out, OPEN_ENDED_GENERATIONS, 20)
}

/// The fault-free reference: the same run on embedded workers, started now.
fn reference(dir: &Path) -> Reference {
    Reference::start(&evolve(dir), dir)
}

/// The id the server gave the worker called `name`, from its `worker joined` line.
fn worker_id(server: &Proc, name: &str) -> String {
    let field = format!("name={name} ");
    let (_, line) =
        server.wait_for_stderr_where(0, &format!("of the worker {name} joining"), TIMEOUT, |l| {
            l.contains("worker joined") && l.contains(&field)
        });
    worker_field(&line)
        .unwrap_or_else(|| panic!("no worker id in {line:?}"))
        .to_string()
}

/// Once the server has logged `confirmed` about the worker `id`: waits for a generation
/// completed after it, ends the run, and checks every generation is complete and the run is
/// the reference's so far.
fn finish(mut server: Proc, id: &str, confirmed: &str, out: &Path, reference: Reference) {
    let (at, _) = server.wait_for_stderr_where(
        0,
        &format!("containing {confirmed:?} about worker {id}"),
        TIMEOUT,
        |l| about_worker(l, confirmed, id),
    );
    server.wait_for_stderr_from(at, "generation ", TIMEOUT);
    end_run(&mut server);
    let completed = completed_generations(out);
    assert_rows_complete(&completed);
    assert_same_prefix(out, &reference.end_after(completed.len()));
}

/// Runs the open-ended run on two remote workers and applies `fault` to the first once the
/// server has finished generation 2; `confirmed` is the server's line that shows it landed.
fn run_with_fault(fault: Signal, confirmed: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let reference = reference(&tmp.path().join("reference"));
    let out = tmp.path().join("faulted");
    let mut args = evolve(&out);
    args.extend(["--local-workers".into(), "0".into()]);
    let (server, addr) = start_server(&args, LEASE_MS);
    let victim = start_worker("victim", addr, 1);
    let _survivor = start_worker("survivor", addr, 1);
    let id = worker_id(&server, "victim");
    server.wait_for_stderr("generation 2/", TIMEOUT);
    victim.signal(fault);
    finish(server, &id, confirmed, &out, reference);
    // `victim` is killed (and a stopped one continued by SIGKILL) when dropped.
}

/// Every completed generation has exactly 20 evaluations, none failed: nothing lost, nothing
/// counted twice.
fn assert_rows_complete(rows: &[String]) {
    // The columns of `completed_generations`: generations.csv's without the wall time.
    let header = drop_column(CSV_HEADER, "seconds");
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    for row in rows {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields[col("evaluations")], "20", "{row}");
        assert_eq!(fields[col("failed")], "0", "{row}");
    }
}

#[test]
fn a_worker_killed_mid_generation_changes_nothing() {
    run_with_fault(Signal::Kill, "worker left");
}

#[test]
fn a_worker_that_stops_answering_changes_nothing() {
    run_with_fault(Signal::Stop, "lease expired: re-dispatched");
}

#[test]
fn a_worker_that_joins_late_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = reference(&tmp.path().join("reference"));
    let out = tmp.path().join("late");
    let mut args = evolve(&out);
    args.extend(["--local-workers".into(), "1".into()]);
    let (server, addr) = start_server(&args, LEASE_MS);
    server.wait_for_stderr("generation 1/", TIMEOUT);
    let _late = start_worker("late", addr, 1);
    let id = worker_id(&server, "late");
    finish(server, &id, "worker joined", &out, reference);
}
