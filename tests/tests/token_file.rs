//! `--token-file` (the batch job's way to hand over the token, `deploy/slurm/bha.sbatch`): a
//! server and a worker that read the token from files run an evolution, with the token on
//! neither command line nor in either environment; a worker whose file holds another token is
//! refused, and both sides say so; the files' names are in the errors about them.

use std::path::Path;

use bha_tests::{binary, parse_listening, short_run_args, Proc, TIMEOUT};

const SECRET: &str = "token-from-a-file-4711";

/// What `/proc/PID/FILE` holds (`cmdline`, `environ`: NUL-separated).
fn proc_text(pid: u32, file: &str) -> String {
    String::from_utf8_lossy(&std::fs::read(format!("/proc/{pid}/{file}")).unwrap_or_default())
        .into_owned()
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600)).unwrap();
    }
}

#[test]
fn token_files_admit_the_right_worker_and_refuse_another() {
    let tmp = tempfile::tempdir().unwrap();
    let right = tmp.path().join("token");
    write(&right, &format!("{SECRET}\n"));
    let wrong = tmp.path().join("other-token");
    write(&wrong, "not-the-token\n");
    let right = right.display().to_string();

    let out = tmp.path().join("run");
    let mut args = short_run_args(&out);
    args.extend(
        [
            "--listen",
            "127.0.0.1:0",
            "--local-workers",
            "0",
            "--token-file",
            &right,
        ]
        .map(String::from),
    );
    let mut server = Proc::spawn("server", &binary("bha-server"), &args);
    let line = server.wait_for_stderr("listening on ", TIMEOUT);
    let url = format!("http://{}", parse_listening(&line).expect("an address"));

    let mut intruder = Proc::spawn(
        "intruder",
        &binary("bha-worker"),
        [
            "--server",
            &url,
            "--token-file",
            &wrong.display().to_string(),
        ],
    );
    assert!(!intruder.wait(TIMEOUT).success());
    let refused = intruder.stderr_text();
    assert!(refused.contains("refused this worker's token"), "{refused}");
    server.wait_for_stderr("refused a worker: wrong token", TIMEOUT);

    let worker = Proc::spawn(
        "worker",
        &binary("bha-worker"),
        ["--server", &url, "--token-file", &right, "--threads", "1"],
    );
    server.wait_for_stderr("worker joined", TIMEOUT);
    for (who, pid) in [("server", server.pid()), ("worker", worker.pid())] {
        for file in ["cmdline", "environ"] {
            assert!(
                !proc_text(pid, file).contains(SECRET),
                "the {who}'s {file} holds the token"
            );
        }
    }
    server.wait_success(TIMEOUT);
    assert!(out.join("summary.json").is_file(), "the run completed");
}

#[test]
fn a_missing_or_empty_token_file_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = tmp.path().join("empty-token");
    write(&empty, "\n");
    let missing = tmp.path().join("no-such-token");
    for file in [&empty, &missing] {
        let name = file.display().to_string();
        let out = tmp.path().join("never");
        let mut args = short_run_args(&out);
        args.extend(["--listen", "127.0.0.1:0", "--token-file", &name].map(String::from));
        let mut server = Proc::spawn("server", &binary("bha-server"), &args);
        assert!(!server.wait(TIMEOUT).success());
        let stderr = server.stderr_text();
        assert!(
            stderr.contains(&format!("--token-file: {name}")),
            "{stderr}"
        );
        assert!(!out.exists(), "nothing was written");

        let mut worker = Proc::spawn(
            "worker",
            &binary("bha-worker"),
            ["--server", "http://127.0.0.1:9", "--token-file", &name],
        );
        assert!(!worker.wait(TIMEOUT).success());
        let stderr = worker.stderr_text();
        assert!(
            stderr.contains(&format!("--token-file: {name}")),
            "{stderr}"
        );
    }
}
