//! `deploy/docker-compose.yml` run for real, with the image `deploy/build-image.sh` makes from
//! the binaries built next to this test (no registry, no pulled image):
//!
//! * three worker containers evolve a short run while one worker container is killed, one is
//!   cut off from the network and reconnected, and the server container is restarted (it
//!   resumes from its checkpoint): the run ends bit-identical to the embedded one, and the
//!   server's log names the lost leases and the re-dispatches;
//! * a worker with a wrong token, in its own container, is refused and the server logs it.
//!
//! Without a Docker engine (or Compose) each test prints a `SKIPPED` line on stderr (visible
//! even when the test passes) and returns. Every project has its own name, network and volume,
//! removed when the test ends, failed or not; every docker command and wait is bounded.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use bha_tests::{bin_dir, binary, run_result, summary, Proc, TIMEOUT};

/// Bound of one docker command.
const COMMAND_TIMEOUT: Duration = Duration::from_secs(180);
/// How often a container's log is read while waiting for a line.
const POLL: Duration = Duration::from_millis(300);
/// A short lease, so the leases of a cut-off worker are re-dispatched soon.
const LEASE_MS: &str = "2000";

/// How Compose is invoked here: `docker compose` (v2) or `docker-compose` (v1).
struct Docker {
    compose: Vec<String>,
}

/// The Docker engine and Compose, or why they are missing.
fn docker() -> Result<&'static Docker, &'static str> {
    static DOCKER: OnceLock<Result<Docker, String>> = OnceLock::new();
    DOCKER
        .get_or_init(|| {
            let ok = |program: &str, args: &[&str]| {
                Command::new(program)
                    .args(args)
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .status()
                    .is_ok_and(|s| s.success())
            };
            if !ok("docker", &["info", "--format", "{{.ServerVersion}}"]) {
                return Err("no Docker engine answers `docker info`".to_string());
            }
            if ok("docker", &["compose", "version"]) {
                return Ok(Docker {
                    compose: vec!["docker".into(), "compose".into()],
                });
            }
            if ok("docker-compose", &["version"]) {
                return Ok(Docker {
                    compose: vec!["docker-compose".into()],
                });
            }
            Err("neither `docker compose` nor `docker-compose` is installed".to_string())
        })
        .as_ref()
        .map_err(String::as_str)
}

/// Docker and Compose, or `None` after printing why this test is skipped. The line goes to
/// the process's stderr directly, past the test harness's capture, so it shows for a passing
/// test too.
fn docker_or_skip(test: &str) -> Option<&'static Docker> {
    match docker() {
        Ok(d) => Some(d),
        Err(why) => {
            let _ = writeln!(
                std::io::stderr(),
                "SKIPPED {test}: {why}; the compose cluster was not tested"
            );
            None
        }
    }
}

/// Runs a command with a bound (coreutils `timeout`), returning its output.
fn run_bounded(program: &str, args: &[&str], env: &[(String, String)]) -> Output {
    let out = Command::new("timeout")
        .arg("--kill-after=5")
        .arg(COMMAND_TIMEOUT.as_secs().to_string())
        .arg(program)
        .args(args)
        .envs(env.iter().map(|(k, v)| (k, v)))
        .env_remove("BHA_TOKEN")
        .stdin(Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {program}: {e}"));
    if out.status.code() == Some(124) {
        panic!("{program} {args:?} did not finish within {COMMAND_TIMEOUT:?}");
    }
    out
}

/// As [`run_bounded`], and it must succeed; returns stdout.
fn run_ok(program: &str, args: &[&str], env: &[(String, String)]) -> String {
    let out = run_bounded(program, args, env);
    assert!(
        out.status.success(),
        "{program} {args:?} failed ({}):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn docker_ok(args: &[&str]) -> String {
    run_ok("docker", args, &[])
}

/// The runtime image, built once per test run from the binaries beside this test. Its tag is
/// unique to this checkout's build directory (build-image.sh replaces the previous one).
fn image() -> &'static str {
    static IMAGE: OnceLock<String> = OnceLock::new();
    IMAGE.get_or_init(|| {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        bin_dir().hash(&mut h);
        let tag = format!("bha-e2e-{:016x}:latest", h.finish());
        let script = deploy_dir().join("build-image.sh");
        let started = Instant::now();
        run_ok(
            &script.display().to_string(),
            &["--bin-dir", &bin_dir().display().to_string(), "--tag", &tag],
            &[],
        );
        let _ = writeln!(
            std::io::stderr(),
            "built the image {tag} in {:.1} s",
            started.elapsed().as_secs_f64()
        );
        tag
    })
}

fn deploy_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy")
}

