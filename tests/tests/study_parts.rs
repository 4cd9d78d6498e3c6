//! `docs/results/parts.sh`: a study saved part-done and restored on another machine continues to
//! the tables of an uninterrupted study, byte for byte (the quick spec, embedded workers).

use std::path::Path;
use std::process::Command;

use bha_tests::study::{assert_same_tables, quick_spec};
use bha_tests::{binary, run_bounded, Proc, TIMEOUT};

fn parts_script() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/results/parts.sh")
}

/// Runs the quick study into `out` with `extra` flags, to its end.
fn study(out: &Path, extra: &[&str]) {
    let mut args = vec![
        "experiment".to_string(),
        quick_spec().display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "--local-workers".into(),
        "2".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    Proc::spawn("study", &binary("bha-server"), args).wait_success(TIMEOUT);
}

/// `parts.sh ARGS` with the archives under `results`; its output.
fn parts(results: &Path, args: &[&str]) -> std::process::Output {
    let script = parts_script().display().to_string();
    let mut all = vec![script.as_str()];
    all.extend_from_slice(args);
    let env = [("BHA_RESULTS_DIR".to_string(), results.display().to_string())];
    run_bounded("bash", &all, &env, TIMEOUT)
}

fn has(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn a_study_saved_in_parts_and_restored_ends_in_the_uninterrupted_tables() {
    if !has("xz") || !has("tar") {
        eprintln!("SKIPPED a_study_saved_in_parts_and_restored_ends_in_the_uninterrupted_tables: xz or tar is missing");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    study(&whole, &[]);

    // One cell, saved; then restored elsewhere and run to its end.
    let part = tmp.path().join("part");
    study(&part, &["--only", "ga/bender"]);
    let results = tmp.path().join("results");
    let saved = parts(&results, &["save", &part.display().to_string(), "quick"]);
    assert!(saved.status.success(), "{saved:?}");
    let archive = results.join("quick/parts/study.tar.xz");
    assert!(archive.is_file(), "no {}", archive.display());

    let status = parts(&results, &["status", "quick"]);
    assert!(status.status.success(), "{status:?}");
    let table = String::from_utf8_lossy(&status.stdout);
    assert!(
        table.contains("| ga/bender | 2 of 2 | 3, 3 |"),
        "the status names the finished cell: {table}"
    );
    assert!(
        !table.contains("neat/"),
        "no trial of another cell ran: {table}"
    );

    let restored = tmp.path().join("restored");
    let back = parts(
        &results,
        &["restore", "quick", &restored.display().to_string()],
    );
    assert!(back.status.success(), "{back:?}");
    let trial = restored.join("trials/ga/bender/trial-00");
    for kept in [
        "config.toml",
        "morphologies.json",
        "checkpoint.json",
        "generations.csv",
    ] {
        assert!(trial.join(kept).is_file(), "{kept} was not restored");
    }
    assert!(
        !trial.join("best_genome.json").exists(),
        "a file the trial derives from its checkpoint was packed"
    );
    assert_eq!(
        std::fs::read(trial.join("checkpoint.json")).unwrap(),
        std::fs::read(part.join("trials/ga/bender/trial-00/checkpoint.json")).unwrap()
    );
    study(&restored, &[]);
    assert_same_tables(&whole, &restored, "restored from parts");

    // A restore into a directory that holds something is refused, naming it.
    let again = parts(
        &results,
        &["restore", "quick", &restored.display().to_string()],
    );
    assert_eq!(again.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(stderr.contains("not empty"), "{stderr}");
    // Nothing saved under a name: the archive is named as missing.
    let missing = parts(
        &results,
        &[
            "restore",
            "nothing",
            &tmp.path().join("x").display().to_string(),
        ],
    );
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no such file"));
}
