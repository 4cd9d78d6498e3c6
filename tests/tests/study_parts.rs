//! `docs/results/parts.sh`: a study saved part-done and restored on another machine continues to
//! the tables of an uninterrupted study, byte for byte (the quick spec, embedded workers); and
//! `docs/results/publish.sh` publishes a finished study with the generations of every trial.

use std::path::Path;
use std::process::Command;

use bha_tests::study::{assert_same_tables, quick_spec};
use bha_tests::{binary, run_bounded, Proc, TIMEOUT};

fn script(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/results")
        .join(name)
        .display()
        .to_string()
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
    let script = script("parts.sh");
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

#[test]
fn a_finished_study_publishes_its_tables_and_the_generations_of_every_trial() {
    let tmp = tempfile::tempdir().unwrap();
    let study_dir = tmp.path().join("study");
    study(&study_dir, &[]);
    let how = tmp.path().join("how.md");
    std::fs::write(&how, "Run by the test.\n").unwrap();
    let results = tmp.path().join("results");
    let env = [
        ("BHA_RESULTS_DIR", results.display().to_string()),
        ("BHA_PUBLISH_NAME", "quick".to_string()),
        ("BHA_SPEC", quick_spec().display().to_string()),
        ("BHA_SERVER", binary("bha-server").display().to_string()),
    ]
    .map(|(k, v)| (k.to_string(), v));
    let publish = script("publish.sh");
    let dir = study_dir.display().to_string();
    let how_path = how.display().to_string();
    let out = run_bounded(
        "bash",
        &[publish.as_str(), &dir, "0123abcd", &how_path],
        &env,
        TIMEOUT,
    );
    assert!(out.status.success(), "{out:?}");
    let published = results.join("quick");
    for f in [
        "table2.csv",
        "table3.csv",
        "curves.csv",
        "stats.json",
        "figure3.png",
        "figure4.png",
        "trials.jsonl.gz",
        "experiment.toml",
        "invocations.jsonl",
        "summary.json",
    ] {
        assert!(published.join(f).is_file(), "{f} was not published");
    }
    assert_eq!(
        std::fs::read_to_string(published.join("commit.txt")).unwrap(),
        "0123abcd\n"
    );
    assert_eq!(
        std::fs::read_to_string(published.join("how.md")).unwrap(),
        "Run by the test.\n"
    );
    // One line per trial, in spec order, with the generations its checkpoint holds.
    let generations = std::fs::read_to_string(published.join("trial_generations.csv")).unwrap();
    let mut lines = generations.lines();
    assert_eq!(
        lines.next(),
        Some("algorithm,scenario,trial,generations,reached_threshold,evaluations")
    );
    let mut expected = Vec::new();
    for algorithm in ["ga", "neat", "hyperneat"] {
        for scenario in ["bender", "pair"] {
            for trial in 0..2 {
                let checkpoint = study_dir.join(format!(
                    "trials/{algorithm}/{scenario}/trial-{trial:02}/checkpoint.json"
                ));
                let c: serde_json::Value =
                    serde_json::from_str(&std::fs::read_to_string(checkpoint).unwrap()).unwrap();
                assert_eq!(c["generations_done"], 3, "{algorithm}/{scenario}/{trial}");
                expected.push(format!(
                    "{algorithm},{scenario},{trial},3,false,{}",
                    c["evaluations"]
                ));
            }
        }
    }
    assert_eq!(lines.map(str::to_string).collect::<Vec<_>>(), expected);
}
