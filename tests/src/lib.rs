//! Helpers for the end-to-end tests in `tests/tests/`: find the built `bha-server` and
//! `bha-worker` binaries, start them as real processes on 127.0.0.1, read what they print,
//! signal them (`kill -9`, `SIGSTOP`), and always clean up: a [`Proc`] kills its process when
//! dropped, so a failing test leaves nothing running.
//!
//! Every wait is bounded by a timeout (a safety net against hangs, not a speed assertion); how
//! a fault test makes its faults land whatever the machine's speed is [`open_ended`].

pub mod http;
pub mod open_ended;
pub mod rogue;
pub mod seed_corpus;
pub mod study;

use std::ffi::OsStr;
use std::io::{BufRead, BufReader, Read};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Upper bound for any single wait of a test (process start, a run to finish).
pub const TIMEOUT: Duration = Duration::from_secs(300);

/// The token the end-to-end clusters share.
pub const TOKEN: &str = "e2e-test-token";

/// The directory that holds the built binaries: `target/<profile>/`, the parent of the
/// `deps/` directory the running test executable lives in.
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable has a path");
    let deps = exe.parent().expect("the test executable is in a directory");
    match deps.file_name() {
        Some(n) if n == "deps" => deps.parent().unwrap_or(deps).to_path_buf(),
        _ => deps.to_path_buf(),
    }
}

/// The path of a built binary of this workspace (`bha-server`, `bha-worker`).
///
/// # Panics
/// If it has not been built, with a message that says how to build it.
pub fn binary(name: &str) -> PathBuf {
    let path = bin_dir().join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    assert!(
        path.is_file(),
        "{} not found: run the end-to-end tests with `cargo test --workspace` (it builds \
         bha-server and bha-worker next to the test executables)",
        path.display()
    );
    path
}

/// A file of the paper's data (`relative` as in `../shared`: `morphologies/catheter_1.json`,
/// `reference/…`), found by [`bha_paper_data`] (`BHA_PAPER_DATA`, else `../shared` beside the
/// checkout). A test that reads it starts with `bha_paper_data::test_files([...])`, which skips
/// it when the data is absent (and fails it under CI).
///
/// # Panics
/// If the file is missing, saying where the data comes from.
pub fn shared(relative: &str) -> PathBuf {
    bha_paper_data::path(relative)
}

/// The morphology of the end-to-end runs: the project's BHA 8 (`data/morphologies/bha_8.json`,
/// 956 voxels with holes, a paper-format file of the project's own), so they need none of the
/// paper's data.
pub fn run_morphology() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/morphologies/bha_8.json")
}

/// Lines a process printed on one stream, collected by a reader thread.
#[derive(Default)]
struct Lines {
    state: Mutex<LinesState>,
    changed: Condvar,
}

#[derive(Default)]
struct LinesState {
    lines: Vec<String>,
    closed: bool,
}

impl Lines {
    fn collect(stream: impl Read + Send + 'static, echo: Option<String>) -> Arc<Self> {
        let lines = Arc::new(Self::default());
        let sink = Arc::clone(&lines);
        std::thread::spawn(move || {
            for line in BufReader::new(stream).lines() {
                let Ok(line) = line else { break };
                if let Some(prefix) = &echo {
                    // Shown by the test harness only when the test fails.
                    eprintln!("[{prefix}] {line}");
                }
                let mut st = sink.state.lock().unwrap();
                st.lines.push(line);
                sink.changed.notify_all();
            }
            sink.state.lock().unwrap().closed = true;
            sink.changed.notify_all();
        });
        lines
    }

    /// Waits for a line, from index `from` on, that `matches`.
    fn wait_for(
        &self,
        from: usize,
        matches: impl Fn(&str) -> bool,
        timeout: Duration,
    ) -> Option<(usize, String)> {
        let deadline = Instant::now() + timeout;
        let mut st = self.state.lock().unwrap();
        loop {
            if let Some((i, l)) = st
                .lines
                .iter()
                .enumerate()
                .skip(from)
                .find(|(_, l)| matches(l))
            {
                return Some((i, l.clone()));
            }
            let now = Instant::now();
            if st.closed || now >= deadline {
                return None;
            }
            st = self.changed.wait_timeout(st, deadline - now).unwrap().0;
        }
    }

    /// Waits until the stream is closed (the process exited and the pipe is drained).
    fn wait_closed(&self, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        let mut st = self.state.lock().unwrap();
        while !st.closed {
            let now = Instant::now();
            if now >= deadline {
                return;
            }
            st = self.changed.wait_timeout(st, deadline - now).unwrap().0;
        }
    }

    fn text(&self) -> String {
        self.state.lock().unwrap().lines.join("\n")
    }
}