/// A compose project of its own (name, network, volume), taken down with its volume when
/// dropped, and any extra containers a test started removed.
struct Project {
    docker: &'static Docker,
    name: String,
    env: Vec<(String, String)>,
    extra_containers: Vec<String>,
    _dir: tempfile::TempDir,
}

impl Project {
    /// A project of the compose file with these settings (`BHA_*` variables) and `token`.
    fn new(docker: &'static Docker, token: &str, settings: &[(&str, &str)]) -> Project {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let name = format!(
            "bhae2e{}x{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        );
        let dir = tempfile::tempdir().unwrap();
        let env_file = dir.path().join("bha.env");
        std::fs::write(&env_file, format!("BHA_TOKEN={token}\n")).unwrap();
        // Publish on loopback only, at a port free now.
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let mut env: Vec<(String, String)> = vec![
            ("BHA_IMAGE".into(), image().to_string()),
            ("BHA_ENV_FILE".into(), env_file.display().to_string()),
            ("BHA_BIND".into(), "127.0.0.1".into()),
            ("BHA_PORT".into(), port.to_string()),
        ];
        env.extend(settings.iter().map(|(k, v)| (k.to_string(), v.to_string())));
        Project {
            docker,
            name,
            env,
            extra_containers: Vec::new(),
            _dir: dir,
        }
    }

    fn compose_output(&self, args: &[&str]) -> Output {
        let file = deploy_dir()
            .join("docker-compose.yml")
            .display()
            .to_string();
        let mut all: Vec<&str> = self.docker.compose[1..]
            .iter()
            .map(String::as_str)
            .collect();
        all.extend(["-f", &file, "-p", &self.name]);
        all.extend(args);
        run_bounded(&self.docker.compose[0], &all, &self.env)
    }

