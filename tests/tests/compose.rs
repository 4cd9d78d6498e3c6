//! `deploy/docker-compose.yml` run for real, with the image `deploy/build-image.sh` makes from
//! the binaries built next to this test (no registry, no pulled image):
//!
//! * three worker containers evolve a run while one worker container is killed, one is cut off
//!   from the network and reconnected, and the server container is restarted (it resumes from
//!   its checkpoint): the server's log names each fault, and the run is bit-identical to the
//!   embedded one;
//! * a worker with a wrong token, in its own container, is refused and the server logs it.
//!
//! **How the faults land** (the pattern of `bha_tests::open_ended`; copy it): the run is
//! open-ended, so it is still going whatever the machine's speed or the containers' CPU limit
//! (`BHA_WORKER_CPUS` comes from the environment, `0` for none). Each step is set off by a line
//! of the server's log and waits for the line that shows it took effect:
//!
//! 1. `generation 2/…`: `docker kill` a worker, then wait for `worker left`;
//! 2. `docker network disconnect` another, wait for `lease expired: re-dispatched`, reconnect;
//! 3. `docker restart` the server, wait for `interrupted after N …` and `resuming … after
//!    generation N`;
//! 4. `generation N+1/…` (evaluated after the resume): the test ends the run (`docker stop`),
//!    and its completed generations are compared with the same generations of the embedded
//!    run, ended the same way.
//!
//! No sleep and no timing: every wait is for a log line, bounded only as a safety net.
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

use bha_tests::open_ended::{
    about_worker, assert_same_prefix, completed_generations, worker_field, Reference,
    OPEN_ENDED_GENERATIONS,
};
use bha_tests::{bin_dir, TIMEOUT};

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
    bha_tests::run_bounded(program, args, env, COMMAND_TIMEOUT)
}

