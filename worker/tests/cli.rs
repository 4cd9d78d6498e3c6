//! The `bha-worker` command line: bad flags give a clear error and a non-zero exit.

use std::process::Command;

fn worker() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bha-worker"))
}

fn fails_with(args: &[&str], needle: &str) {
    let out = worker()
        .args(args)
        .env_remove("BHA_TOKEN")
        .env_remove("BHA_SERVER")
        .output()
        .unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(needle),
        "{args:?}: stderr lacks {needle:?}:\n{stderr}"
    );
}

#[test]
fn a_missing_server_is_an_error() {
    fails_with(&[], "--server");
}

#[test]
fn zero_threads_is_an_error() {
    fails_with(
        &["--server", "http://127.0.0.1:1", "--threads", "0"],
        "--threads",
    );
}

#[test]
fn a_capacity_below_the_threads_is_an_error() {
    fails_with(
        &[
            "--server",
            "http://127.0.0.1:1",
            "--threads",
            "4",
            "--capacity",
            "2",
        ],
        "--capacity",
    );
}

#[test]
fn https_without_a_certificate_authority_is_an_error() {
    fails_with(&["--server", "https://127.0.0.1:1"], "--tls-ca");
}

#[test]
fn an_unreadable_ca_file_is_named() {
    fails_with(
        &[
            "--server",
            "https://127.0.0.1:1",
            "--tls-ca",
            "/nonexistent/ca.pem",
        ],
        "/nonexistent/ca.pem",
    );
}

#[test]
fn a_malformed_url_is_an_error() {
    fails_with(&["--server", "not a url"], "--server");
}
