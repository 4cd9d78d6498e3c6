//! TLS: a server with `--tls-cert/--tls-key` and a worker with `https://` and `--tls-ca` run a
//! whole evolution over an encrypted connection, bit-identical to the embedded run; a plaintext
//! worker gets nothing from a TLS server, and unreadable or malformed certificate files are
//! refused before anything is written.
//!
//! The certificates are the test-only fixtures of `tests/fixtures/tls/` (CA-signed, for
//! `localhost` and `127.0.0.1`).

use std::time::Duration;

use bha_tests::{
    algorithm_run_args, binary, run_result, start_server, start_worker_with, summary, tls_fixture,
    Proc, TIMEOUT,
};

fn tls_args() -> Vec<String> {
    vec![
        "--tls-cert".into(),
        tls_fixture("server.pem").display().to_string(),
        "--tls-key".into(),
        tls_fixture("server.key").display().to_string(),
    ]
}

#[test]
fn a_worker_evaluates_a_whole_run_over_tls_and_a_plaintext_worker_gets_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let embedded_out = tmp.path().join("embedded");
    let mut args = algorithm_run_args(&embedded_out, "neat", 3, 10);
    args.extend(["--local-workers".into(), "1".into()]);
    let reference = {
        let mut server = Proc::spawn("embedded", &binary("bha-server"), &args);
        server.wait_success(TIMEOUT);
        run_result(&embedded_out)
    };

    let tls_out = tmp.path().join("tls");
    let mut args = algorithm_run_args(&tls_out, "neat", 3, 10);
    args.extend(["--local-workers".into(), "0".into()]);
    args.extend(tls_args());
    let (mut server, addr) = start_server(&args, 10_000);
    let listening = server.wait_for_stderr("listening on ", TIMEOUT);
    assert!(listening.contains("(TLS)"), "{listening}");

    // A plaintext worker cannot talk to the TLS endpoint: it keeps failing to connect.
    let plain = start_worker_with("plaintext", &format!("http://{addr}"), 1, &[]);
    let refusal = plain.wait_for_stderr("session ended", Duration::from_secs(60));
    assert!(
        !refusal.is_empty(),
        "the plaintext worker logged no failure"
    );
    drop(plain);

    let ca = vec![
        "--tls-ca".to_string(),
        tls_fixture("ca.pem").display().to_string(),
    ];
    let _worker = start_worker_with("tls-worker", &format!("https://{addr}"), 2, &ca);
    let s = summary(&server.wait_success(TIMEOUT));
    assert_eq!(s["evaluations"], 30, "{s}");
    assert_eq!(s["failed"], 0, "{s}");
    let over_tls = run_result(&tls_out);
    assert_eq!(
        reference, over_tls,
        "the TLS run differs from the embedded one"
    );
}

#[test]
fn unreadable_or_malformed_certificates_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let garbage = tmp.path().join("garbage.pem");
    std::fs::write(&garbage, "not a certificate\n").unwrap();
    let missing = tmp.path().join("missing.pem");
    let key = tls_fixture("server.key").display().to_string();
    for (cert, expected) in [
        (missing.display().to_string(), "--tls-cert"),
        (garbage.display().to_string(), "TLS"),
    ] {
        let out = tmp.path().join("run");
        let mut args = algorithm_run_args(&out, "neat", 2, 4);
        args.extend([
            "--listen".into(),
            "127.0.0.1:0".into(),
            "--token".into(),
            "t0ken".into(),
            "--tls-cert".into(),
            cert.clone(),
            "--tls-key".into(),
            key.clone(),
        ]);
        let mut server = Proc::spawn("bad-cert", &binary("bha-server"), &args);
        let status = server.wait(TIMEOUT);
        assert!(!status.success(), "{cert}: the server started");
        let stderr = server.stderr_text();
        assert!(stderr.contains(expected), "{cert}: {stderr}");
        assert!(
            !out.join("config.toml").exists(),
            "{cert}: a run directory was written"
        );
    }
}
