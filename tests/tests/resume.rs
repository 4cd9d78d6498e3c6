//! Resume: a server killed with `kill -9` in mid-run continues from its last checkpoint with
//! `--resume` and ends bit-identical to the uninterrupted run; a directory that holds no run,
//! or flags that contradict the stored run, are refused with a clear message.

use std::path::Path;

use bha_tests::{binary, run_args, run_result, short_run_args, summary, Proc, Signal, TIMEOUT};

fn server(name: &str, args: &[String]) -> Proc {
    Proc::spawn(name, &binary("bha-server"), args)
}

fn embedded(out: &Path) -> Vec<String> {
    let mut args = short_run_args(out);
    args.extend(["--local-workers".into(), "1".into()]);
    args
}

fn resume_args(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut args = vec![
        "evolve".to_string(),
        "--resume".into(),
        dir.display().to_string(),
        "--local-workers".into(),
        "1".into(),
        "--format".into(),
        "json".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

#[test]
fn a_killed_server_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let reference_dir = tmp.path().join("reference");
    server("reference", &embedded(&reference_dir)).wait_success(TIMEOUT);
    let reference = run_result(&reference_dir);

    let dir = tmp.path().join("killed");
    let mut first = server("first", &embedded(&dir));
    first.wait_for_stderr("generation 2/5", TIMEOUT);
    first.signal(Signal::Kill);
    let status = first.wait(TIMEOUT);
    assert!(!status.success(), "the server was killed: {status}");
    // No torn or temporary file is left behind.
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with(".bha-"), "temporary file left: {name}");
    }

    let mut second = server("resumed", &resume_args(&dir, &[]));
    let line = second.wait_for_stderr("resuming", TIMEOUT);
    let after: u32 = line
        .split("after generation ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no generation count in {line:?}"));
    assert!((2..5).contains(&after), "{line}");
    let s = summary(&second.wait_success(TIMEOUT));
    assert_eq!(s["generations"], 5, "{s}");
    assert_eq!(s["evaluations"], 100, "{s}");
    assert_eq!(run_result(&dir), reference);

    // Resuming a finished run changes nothing and reports it again.
    let mut third = server("finished", &resume_args(&dir, &[]));
    let again = summary(&third.wait_success(TIMEOUT));
    assert_eq!(again["best_fitness_voxels"], s["best_fitness_voxels"]);
    assert_eq!(run_result(&dir), reference);
}

#[test]
fn a_terminated_server_stops_after_its_checkpoint_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let reference_dir = tmp.path().join("reference");
    server("reference", &embedded(&reference_dir)).wait_success(TIMEOUT);

    let dir = tmp.path().join("terminated");
    let mut first = server("first", &embedded(&dir));
    first.wait_for_stderr("generation 1/5", TIMEOUT);
    first.signal(Signal::Term);
    let status = first.wait(TIMEOUT);
    // A graceful stop is not a success: the run is incomplete, and says how to continue it.
    assert_eq!(status.code(), Some(130), "{}", first.stderr_text());
    assert!(
        first.stderr_text().contains("--resume"),
        "{}",
        first.stderr_text()
    );
    assert!(!dir.join("summary.json").exists());

    server("resumed", &resume_args(&dir, &[])).wait_success(TIMEOUT);
    assert_eq!(run_result(&dir), run_result(&reference_dir));
}

fn refused(args: &[String]) -> String {
    let mut p = server("refused", args);
    let status = p.wait(TIMEOUT);
    assert!(!status.success(), "expected a refusal");
    p.stderr_text()
}

#[test]
fn resume_refuses_what_is_not_the_same_run() {
    let tmp = tempfile::tempdir().unwrap();

    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let err = refused(&resume_args(&empty, &[]));
    assert!(err.contains("not a run directory"), "{err}");

    let dir = tmp.path().join("tiny");
    let mut args = run_args(&dir, 1, 4);
    args.extend(["--local-workers".into(), "1".into()]);
    server("tiny", &args).wait_success(TIMEOUT);

    let err = refused(&resume_args(&dir, &["--seed", "8"]));
    assert!(
        err.contains("--seed 8 does not match the run's --seed 7"),
        "{err}"
    );
    let err = refused(&resume_args(&dir, &["--algorithm", "ga"]));
    assert!(err.contains("--algorithm"), "{err}");
    let err = refused(&resume_args(&dir, &["--morphology", "builtin:bender"]));
    assert!(err.contains("--morphology"), "{err}");

    // A new run into the finished run's directory is refused, and points at --resume.
    let err = refused(&args);
    assert!(err.contains("--resume"), "{err}");

    // An edited config is refused.
    let config = dir.join("config.toml");
    let text = std::fs::read_to_string(&config).unwrap();
    std::fs::write(&config, text.replace("seed = 7", "seed = 9")).unwrap();
    let err = refused(&resume_args(&dir, &[]));
    assert!(err.contains("config.toml"), "{err}");
}

/// The files of a run directory and their contents, to show a refused command wrote nothing.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn a_refused_resume_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("stopped");
    let mut first = server("first", &embedded(&dir));
    first.wait_for_stderr("generation 1/5", TIMEOUT);
    first.signal(Signal::Kill);
    first.wait(TIMEOUT);
    // A derived file that a resume would rewrite first, if it wrote before checking everything.
    std::fs::remove_file(dir.join("generations.csv")).unwrap();
    let before = snapshot(&dir);

    let missing = tmp.path().join("missing.pem");
    let missing = missing.display().to_string();
    let err = refused(&resume_args(
        &dir,
        &[
            "--listen",
            "127.0.0.1:0",
            "--token",
            "t",
            "--tls-cert",
            &missing,
            "--tls-key",
            &missing,
        ],
    ));
    assert!(err.contains("--tls-cert"), "{err}");
    let err = refused(&resume_args(&dir, &["--generations", "3"]));
    assert!(err.contains("--generations"), "{err}");
    assert_eq!(
        snapshot(&dir),
        before,
        "a refused resume changed the run directory"
    );
}