    fn compose(&self, args: &[&str]) -> String {
        let out = self.compose_output(args);
        assert!(
            out.status.success(),
            "compose {args:?} failed ({}):\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// The container ids of a service.
    fn containers(&self, service: &str) -> Vec<String> {
        self.compose(&["ps", "-q", service])
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(str::to_string)
            .collect()
    }
}

impl Drop for Project {
    fn drop(&mut self) {
        for c in &self.extra_containers {
            let _ = run_bounded("docker", &["rm", "--force", "--volumes", c], &[]);
        }
        let out = self.compose_output(&["down", "--volumes", "--remove-orphans", "--timeout", "2"]);
        if !out.status.success() {
            let _ = writeln!(
                std::io::stderr(),
                "warning: compose down of {} failed: {}",
                self.name,
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

/// Everything a container has logged (stdout and stderr, across restarts).
fn logs(container: &str) -> String {
    let out = run_bounded("docker", &["logs", container], &[]);
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Waits until the container's log holds `pattern`; panics with the log after `timeout`.
fn wait_log(container: &str, pattern: &str, timeout: Duration) -> String {
    let deadline = Instant::now() + timeout;
    loop {
        let text = logs(container);
        if text.contains(pattern) {
            return text;
        }
        assert!(
            Instant::now() < deadline,
            "no log line containing {pattern:?} within {timeout:?}; the log:\n{text}"
        );
        std::thread::sleep(POLL);
    }
}

/// Waits until the container's healthcheck (`bha-server health`) reports healthy.
fn wait_healthy(container: &str, timeout: Duration) {
    let deadline = Instant::now() + timeout;
    loop {
        let status = docker_ok(&["inspect", "--format", "{{.State.Health.Status}}", container]);
        if status.trim() == "healthy" {
            return;
        }
        assert!(
            Instant::now() < deadline,
            "{container} is {} after {timeout:?}; its log:\n{}",
            status.trim(),
            logs(container)
        );
        std::thread::sleep(POLL);
    }
}

/// The one network a container is attached to.
fn network_of(container: &str) -> String {
    let names = docker_ok(&[
        "inspect",
        "--format",
        "{{range $name, $_ := .NetworkSettings.Networks}}{{$name}} {{end}}",
        container,
    ]);
    let names: Vec<&str> = names.split_whitespace().collect();
    assert_eq!(names.len(), 1, "{container} is on {names:?}");
    names[0].to_string()
}

/// summary.json without what differs between identical runs (wall time, the directory).
fn comparable_summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v = summary(&text);
    for key in ["seconds", "evaluations_per_second", "out"] {
        v.as_object_mut().unwrap().remove(key);
    }
    v
}

const GENERATIONS: u32 = 40;
const POPULATION: u32 = 20;
const SEED: u32 = 5;

#[test]
fn compose_cluster_survives_a_killed_worker_a_partition_and_a_server_restart() {
    let Some(docker) =
        docker_or_skip("compose_cluster_survives_a_killed_worker_a_partition_and_a_server_restart")
    else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();

    // The embedded reference: the compose server's command with these sizes, local workers.
    let reference = tmp.path().join("embedded");
    let reference_run = {
        let out = reference.clone();
        std::thread::spawn(move || {
            let args: Vec<String> = [
                "evolve",
                "--algorithm",
                "neat",
                "--morphology",
                "builtin:bender",
                "--generations",
                &GENERATIONS.to_string(),
                "--population",
                &POPULATION.to_string(),
                "--seed",
                &SEED.to_string(),
                "--local-workers",
                "1",
                "--out",
                &out.display().to_string(),
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            Proc::spawn("embedded", &binary("bha-server"), &args).wait_success(TIMEOUT);
        })
    };

    let generations = GENERATIONS.to_string();
    let population = POPULATION.to_string();
    let seed = SEED.to_string();
    let project = Project::new(
        docker,
        "compose-e2e-token",
        &[
            ("BHA_GENERATIONS", &generations),
            ("BHA_POPULATION", &population),
            ("BHA_SEED", &seed),
            ("BHA_RUN_DIR", "/runs/e2e"),
            ("BHA_LEASE_TIMEOUT_MS", LEASE_MS),
            // Slow workers, so that the faults land in the middle of the run.
            ("BHA_WORKER_CPUS", "0.25"),
        ],
    );
    // Compose starts the workers once the server's healthcheck passes.
    project.compose(&["up", "-d", "--scale", "worker=3"]);
    let server = project
        .containers("server")
        .pop()
        .expect("a server container");
    let workers = project.containers("worker");
    assert_eq!(workers.len(), 3, "{workers:?}");
    let network = network_of(&server);
    let at = |generation: u32| format!("generation {generation}/{GENERATIONS} ");

    // 1. A worker container dies with its tasks in flight.
    wait_log(&server, &at(2), TIMEOUT);
    docker_ok(&["kill", &workers[0]]);

    // 2. Another is cut off from the network: the server cannot hear it, its leases expire
    //    and are re-dispatched; then it is reconnected.
    wait_log(&server, &at(4), TIMEOUT);
    docker_ok(&["network", "disconnect", &network, &workers[1]]);
    wait_log(
        &server,
        "lease expired: re-dispatched",
        Duration::from_secs(60),
    );
    docker_ok(&["network", "connect", &network, &workers[1]]);

    // 3. The server container restarts (SIGTERM, then a new start): it resumes from its
    //    checkpoint, and the workers re-dial.
    let log = logs(&server);
    assert!(
        !log.contains("run complete in"),
        "the run ended before the server restart; make it longer:\n{log}"
    );
    docker_ok(&["restart", "--time", "15", &server]);
    wait_log(&server, "resuming /runs/e2e after generation", TIMEOUT);
    let log = wait_log(&server, "run complete in /runs/e2e", TIMEOUT);

    // The server's log names the lost leases and their re-dispatch.
    assert!(log.contains("lease expired: re-dispatched"), "{log}");
    let redispatched = log.lines().filter(|l| l.contains("re-dispatched")).count();
    assert!(redispatched >= 1, "{log}");
    assert!(
        log.contains("interrupted after"),
        "the restart stopped the run cleanly:\n{log}"
    );

    let clustered = tmp.path().join("compose");
    docker_ok(&[
        "cp",
        &format!("{server}:/runs/e2e"),
        &clustered.display().to_string(),
    ]);
    reference_run.join().expect("the embedded run");
    assert_eq!(run_result(&clustered), run_result(&reference));
    assert_eq!(
        comparable_summary(&clustered),
        comparable_summary(&reference)
    );
}

#[test]
fn compose_server_refuses_a_worker_with_a_wrong_token() {
    let Some(docker) = docker_or_skip("compose_server_refuses_a_worker_with_a_wrong_token") else {
        return;
    };
    let mut project = Project::new(docker, "the-right-token", &[]);
    project.compose(&["up", "-d", "server"]);
    let server = project
        .containers("server")
        .pop()
        .expect("a server container");
    // The healthcheck is `bha-server health` inside the image.
    wait_healthy(&server, Duration::from_secs(120));

    let intruder = format!("{}-intruder", project.name);
    project.extra_containers.push(intruder.clone());
    let network = network_of(&server);
    let out = run_bounded(
        "docker",
        &[
            "run",
            "--name",
            &intruder,
            "--network",
            &network,
            "--env",
            "BHA_TOKEN=a-wrong-token",
            image(),
            "--server",
            "http://server:50051",
            "--name",
            "intruder",
        ],
        &[],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "the intruder was not refused:\n{stderr}"
    );
    assert!(
        stderr.contains("refused this worker's token"),
        "the intruder's error:\n{stderr}"
    );
    wait_log(&server, "refused a worker", Duration::from_secs(30));
}
