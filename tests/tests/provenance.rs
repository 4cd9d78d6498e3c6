//! Issue 40: every result names the code and the machine that made it. Both binaries' `--version`
//! name the commit git reports for this checkout; a run directory records it; a worker of another
//! engine version is refused, on both sides; an experiment continued on other code says so in
//! its ledger.
//!
//! The expected commit comes from `git rev-parse HEAD`, not from the code under test (the
//! checks that need it are skipped where there is no git, e.g. a source tarball).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use bha_tests::{algorithm_run_args, binary, start_server, Proc, TIMEOUT, TOKEN};

/// The full hash of the checkout's HEAD, `None` without git.
fn git_head() -> Option<String> {
    let out = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The value of `key: value` in a `--version` text.
fn field<'a>(text: &'a str, key: &str) -> &'a str {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{key}: ")))
        .unwrap_or_else(|| panic!("no `{key}:` line in\n{text}"))
}

#[test]
fn both_binaries_print_their_commit_compiler_profile_engine_and_machine() {
    for name in ["bha-server", "bha-worker"] {
        let out = Command::new(binary(name))
            .arg("--version")
            .output()
            .unwrap();
        assert!(out.status.success(), "{name} --version failed");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.starts_with(&format!("{name} 0.")), "{text}");
        let commit = field(&text, "commit");
        if let Some(head) = git_head() {
            let short = commit.split_whitespace().next().unwrap();
            assert!(
                short.len() >= 7 && head.starts_with(short),
                "{name}: commit {short} is not git's HEAD {head}"
            );
        }
        assert!(
            commit.ends_with("(dirty: true)") || commit.ends_with("(dirty: false)"),
            "{commit}"
        );
        assert!(field(&text, "rustc").starts_with("rustc 1."), "{text}");
        assert!(!field(&text, "profile").is_empty());
        let engine = field(&text, "engine");
        assert!(
            engine.starts_with(&format!(
                "version {}, instruction set ",
                bha_sim::ENGINE_VERSION
            )),
            "{engine}"
        );
        let isa = engine.rsplit(' ').next().unwrap();
        assert!(
            bha_sim::BatchPath::ALL.iter().any(|p| p.name() == isa),
            "{isa}"
        );
        assert_eq!(
            field(&text, "protocol"),
            format!("version {}", bha_proto::PROTOCOL_VERSION)
        );
        assert!(field(&text, "machine").ends_with(" cores)"), "{text}");
        // `-V` is one line naming the commit.
        let short = Command::new(binary(name)).arg("-V").output().unwrap();
        let short = String::from_utf8(short.stdout).unwrap();
        assert_eq!(short.lines().count(), 1, "{short}");
        assert!(
            short.contains(commit.split_whitespace().next().unwrap()),
            "{short}"
        );
    }
}

/// A short GA run on a built-in morphology into `out`.
fn run_args(out: &Path) -> Vec<String> {
    let mut args = algorithm_run_args(out, "ga", 2, 4);
    let at = args.iter().position(|a| a == "--morphology").unwrap();
    args[at + 1] = "builtin:bender".into();
    args
}

#[test]
fn a_run_directory_records_the_commit_the_engine_and_the_machine() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let mut server = Proc::spawn("server", &binary("bha-server"), run_args(&out));
    server.wait_success(TIMEOUT);
    let config: toml::Value =
        toml::from_str(&std::fs::read_to_string(out.join("config.toml")).unwrap()).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let from_config = &config["provenance"];
    let from_summary = &summary["provenance"];
    for key in [
        "commit",
        "dirty",
        "rustc",
        "profile",
        "engine_isa",
        "cpu_model",
    ] {
        let c = from_config[key].as_str().unwrap();
        assert!(!c.is_empty(), "{key}");
        assert_eq!(Some(c), from_summary[key].as_str(), "{key}");
    }
    assert_eq!(
        from_config["engine_version"].as_integer(),
        Some(i64::from(bha_sim::ENGINE_VERSION))
    );
    assert!(from_config["cores"].as_integer().unwrap() >= 1);
    if let Some(head) = git_head() {
        let commit = from_config["commit"].as_str().unwrap();
        assert!(
            head.starts_with(commit),
            "{commit} is not git's HEAD {head}"
        );
    }
}

#[test]
fn a_worker_of_another_engine_version_is_refused_on_both_sides() {
    let tmp = tempfile::tempdir().unwrap();
    let mut args = run_args(&tmp.path().join("run"));
    args.extend(["--local-workers".into(), "0".into()]);
    let (server, addr) = start_server(&args, 5_000);
    let other = bha_sim::ENGINE_VERSION + 1;
    let mut worker = Command::new(binary("bha-worker"))
        .args(["--server", &format!("http://{addr}"), "--token", TOKEN])
        .args(["--threads", "1", "--name", "old-engine"])
        .env("BHA_TEST_ANNOUNCE_ENGINE_VERSION", other.to_string())
        .env_remove("BHA_TOKEN")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let status = loop {
        if let Some(status) = worker.try_wait().unwrap() {
            break status;
        }
        if t0.elapsed() > TIMEOUT {
            worker.kill().unwrap();
            panic!("a refused worker should stop by itself");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut worker.stderr.take().unwrap(), &mut stderr).unwrap();
    assert!(!status.success(), "the refused worker must exit non-zero");
    let both = format!(
        "this server runs engine version {}, the worker {other}",
        bha_sim::ENGINE_VERSION
    );
    assert!(stderr.contains(&both), "worker stderr: {stderr}");
    let line = server.wait_for_stderr("refused a worker of another engine version", TIMEOUT);
    assert!(
        line.contains(&format!("worker_engine={other}"))
            && line.contains(&format!("server_engine={}", bha_sim::ENGINE_VERSION)),
        "{line}"
    );
}

const SPEC: &str = r#"
name = "provenance"
algorithms = ["ga"]
trials = 1
generations = 2
population = 4
profile = "paper"
base_seed = 1
robustness = ["builtin:bender"]

[[scenarios]]
name = "bender"
morphologies = ["builtin:bender"]
"#;

#[test]
fn an_experiment_continued_on_another_commit_says_so_in_its_ledger() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let out = tmp.path().join("study");
    let args = [
        "experiment".to_string(),
        spec.display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ];
    Proc::spawn("first", &binary("bha-server"), &args).wait_success(TIMEOUT);
    let ledger = out.join("invocations.jsonl");
    let lines = |text: &str| -> Vec<serde_json::Value> {
        text.lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let first = lines(&std::fs::read_to_string(&ledger).unwrap());
    assert_eq!(first.len(), 1);
    let commit = first[0]["provenance"]["commit"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(first[0].get("continued_from_commit").is_none());
    let resolved = std::fs::read_to_string(out.join("experiment.toml")).unwrap();
    assert!(resolved.contains("[provenance]"), "{resolved}");
    // The first invocation as if it had run at another commit.
    let mut faked = first[0].clone();
    faked["provenance"]["commit"] = "0123abcd".into();
    faked["provenance"]["dirty"] = "false".into();
    std::fs::write(&ledger, format!("{faked}\n")).unwrap();
    let second = Proc::spawn("second", &binary("bha-server"), &args);
    second.wait_for_stderr("(its last invocation ran at 0123abcd)", TIMEOUT);
    let mut second = second;
    second.wait_success(TIMEOUT);
    let after = lines(&std::fs::read_to_string(&ledger).unwrap());
    assert_eq!(after.len(), 2);
    assert_eq!(after[1]["continued_from_commit"], "0123abcd");
    assert_eq!(after[1]["provenance"]["commit"], commit.as_str());
}
