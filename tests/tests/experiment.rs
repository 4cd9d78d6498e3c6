//! `bha-server experiment` end to end on the quick spec: embedded workers, a study killed with
//! `kill -9` after some trials and run again into the same directory, and a study over remote
//! `bha-worker` processes all end in byte-identical tables; the matrix progress is on stderr.

use std::path::Path;

use bha_tests::study::{assert_same_tables, quick_spec};
use bha_tests::{binary, start_server, start_worker, Proc, Signal, TIMEOUT};

fn args(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut all = vec![
        "experiment".to_string(),
        quick_spec().display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "--format".into(),
        "json".into(),
    ];
    all.extend(extra.iter().map(|s| s.to_string()));
    all
}

#[test]
fn quick_study_is_the_same_killed_and_resumed_and_on_remote_workers() {
    let tmp = tempfile::tempdir().unwrap();

    // Embedded workers, uninterrupted.
    let embedded = tmp.path().join("embedded");
    let mut server = Proc::spawn(
        "embedded",
        &binary("bha-server"),
        args(&embedded, &["--local-workers", "2"]),
    );
    let stdout = server.wait_success(TIMEOUT);
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(summary["complete_cells"], 6);
    assert_eq!(summary["table2"].as_array().unwrap().len(), 6);
    server.wait_for_stderr("experiment: trials 12/12 done, 0 running", TIMEOUT);
    let table2 = std::fs::read_to_string(embedded.join("report/table2.csv")).unwrap();
    assert_eq!(table2.lines().count(), 1 + 6);

    // Killed after its first trial, then run again into the same directory.
    let killed = tmp.path().join("killed");
    let server = Proc::spawn(
        "killed",
        &binary("bha-server"),
        args(
            &killed,
            &["--local-workers", "1", "--trials-in-flight", "1"],
        ),
    );
    server.wait_for_stderr("ga/bender/trial-00: complete", TIMEOUT);
    server.signal(Signal::Kill);
    drop(server);
    assert!(
        !killed.join("report").exists(),
        "the killed study wrote no report"
    );
    let mut again = Proc::spawn(
        "resumed",
        &binary("bha-server"),
        args(&killed, &["--resume", "--local-workers", "2"]),
    );
    let resumed: serde_json::Value =
        serde_json::from_str(again.wait_success(TIMEOUT).trim()).unwrap();
    assert_same_tables(&embedded, &killed, "killed and resumed");
    // The killed invocation had no chance to record itself; the resumed one did.
    assert_eq!(resumed["invocations"], 1);
    // Once more (every trial complete: only the report is made): two invocations, whose wall
    // times the report sums.
    let mut third = Proc::spawn(
        "report only",
        &binary("bha-server"),
        args(&killed, &["--resume", "--local-workers", "1"]),
    );
    let last: serde_json::Value = serde_json::from_str(third.wait_success(TIMEOUT).trim()).unwrap();
    assert_eq!(last["invocations"], 2);
    let sum = last["wall_seconds_all_invocations"].as_f64().unwrap();
    let own = last["wall_seconds"].as_f64().unwrap();
    let first = resumed["wall_seconds"].as_f64().unwrap();
    assert!(
        (sum - (first + own)).abs() < 1e-9,
        "{sum} = {first} + {own}"
    );
    let report = std::fs::read_to_string(killed.join("report/report.md")).unwrap();
    assert!(report.contains("all 2 recorded invocations"), "{report}");
    assert_same_tables(&embedded, &killed, "report made again");

    // Remote workers only.
    let remote = tmp.path().join("remote");
    let (mut server, addr) = start_server(&args(&remote, &["--local-workers", "0"]), 2000);
    let _w1 = start_worker("worker-1", addr, 1);
    let _w2 = start_worker("worker-2", addr, 1);
    server.wait_success(TIMEOUT);
    assert_same_tables(&embedded, &remote, "remote workers");
}

#[test]
fn a_bad_spec_is_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("bad.toml");
    let text = std::fs::read_to_string(quick_spec())
        .unwrap()
        .replace("population = 6", "population = 6\npopulaton = 7");
    std::fs::write(&spec, text).unwrap();
    let out = tmp.path().join("out");
    let mut server = Proc::spawn(
        "bad-spec",
        &binary("bha-server"),
        [
            "experiment",
            &spec.display().to_string(),
            "--out",
            &out.display().to_string(),
        ],
    );
    let status = server.wait(TIMEOUT);
    assert!(!status.success());
    let stderr = server.stderr_text();
    assert!(stderr.contains("bad.toml"), "{stderr}");
    assert!(stderr.contains("unknown field `populaton`"), "{stderr}");
    assert!(!out.exists());
}