/// A signal the tests send with `kill(1)`.
#[derive(Clone, Copy, Debug)]
pub enum Signal {
    /// SIGKILL: the process dies at once, with whatever it had in flight.
    Kill,
    /// SIGSTOP: the process freezes; its connections stay open but nothing is answered.
    Stop,
    /// SIGCONT: a stopped process runs again.
    Cont,
    /// SIGTERM: a graceful stop.
    Term,
}

impl Signal {
    fn name(self) -> &'static str {
        match self {
            Signal::Kill => "KILL",
            Signal::Stop => "STOP",
            Signal::Cont => "CONT",
            Signal::Term => "TERM",
        }
    }
}

/// Sends a signal to a process of this machine with `kill -s` (a [`Proc`] has
/// [`Proc::signal`]; this is for processes a test did not start itself).
///
/// # Panics
/// If `kill` cannot be run or reports an error.
pub fn send_signal(pid: u32, signal: Signal) {
    let status = Command::new("kill")
        .arg("-s")
        .arg(signal.name())
        .arg(pid.to_string())
        .status()
        .expect("run kill(1)");
    assert!(status.success(), "kill -s {} {pid} failed", signal.name());
}

/// A child process started by a test, killed (and reaped) when dropped.
pub struct Proc {
    name: String,
    child: Child,
    stdout: Arc<Lines>,
    stderr: Arc<Lines>,
    exited: Option<ExitStatus>,
}