/// As [`run_bounded`], and it must succeed; returns stdout.
fn run_ok(program: &str, args: &[&str], env: &[(String, String)]) -> String {
    bha_tests::run_bounded_ok(program, args, env, COMMAND_TIMEOUT)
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

/// Waits until the container's log holds `nth` (from 1) lines that `matches`, and returns that
/// line; panics with the log after `timeout` (`what` names the line).
fn wait_for(
    container: &str,
    what: &str,
    nth: usize,
    timeout: Duration,
    matches: impl Fn(&str) -> bool,
) -> String {
    let deadline = Instant::now() + timeout;
    loop {
        let text = logs(container);
        if let Some(line) = text.lines().filter(|l| matches(l)).nth(nth - 1) {
            return line.to_string();
        }
        assert!(
            Instant::now() < deadline,
            "no line {nth} {what} within {timeout:?}; the log:\n{text}"
        );
        std::thread::sleep(POLL);
    }
}

/// As [`wait_for`], for a line containing `pattern`.
fn wait_line(container: &str, pattern: &str, nth: usize, timeout: Duration) -> String {
    wait_for(
        container,
        &format!("containing {pattern:?}"),
        nth,
        timeout,
        |l| l.contains(pattern),
    )
}

/// The first line of the server's log containing `pattern` about the worker with this id.
fn worker_line(server: &str, pattern: &str, id: &str) -> String {
    wait_for(
        server,
        &format!("containing {pattern:?} about worker {id}"),
        1,
        TIMEOUT,
        |l| about_worker(l, pattern, id),
    )
}

/// The id the server gave the worker in `container`: that of the last `worker joined` line
/// whose peer address is the container's.
fn worker_id(server: &str, container: &str) -> String {
    let ip = docker_ok(&[
        "inspect",
        "--format",
        "{{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}",
        container,
    ]);
    let peer = format!("peer=Some({}:", ip.trim());
    let joined = |l: &str| l.contains("worker joined") && l.contains(&peer);
    wait_for(
        server,
        &format!("of a worker joined from {peer}"),
        1,
        TIMEOUT,
        joined,
    );
    // Its latest session, should it have joined more than once.
    let log = logs(server);
    let line = log.lines().rfind(|l| joined(l)).unwrap();
    worker_field(line)
        .unwrap_or_else(|| panic!("no worker id in {line:?}"))
        .to_string()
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

const GENERATIONS: u32 = OPEN_ENDED_GENERATIONS;
const POPULATION: u32 = 20;
const SEED: u32 = 5;

/// The number after `marker` in `line` (`resuming … after generation 7 of …` → 7).
fn number_after(line: &str, marker: &str) -> usize {
    line.split(marker)
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no number after {marker:?} in {line:?}"))
}

/// The CPU limit Docker gave a container, as the worker's start-up line says it: `0.25 CPUs`,
/// or `no limit`.
fn cpu_limit_of(container: &str) -> String {
    let nano: u64 = docker_ok(&["inspect", "--format", "{{.HostConfig.NanoCpus}}", container])
        .trim()
        .parse()
        .expect("NanoCpus is a number");
    if nano == 0 {
        "no limit".to_string()
    } else {
        format!("{} CPUs", nano as f64 / 1e9)
    }
}

#[test]
fn compose_cluster_survives_a_killed_worker_a_partition_and_a_server_restart() {
    let Some(docker) =
        docker_or_skip("compose_cluster_survives_a_killed_worker_a_partition_and_a_server_restart")
    else {
        return;
    };
    let started = Instant::now();
    let tmp = tempfile::tempdir().unwrap();
    let generations = GENERATIONS.to_string();
    let population = POPULATION.to_string();
    let seed = SEED.to_string();

    // The embedded reference: the compose server's command, local workers, beside the cluster.
    let embedded = tmp.path().join("embedded");
    let reference = Reference::start(
        &[
            "evolve",
            "--algorithm",
            "neat",
            "--morphology",
            "builtin:bender",
            "--generations",
            &generations,
            "--population",
            &population,
            "--seed",
            &seed,
            "--out",
            &embedded.display().to_string(),
        ]
        .map(String::from),
        &embedded,
    );

    let project = Project::new(
        docker,
        "compose-e2e-token",
        &[
            ("BHA_GENERATIONS", &generations),
            ("BHA_POPULATION", &population),
            ("BHA_SEED", &seed),
            ("BHA_RUN_DIR", "/runs/e2e"),
            ("BHA_LEASE_TIMEOUT_MS", LEASE_MS),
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
    let at = |generation: usize| format!("generation {generation}/{GENERATIONS} ");

    // Each worker says what its container's CPU limit gave it.
    let mut seen = Vec::new();
    for w in &workers {
        let line = wait_line(w, "starting: ", 1, TIMEOUT);
        let limit = format!("CPU limit: {}", cpu_limit_of(w));
        assert!(line.contains(&limit), "{line}\nexpected {limit:?}");
        seen.push(line);
    }

    let (killed, cut_off) = (
        worker_id(&server, &workers[0]),
        worker_id(&server, &workers[1]),
    );

    // 1. A worker container dies with the run in full swing.
    wait_line(&server, &at(2), 1, TIMEOUT);
    docker_ok(&["kill", &workers[0]]);
    seen.push(worker_line(&server, "worker left", &killed));

    // 2. Another is cut off from the network: the server cannot hear it, its leases expire
    //    and are re-dispatched; then it is reconnected.
    docker_ok(&["network", "disconnect", &network, &workers[1]]);
    seen.push(worker_line(
        &server,
        "lease expired: re-dispatched",
        &cut_off,
    ));
    docker_ok(&["network", "connect", &network, &workers[1]]);

    // 3. The server container restarts (SIGTERM, then a new start): it stops after its
    //    checkpoint, resumes from it, and the workers re-dial.
    docker_ok(&["restart", "--time", "15", &server]);
    let interrupted = wait_line(&server, "interrupted after", 1, TIMEOUT);
    let resumed = wait_line(&server, "resuming /runs/e2e after generation", 1, TIMEOUT);
    let done = number_after(&interrupted, "interrupted after ");
    assert_eq!(
        number_after(&resumed, "after generation "),
        done,
        "{resumed}"
    );
    seen.extend([interrupted, resumed]);

    // 4. A generation evaluated after the resume; then the test ends the run.
    seen.push(wait_line(&server, &at(done + 1), 1, TIMEOUT));
    docker_ok(&["stop", "--time", "15", &server]);
    seen.push(wait_line(&server, "interrupted after", 2, TIMEOUT));

    let clustered = tmp.path().join("compose");
    docker_ok(&[
        "cp",
        &format!("{server}:/runs/e2e"),
        &clustered.display().to_string(),
    ]);
    let completed = completed_generations(&clustered).len();
    assert!(
        completed > done,
        "{completed} generations, {done} before the restart"
    );
    let embedded = reference.end_after(completed);
    let compared = assert_same_prefix(&clustered, &embedded);
    let _ = writeln!(
        std::io::stderr(),
        "compose faults landed ({compared} generations bit-identical to the embedded run, {:.0} s):\n  {}",
        started.elapsed().as_secs_f64(),
        seen.join("\n  ")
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
    wait_line(&server, "refused a worker", 1, Duration::from_secs(30));
}