impl Proc {
    /// Starts `program` with `args`; `name` labels its echoed output.
    pub fn spawn<I, S>(name: &str, program: &Path, args: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let mut child = Command::new(program)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .env_remove("BHA_TOKEN")
            .env("RUST_LOG", "info")
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", program.display()));
        let stdout = Lines::collect(child.stdout.take().expect("piped stdout"), None);
        let stderr = Lines::collect(
            child.stderr.take().expect("piped stderr"),
            Some(name.to_string()),
        );
        Self {
            name: name.to_string(),
            child,
            stdout,
            stderr,
            exited: None,
        }
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Waits until the process prints a stderr line containing `pattern` and returns it.
    ///
    /// # Panics
    /// If the process closes stderr (exits) or the timeout passes first; the message holds
    /// everything it printed.
    pub fn wait_for_stderr(&self, pattern: &str, timeout: Duration) -> String {
        self.wait_for_stderr_from(0, pattern, timeout).1
    }

    /// As [`Proc::wait_for_stderr`], looking only at lines from index `from` on; returns the
    /// index of the matching line too.
    pub fn wait_for_stderr_from(
        &self,
        from: usize,
        pattern: &str,
        timeout: Duration,
    ) -> (usize, String) {
        self.wait_for_stderr_where(from, &format!("containing {pattern:?}"), timeout, |l| {
            l.contains(pattern)
        })
    }

    /// As [`Proc::wait_for_stderr_from`], for a line that `matches` (`what` describes it in
    /// the panic message).
    pub fn wait_for_stderr_where(
        &self,
        from: usize,
        what: &str,
        timeout: Duration,
        matches: impl Fn(&str) -> bool,
    ) -> (usize, String) {
        self.stderr
            .wait_for(from, matches, timeout)
            .unwrap_or_else(|| {
                panic!(
                    "{} printed no line {what}; its stderr:\n{}",
                    self.name,
                    self.stderr.text()
                )
            })
    }

    /// Everything the process printed on stderr so far.
    pub fn stderr_text(&self) -> String {
        self.stderr.text()
    }

    /// Everything the process printed on stdout so far.
    pub fn stdout_text(&self) -> String {
        self.stdout.text()
    }

    /// Sends a signal with `kill -s`.
    ///
    /// # Panics
    /// If `kill` cannot be run or reports an error.
    pub fn signal(&self, signal: Signal) {
        send_signal(self.pid(), signal);
    }

    /// Waits for the process to exit, at most `timeout`, and returns its exit status.
    ///
    /// # Panics
    /// If it is still running after the timeout (it is then killed), with its stderr.
    pub fn wait(&mut self, timeout: Duration) -> ExitStatus {
        if let Some(s) = self.exited {
            return s;
        }
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                self.exited = Some(status);
                // Let the reader threads drain the pipes.
                self.stdout.wait_closed(Duration::from_secs(5));
                self.stderr.wait_closed(Duration::from_secs(5));
                return status;
            }
            if Instant::now() >= deadline {
                let _ = self.child.kill();
                let _ = self.child.wait();
                panic!(
                    "{} did not exit within {timeout:?}; its stderr:\n{}",
                    self.name,
                    self.stderr.text()
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Waits for a successful exit and returns stdout.
    ///
    /// # Panics
    /// If the process fails or times out, with its stderr.
    pub fn wait_success(&mut self, timeout: Duration) -> String {
        let status = self.wait(timeout);
        assert!(
            status.success(),
            "{} exited with {status}; its stderr:\n{}",
            self.name,
            self.stderr.text()
        );
        self.stdout_text()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if self.exited.is_none() {
            // SIGKILL also ends a stopped process.
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The designer of the end-to-end runs.
pub const ALGORITHM: &str = "neat";

/// The arguments of the short, deterministic run the end-to-end tests share:
/// 5 generations of 20 genomes on [`run_morphology`], seed 7.
pub fn short_run_args(out: &Path) -> Vec<String> {
    run_args(out, 5, 20)
}

/// The arguments of a run like [`short_run_args`] with other sizes.
pub fn run_args(out: &Path, generations: u32, population: u32) -> Vec<String> {
    algorithm_run_args(out, ALGORITHM, generations, population)
}

/// The arguments of a run like [`run_args`] with another designer (`neat`, `hyperneat`, `ga`).
pub fn algorithm_run_args(
    out: &Path,
    algorithm: &str,
    generations: u32,
    population: u32,
) -> Vec<String> {
    vec![
        "evolve".into(),
        "--algorithm".into(),
        algorithm.into(),
        "--morphology".into(),
        run_morphology().display().to_string(),
        "--generations".into(),
        generations.to_string(),
        "--population".into(),
        population.to_string(),
        "--seed".into(),
        "7".into(),
        "--format".into(),
        "json".into(),
        "--out".into(),
        out.display().to_string(),
    ]
}

/// Starts `bha-server` with `args` plus `--listen 127.0.0.1:0 --token TOKEN` and a short
/// lease timeout (`lease_timeout_ms`), and waits for its `listening on ADDR` line.
pub fn start_server(args: &[String], lease_timeout_ms: u64) -> (Proc, SocketAddr) {
    let mut all = args.to_vec();
    all.extend([
        "--listen".into(),
        "127.0.0.1:0".into(),
        "--token".into(),
        TOKEN.into(),
        "--lease-timeout-ms".into(),
        lease_timeout_ms.to_string(),
    ]);
    let server = Proc::spawn("server", &binary("bha-server"), &all);
    let line = server.wait_for_stderr("listening on ", TIMEOUT);
    let addr = parse_listening(&line)
        .unwrap_or_else(|| panic!("cannot read the address in the server's line {line:?}"));
    (server, addr)
}

/// The address in a `listening on ADDR` line.
pub fn parse_listening(line: &str) -> Option<SocketAddr> {
    let rest = &line[line.find("listening on ")? + "listening on ".len()..];
    rest.split_whitespace().next()?.parse().ok()
}

/// Starts a `bha-worker` that dials `addr` with the shared token and runs `threads`
/// simulations at once.
pub fn start_worker(name: &str, addr: SocketAddr, threads: usize) -> Proc {
    start_worker_with(name, &format!("http://{addr}"), threads, &[])
}

/// Starts a `bha-worker` that dials `url` with the shared token, runs `threads` simulations at
/// once and gets the `extra` arguments too (e.g. `--tls-ca FILE`). The server's log calls it
/// `name` (`--name`).
pub fn start_worker_with(name: &str, url: &str, threads: usize, extra: &[String]) -> Proc {
    let mut args = vec![
        "--server".to_string(),
        url.to_string(),
        "--token".into(),
        TOKEN.into(),
        "--threads".into(),
        threads.to_string(),
        "--name".into(),
        name.into(),
    ];
    args.extend_from_slice(extra);
    Proc::spawn(name, &binary("bha-worker"), args)
}

/// A file of the test-only TLS fixtures (`tests/fixtures/tls/`).
pub fn tls_fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/tls")
        .join(name)
}

/// What must be identical between two runs of the same config and seed: `generations.csv`
/// without its wall-time column, and the best genome file.
#[derive(Debug, PartialEq, Eq)]
pub struct RunResult {
    /// `generations.csv` with the `seconds` column removed.
    pub generations: String,
    /// `best_genome.json` as written.
    pub best_genome: String,
}

/// Reads the comparable results of a finished run directory.
///
/// # Panics
/// If a file is missing or `generations.csv` has no `seconds` column.
pub fn run_result(dir: &Path) -> RunResult {
    let csv = std::fs::read_to_string(dir.join("generations.csv"))
        .unwrap_or_else(|e| panic!("{}/generations.csv: {e}", dir.display()));
    let best_genome = std::fs::read_to_string(dir.join("best_genome.json"))
        .unwrap_or_else(|e| panic!("{}/best_genome.json: {e}", dir.display()));
    RunResult {
        generations: drop_column(&csv, "seconds"),
        best_genome,
    }
}

/// A CSV text without the named column.
///
/// # Panics
/// If the header has no such column.
pub fn drop_column(csv: &str, column: &str) -> String {
    let mut lines = csv.lines();
    let header = lines.next().unwrap_or_default();
    let idx = header
        .split(',')
        .position(|c| c == column)
        .unwrap_or_else(|| panic!("no column {column:?} in {header:?}"));
    std::iter::once(header)
        .chain(lines)
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != idx)
                .map(|(_, f)| f)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A TOML file's text (`config.toml`, `experiment.toml`) without its `[provenance]` table: the
/// build and the machine that wrote it (a container may see fewer cores than its host), which
/// identical runs need not share.
pub fn without_provenance(toml: &str) -> String {
    let mut inside = false;
    toml.lines()
        .filter(|line| {
            if line.starts_with('[') {
                inside = *line == "[provenance]" || line.starts_with("[provenance.");
            }
            !inside
        })
        .collect::<Vec<_>>()
        .join("\n")
        .trim_end()
        .to_owned()
}

/// `summary.json` of a finished run directory without what differs between identical runs
/// (wall time, the directory, the build and machine that wrote it).
///
/// # Panics
/// If the file is missing or not one JSON object.
pub fn comparable_summary(dir: &Path) -> serde_json::Value {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut v = summary(&text);
    for key in ["seconds", "evaluations_per_second", "out", "provenance"] {
        v.as_object_mut().unwrap().remove(key);
    }
    v
}

/// Runs a command to its end, at most `timeout` (coreutils `timeout`, which kills it after
/// that), with `env` added and `BHA_TOKEN` removed, and returns its output.
///
/// # Panics
/// If it cannot be started or is still running after the timeout.
pub fn run_bounded(
    program: &str,
    args: &[&str],
    env: &[(String, String)],
    timeout: Duration,
) -> std::process::Output {
    let out = Command::new("timeout")
        .arg("--kill-after=5")
        .arg(timeout.as_secs().max(1).to_string())
        .arg(program)
        .args(args)
        .envs(env.iter().map(|(k, v)| (k, v)))
        .env_remove("BHA_TOKEN")
        .stdin(Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {program}: {e}"));
    if out.status.code() == Some(124) {
        panic!("{program} {args:?} did not finish within {timeout:?}");
    }
    out
}

/// As [`run_bounded`], and it must succeed; returns its stdout.
///
/// # Panics
/// As [`run_bounded`], and if the command fails (with its stdout and stderr).
pub fn run_bounded_ok(
    program: &str,
    args: &[&str],
    env: &[(String, String)],
    timeout: Duration,
) -> String {
    let out = run_bounded(program, args, env, timeout);
    assert!(
        out.status.success(),
        "{program} {args:?} failed ({}):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Parses the one JSON object a `--format json` run printed on stdout.
///
/// # Panics
/// If stdout is not one JSON object.
pub fn summary(stdout: &str) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_str(stdout.trim())
        .unwrap_or_else(|e| panic!("stdout is not one JSON object ({e}): {stdout}"));
    assert!(v.is_object(), "stdout is not a JSON object: {stdout}");
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drop_column_removes_only_that_column() {
        let csv = "a,seconds,b\n1,0.5,2\n3,0.7,4\n";
        assert_eq!(drop_column(csv, "seconds"), "a,b\n1,2\n3,4");
    }

    #[test]
    fn parses_the_listening_line() {
        assert_eq!(
            parse_listening("2026-01-01 INFO listening on 127.0.0.1:4321 (token required)"),
            Some("127.0.0.1:4321".parse().unwrap())
        );
        assert_eq!(parse_listening("starting"), None);
    }

    #[test]
    fn a_dropped_proc_is_killed() {
        let p = Proc::spawn("sleeper", Path::new("sleep"), ["30"]);
        let pid = p.pid();
        p.signal(Signal::Stop);
        drop(p);
        let alive = Command::new("kill")
            .args(["-0", &pid.to_string()])
            .stderr(Stdio::null())
            .status()
            .unwrap()
            .success();
        assert!(!alive, "process {pid} survived its Proc");
    }

    #[test]
    fn waits_for_a_printed_line() {
        let mut p = Proc::spawn(
            "echo",
            Path::new("sh"),
            ["-c", "echo one >&2; echo two >&2"],
        );
        assert_eq!(p.wait_for_stderr("tw", TIMEOUT), "two");
        assert!(p.wait(TIMEOUT).success());
        assert_eq!(p.stderr_text(), "one\ntwo");
    }
}
