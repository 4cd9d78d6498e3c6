//! `deploy/slurm/` on a real Slurm. Each test brings up a three-node cluster of its own with
//! `deploy/slurm/local-slurm.sh up` (munged, slurmctld and slurmd n1-n3 on 127.0.0.1, all in a
//! temporary directory) and submits `deploy/slurm/bha.sbatch` with the binaries built next to
//! this test (`BHA_BIN_DIR`):
//!
//! 1. `experiments/quick.toml` and a NEAT `evolve` of 20 generations, each on three nodes: the
//!    tables, and generations.csv (wall time aside), best genome and summary, are bit-identical
//!    to the embedded runs;
//! 2. a worker's step killed mid-run (`scancel --signal=KILL` of the step): the script starts
//!    it again, the new worker rejoins and evaluates, and the run is bit-identical;
//! 3. a job time limit too short for the run, twice: Slurm signals the job (`--signal`), the
//!    server stops at its checkpoint, the job requeues itself and its next part resumes; the
//!    three parts end with the uninterrupted run's results, and the log shows each part;
//! 4. a worker with a wrong token in its file, started inside the allocation of a job that
//!    serves TLS: refused, logged by the server, and the run is bit-identical.
//!
//! Faults are timed by the run's own progress (a `generation k/N` line in the job's log), never
//! by sleeps. So that each fault lands mid-run however fast the machine is, the run is frozen
//! (SIGSTOP) while the test waits for what the fault sets off: test 2 freezes the other workers
//! until the restarted one is in, test 3 the server until Slurm's time-limit signal (Slurm
//! looks at time limits every 30 s), test 4 the workers while the intruder knocks. Without Slurm (Debian's
//! slurm-wlm and munge) or root, each test prints a `SKIPPED` line on stderr (visible even when
//! the test passes) and returns. Every command and wait is bounded. With
//! `BHA_TEST_KEEP_SLURM=1` the clusters' directories (logs, job logs, runs) are kept.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use bha_tests::study::{assert_same_tables, quick_spec};
use bha_tests::{
    bin_dir, binary, comparable_summary, run_bounded, run_bounded_ok, run_result, send_signal,
    tls_fixture, Proc, RunResult, Signal, TIMEOUT,
};

/// Bound of one Slurm command (`sbatch`, `scontrol`, `local-slurm.sh up`, ...).
const COMMAND_TIMEOUT: Duration = Duration::from_secs(120);
/// Bound of a whole job, its requeued parts included.
const JOB_TIMEOUT: Duration = Duration::from_secs(900);
/// How often a job's log is read while waiting for a line.
const POLL: Duration = Duration::from_millis(50);
/// How often, while waiting for a log line, the job's state is checked.
const STATE_EVERY: u32 = 20;

/// Generations of the run of [`neat_args`].
const GENERATIONS: u32 = 20;

/// The NEAT run the tests evolve: the built-in morphology, [`GENERATIONS`] generations of 24
/// genomes, seed 3, into `out`.
fn neat_args(out: &Path) -> Vec<String> {
    [
        "evolve",
        "--algorithm",
        "neat",
        "--morphology",
        "builtin:bender",
        "--generations",
        &GENERATIONS.to_string(),
        "--population",
        "24",
        "--seed",
        "3",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

/// What the cluster runs must equal: the NEAT run with embedded workers, made once for all
/// the tests of this file.
struct Reference {
    result: RunResult,
    summary: serde_json::Value,
}

fn reference() -> &'static Reference {
    static REFERENCE: OnceLock<Reference> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("embedded");
        let mut args = neat_args(&out);
        args.extend(["--local-workers".into(), "2".into()]);
        Proc::spawn("embedded", &binary("bha-server"), &args).wait_success(TIMEOUT);
        Reference {
            result: run_result(&out),
            summary: comparable_summary(&out),
        }
    })
}

/// Where a script of `deploy/slurm/` is.
fn script(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../deploy/slurm")
        .join(name)
        .display()
        .to_string()
}

/// Why Slurm cannot be tested here, if it cannot.
fn missing() -> Option<String> {
    let tools = [
        "munged",
        "mungekey",
        "slurmctld",
        "slurmd",
        "sbatch",
        "srun",
        "scontrol",
        "squeue",
        "scancel",
        "sinfo",
    ];
    let absent: Vec<&str> = tools
        .into_iter()
        .filter(|t| {
            !std::process::Command::new("sh")
                .args(["-c", &format!("command -v {t}")])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .collect();
    if !absent.is_empty() {
        return Some(format!(
            "{} not installed (apt-get install slurm-wlm munge)",
            absent.join(", ")
        ));
    }
    let uid = std::process::Command::new("id").arg("-u").output().ok()?;
    if String::from_utf8_lossy(&uid.stdout).trim() != "0" {
        return Some("not root (slurmd must start jobs as their users)".into());
    }
    None
}

/// A cluster of its own, or `None` after printing why this test is skipped. The line goes to
/// the process's stderr directly, past the test harness's capture, so it shows for a passing
/// test too.
fn slurm_or_skip(test: &str) -> Option<Cluster> {
    match missing() {
        None => Some(Cluster::up()),
        Some(why) => {
            let _ = writeln!(
                std::io::stderr(),
                "SKIPPED {test}: {why}; the Slurm batch jobs were not tested"
            );
            None
        }
    }
}

/// A three-node cluster by `local-slurm.sh` in a temporary directory, brought down (its jobs
/// cancelled, its daemons stopped) when dropped.
struct Cluster {
    dir: Option<tempfile::TempDir>,
    root: PathBuf,
    env: Vec<(String, String)>,
}

impl Cluster {
    fn up() -> Cluster {
        // Two clusters starting at once could choose the same free ports.
        static STARTING: Mutex<()> = Mutex::new(());
        let _one = STARTING.lock().unwrap_or_else(|e| e.into_inner());
        let dir = tempfile::Builder::new()
            .prefix("bha-slurm-")
            .tempdir()
            .unwrap();
        let root = dir.path().to_path_buf();
        let out = run_bounded(
            &script("local-slurm.sh"),
            &["up", &root.display().to_string()],
            &[],
            COMMAND_TIMEOUT,
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "local-slurm.sh up failed ({}):\n{stdout}{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        let conf = stdout
            .lines()
            .find_map(|l| l.strip_prefix("export SLURM_CONF="))
            .unwrap_or_else(|| panic!("local-slurm.sh up printed no SLURM_CONF: {stdout}"))
            .to_string();
        std::fs::create_dir_all(root.join("work")).unwrap();
        Cluster {
            dir: Some(dir),
            root,
            env: vec![
                ("SLURM_CONF".into(), conf),
                ("BHA_BIN_DIR".into(), bin_dir().display().to_string()),
                ("RUST_LOG".into(), "info".into()),
            ],
        }
    }

    /// The directory the jobs run in and write to (every node sees it: one machine).
    fn work(&self) -> PathBuf {
        self.root.join("work")
    }

    /// Runs a Slurm command on this cluster that must succeed; returns its stdout.
    fn ok(&self, program: &str, args: &[&str]) -> String {
        self.ok_with(program, args, &[])
    }

    /// As [`Cluster::ok`], with `env` added to the command's environment.
    fn ok_with(&self, program: &str, args: &[&str], env: &[(String, String)]) -> String {
        let mut with = self.env.clone();
        with.extend_from_slice(env);
        run_bounded_ok(program, args, &with, COMMAND_TIMEOUT)
    }

    /// `sbatch --nodes=3 --time=30 bha.sbatch ARGS` in [`Cluster::work`].
    fn submit(&self, args: &[String]) -> Job<'_> {
        self.submit_with_env(&[], args)
    }

    /// As [`Cluster::submit`], with `env` added to what the job gets (sbatch passes its
    /// environment on).
    fn submit_with_env(&self, env: &[(String, String)], args: &[String]) -> Job<'_> {
        let chdir = format!("--chdir={}", self.work().display());
        let batch = script("bha.sbatch");
        let mut all = vec!["--parsable", "--nodes=3", "--time=30", &chdir, &batch];
        all.extend(args.iter().map(String::as_str));
        let stdout = self.ok_with("sbatch", &all, env);
        let id = stdout.trim().split(';').next().unwrap().to_string();
        assert!(
            id.parse::<u64>().is_ok(),
            "sbatch printed no job id: {stdout}"
        );
        Job {
            cluster: self,
            log: self.work().join(format!("bha-{id}.log")),
            id,
        }
    }

    /// A log file of the cluster's daemons (`slurmctld.log`, `jobcomp.log`, ...).
    fn daemon_log(&self, name: &str) -> String {
        std::fs::read_to_string(self.root.join("log").join(name)).unwrap_or_default()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Bounded like every command, but without a panic (this may run while unwinding).
        let down = std::process::Command::new("timeout")
            .args(["--kill-after=5", &COMMAND_TIMEOUT.as_secs().to_string()])
            .arg(script("local-slurm.sh"))
            .arg("down")
            .arg(&self.root)
            .output();
        if !down.as_ref().is_ok_and(|o| o.status.success()) {
            let _ = writeln!(
                std::io::stderr(),
                "warning: local-slurm.sh down {} failed: {down:?}",
                self.root.display()
            );
        }
        if std::env::var_os("BHA_TEST_KEEP_SLURM").is_some() {
            if let Some(dir) = self.dir.take() {
                let _ = writeln!(std::io::stderr(), "kept {}", dir.keep().display());
            }
        }
    }
}

/// The states a job does not leave.
const ENDED: [&str; 9] = [
    "COMPLETED",
    "FAILED",
    "CANCELLED",
    "TIMEOUT",
    "NODE_FAIL",
    "PREEMPTED",
    "OUT_OF_MEMORY",
    "BOOT_FAIL",
    "DEADLINE",
];

/// A submitted batch job and its log (appended to by every part).
struct Job<'c> {
    cluster: &'c Cluster,
    id: String,
    log: PathBuf,
}

/// A step of a job, as `squeue --steps` lists it.
struct Step {
    id: String,
    name: String,
    node: String,
}

impl Job<'_> {
    fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// A field of `scontrol show job` (`JobState`, `RunTime`, `Restarts`, ...).
    fn field(&self, name: &str) -> String {
        let text = self
            .cluster
            .ok("scontrol", &["show", "job", "-o", &self.id]);
        let key = format!("{name}=");
        text.split_whitespace()
            .find_map(|f| f.strip_prefix(&key))
            .unwrap_or_else(|| panic!("no {name} in {text}"))
            .to_string()
    }

    /// Waits until the log holds lines containing `patterns` in this order (each after the
    /// line of the previous one) and returns the line of the last. Fails at once if the job
    /// ends first.
    fn wait_lines(&self, patterns: &[&str], timeout: Duration) -> String {
        let deadline = Instant::now() + timeout;
        let mut polls = 0u32;
        loop {
            let text = self.log_text();
            let mut lines = text.lines();
            let mut found = None;
            for pattern in patterns {
                found = lines.find(|l| l.contains(pattern));
                if found.is_none() {
                    break;
                }
            }
            if let Some(line) = found {
                return line.to_string();
            }
            polls += 1;
            if polls.is_multiple_of(STATE_EVERY) {
                let state = self.field("JobState");
                assert!(
                    !ENDED.contains(&state.as_str()),
                    "job {} ended ({state}) before its log showed {patterns:?}:\n{}",
                    self.id,
                    self.log_text()
                );
            }
            assert!(
                Instant::now() < deadline,
                "job {}'s log showed no {patterns:?} within {timeout:?}:\n{text}",
                self.id
            );
            std::thread::sleep(POLL);
        }
    }

    /// Waits for the job to end and asserts that it completed.
    fn wait_completed(&self) {
        let deadline = Instant::now() + JOB_TIMEOUT;
        loop {
            let state = self.field("JobState");
            if ENDED.contains(&state.as_str()) {
                assert_eq!(
                    state,
                    "COMPLETED",
                    "job {}; its log:\n{}",
                    self.id,
                    self.log_text()
                );
                return;
            }
            assert!(
                Instant::now() < deadline,
                "job {} is {state} after {JOB_TIMEOUT:?}; its log:\n{}",
                self.id,
                self.log_text()
            );
            std::thread::sleep(Duration::from_millis(500));
        }
    }

    /// The job's running steps.
    fn steps(&self) -> Vec<Step> {
        self.cluster
            .ok(
                "squeue",
                &["-h", "--steps", "-j", &self.id, "-o", "%i|%j|%N"],
            )
            .lines()
            .filter_map(|l| {
                let mut f = l.trim().split('|');
                Some(Step {
                    id: f.next()?.to_string(),
                    name: f.next()?.to_string(),
                    node: f.next()?.to_string(),
                })
            })
            .collect()
    }

    /// The ids of the worker steps on n1, n2 and n3.
    fn worker_steps(&self) -> [String; 3] {
        let steps: Vec<Step> = self
            .steps()
            .into_iter()
            .filter(|s| s.name == "bha-worker")
            .collect();
        ["n1", "n2", "n3"].map(|node| {
            let on: Vec<&Step> = steps.iter().filter(|s| s.node == node).collect();
            assert_eq!(on.len(), 1, "one worker step on {node}");
            on[0].id.clone()
        })
    }

    /// Kills the tasks of these steps (`scancel --signal=KILL JOB.STEP...`).
    fn kill_steps(&self, steps: &[&str]) {
        let mut args = vec!["--signal=KILL"];
        args.extend(steps);
        self.cluster.ok("scancel", &args);
    }

    /// Sends a signal to the tasks of every step but the batch script (`scancel
    /// --signal=SIGNAL JOB`), i.e. to every worker at once. (Slurm 22.05 refuses signals other
    /// than SIGKILL to single steps, and sends SIGKILL to the batch script too.)
    fn signal_worker_steps(&self, signal: &str) {
        assert_ne!(signal, "KILL");
        self.cluster
            .ok("scancel", &[&format!("--signal={signal}"), &self.id]);
    }

    /// The URL and the process id of the coordinator, from the log line of the latest part.
    fn coordinator(&self) -> (String, u32) {
        let text = self.log_text();
        let line = text
            .lines()
            .rfind(|l| l.contains("bha.sbatch: coordinator (pid "))
            .unwrap_or_else(|| panic!("no coordinator line in:\n{text}"));
        let pid = line
            .split("(pid ")
            .nth(1)
            .and_then(|r| r.split(')').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no pid in {line:?}"));
        let url = line
            .split(" at ")
            .nth(1)
            .and_then(|r| r.split(';').next())
            .unwrap_or_else(|| panic!("no URL in {line:?}"))
            .to_string();
        (url, pid)
    }

    /// The scheduler's view of this job: its slurmctld log lines (submission, allocation,
    /// requeue, completion), the nodes' slurmd lines (steps launched and ended) and its
    /// job-completion records.
    fn scheduler_log(&self) -> String {
        let id = &self.id;
        let mine = |l: &&str| {
            [
                format!("JobId={id} "),
                format!("JobId={id}."),
                format!("StepId={id}."),
                format!("job_id={id} "),
            ]
            .iter()
            .any(|p| l.contains(p.as_str()))
                || l.ends_with(&format!("JobId={id}"))
        };
        let mut out = String::new();
        for (daemon, file) in [
            ("slurmctld", "slurmctld.log"),
            ("slurmd n1", "slurmd-n1.log"),
            ("slurmd n2", "slurmd-n2.log"),
            ("slurmd n3", "slurmd-n3.log"),
            ("jobcomp", "jobcomp.log"),
        ] {
            for l in self.cluster.daemon_log(file).lines().filter(mine) {
                out.push_str(&format!("{daemon}: {l}\n"));
            }
        }
        out
    }

    /// Prints the job's log and the scheduler's lines about it (shown with --nocapture, or
    /// when the test fails).
    fn report(&self, what: &str) {
        eprintln!(
            "===== {what}: job {} =====\n--- scheduler ---\n{}--- job log ---\n{}",
            self.id,
            self.scheduler_log(),
            self.log_text()
        );
    }
}

/// Seconds of a Slurm duration (`[D-]HH:MM:SS`, `MM:SS`).
fn seconds(duration: &str) -> u64 {
    let (days, clock) = match duration.split_once('-') {
        Some((d, r)) => (d.parse::<u64>().unwrap(), r),
        None => (0, duration),
    };
    days * 86_400
        + clock
            .split(':')
            .fold(0, |acc, f| acc * 60 + f.parse::<u64>().unwrap())
}

/// Asserts the run directory's results equal the embedded reference's.
fn assert_reference(run: &Path, what: &str) {
    let reference = reference();
    assert_eq!(run_result(run), reference.result, "{what}");
    assert_eq!(comparable_summary(run), reference.summary, "{what}");
}

/// The names of the workers the server admitted, in order (`worker joined ... name=NAME`).
fn joined(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| l.contains("worker joined"))
        .filter_map(|l| {
            let rest = &l[l.find("name=")? + 5..];
            Some(rest.split_whitespace().next()?.to_string())
        })
        .collect()
}

#[test]
fn slurm_quick_study_and_neat_run_on_three_nodes_equal_the_embedded_runs() {
    let Some(cluster) =
        slurm_or_skip("slurm_quick_study_and_neat_run_on_three_nodes_equal_the_embedded_runs")
    else {
        return;
    };
    let work = cluster.work();
    let study = work.join("quick");
    let run = work.join("neat");
    let study_job = cluster.submit(&[
        "experiment".into(),
        quick_spec().display().to_string(),
        "--out".into(),
        study.display().to_string(),
    ]);
    let neat_job = cluster.submit(&neat_args(&run));

    // The embedded references, while the jobs run.
    let tmp = tempfile::tempdir().unwrap();
    let embedded = tmp.path().join("quick");
    Proc::spawn(
        "embedded study",
        &binary("bha-server"),
        [
            "experiment",
            &quick_spec().display().to_string(),
            "--out",
            &embedded.display().to_string(),
            "--local-workers",
            "2",
        ],
    )
    .wait_success(TIMEOUT);
    reference();

    study_job.wait_completed();
    neat_job.wait_completed();
    study_job.report("the quick study");
    neat_job.report("the NEAT run");
    assert_same_tables(&embedded, &study, "the quick study on three Slurm nodes");
    assert_reference(&run, "the NEAT run on three Slurm nodes");

    for (job, dir, command) in [
        (&study_job, &study, "experiment"),
        (&neat_job, &run, "evolve"),
    ] {
        let log = job.log_text();
        // Where the run is, how far it got, why it stopped.
        assert!(
            log.contains(&format!(
                "job {} part 1: {command} into {} (a new run); nodes n1 n2 n3 with 1 1 1 CPUs",
                job.id,
                dir.display()
            )),
            "{log}"
        );
        assert!(
            log.contains(&format!("part 1: the run is complete in {}", dir.display())),
            "{log}"
        );
        // One worker per node, one thread each (the job has one CPU per node).
        let mut names = joined(&log);
        names.sort();
        assert_eq!(names, ["n1", "n2", "n3"], "{log}");
    }
    let log = neat_job.log_text();
    assert!(
        log.contains(&format!(
            "(last progress: generation {GENERATIONS}/{GENERATIONS})"
        )),
        "{log}"
    );
}

#[test]
fn slurm_killed_worker_step_is_started_again_and_rejoins() {
    let Some(cluster) = slurm_or_skip("slurm_killed_worker_step_is_started_again_and_rejoins")
    else {
        return;
    };
    let run = cluster.work().join("neat");
    let mut args = neat_args(&run);
    // The other workers are frozen until the restarted one is in: their leases must outlast
    // that.
    args.extend(["--lease-timeout-ms".into(), "60000".into()]);
    let job = cluster.submit(&args);
    job.wait_lines(&["worker joined"; 3], JOB_TIMEOUT);
    let [_, n2, _] = job.worker_steps();
    job.wait_lines(&["generation 3/"], JOB_TIMEOUT);
    // The worker on n2 dies with its leases (as with its node); the others stand still until
    // its step has been started again and has rejoined, so that it does so mid-run however
    // fast the machine is.
    job.signal_worker_steps("STOP");
    job.kill_steps(&[&n2]);
    let line = job.wait_lines(&["the worker step on n2 ended"], JOB_TIMEOUT);
    assert!(line.ends_with("starting it again (restart 1)"), "{line}");
    job.wait_lines(&["worker joined", "name=n2-r1"], JOB_TIMEOUT);
    job.signal_worker_steps("CONT");
    job.wait_completed();
    job.report("a killed worker step");
    assert_reference(&run, "the run whose worker step was killed");

    let log = job.log_text();
    assert_eq!(joined(&log).len(), 4, "{log}");
    assert!(
        log.lines()
            .any(|l| l.contains("worker left") && l.contains("name=n2")),
        "{log}"
    );
    assert!(
        log.contains("part 1: the run is complete in"),
        "one part only:\n{log}"
    );
    // The restarted worker evaluated tasks (the killed one never said how many it had).
    let worker_log = std::fs::read_to_string(run.with_extension("slurm").join("worker-n2.log"))
        .unwrap_or_default();
    let results: Vec<u64> = worker_log
        .lines()
        .filter_map(|l| {
            l.split("stopped results=")
                .nth(1)?
                .split_whitespace()
                .next()?
                .parse()
                .ok()
        })
        .collect();
    assert!(
        matches!(results.as_slice(), [n] if *n > 0),
        "worker-n2.log:\n{worker_log}"
    );
    // The scheduler saw the step killed and a new one launched on n2.
    let scheduler = job.scheduler_log();
    let launched_on_n2 = scheduler
        .lines()
        .filter(|l| l.starts_with("slurmd n2:") && l.contains("launch task StepId="))
        .count();
    assert_eq!(launched_on_n2, 2, "{scheduler}");
}

#[test]
fn slurm_time_limit_signals_checkpoints_requeues_and_resumes_bit_identically() {
    let Some(cluster) =
        slurm_or_skip("slurm_time_limit_signals_checkpoints_requeues_and_resumes_bit_identically")
    else {
        return;
    };
    let run = cluster.work().join("neat");
    let job = cluster.submit(&neat_args(&run));
    // Two cuts: part 1 at generation 3, part 2 two generations after it resumed.
    let mut cut = 3;
    for part in 1..=2 {
        let marker = format!("job {} part {part}:", job.id);
        job.wait_lines(&[&marker, "coordinator (pid "], JOB_TIMEOUT);
        let (_, server) = job.coordinator();
        job.wait_lines(&[&marker, &format!("generation {cut}/")], JOB_TIMEOUT);
        // The run stands still (the server frozen) until Slurm's signal is in, so the cut is
        // mid-run whatever the machine's speed.
        send_signal(server, Signal::Stop);
        // A limit 120-180 s away: within the script's `--signal=B:USR1@180` (plus Slurm's
        // 30 s check period), so the next check signals the job, with time to spare.
        let elapsed = seconds(&job.field("RunTime"));
        let limit = elapsed / 60 + 3;
        cluster.ok(
            "scontrol",
            &[
                "update",
                &format!("JobId={}", job.id),
                &format!("TimeLimit={limit}"),
            ],
        );
        job.wait_lines(&[&marker, "got SIGUSR1"], JOB_TIMEOUT);
        // The next part has the whole limit again.
        cluster.ok(
            "scontrol",
            &["update", &format!("JobId={}", job.id), "TimeLimit=30"],
        );
        send_signal(server, Signal::Cont);
        let resumed = job.wait_lines(
            &[
                &marker,
                &format!("part {part}: stopped at its last checkpoint by SIGUSR1"),
                &format!("job {} part {}:", job.id, part + 1),
                "resuming ",
            ],
            JOB_TIMEOUT,
        );
        // "resuming DIR after generation K of N"
        let after: u32 = resumed
            .split("after generation ")
            .nth(1)
            .and_then(|r| r.split_whitespace().next())
            .and_then(|k| k.parse().ok())
            .unwrap_or_else(|| panic!("no generation in {resumed:?}"));
        assert!(after >= cut, "part {} resumed after {after}", part + 1);
        cut = after + 2;
        assert!(cut < GENERATIONS, "the run is too short for two cuts");
    }
    job.wait_completed();
    job.report("time limits");
    assert_reference(&run, "the run chopped into three parts by its time limit");

    let log = job.log_text();
    for part in 1..=2 {
        assert!(
            log.contains(&format!(
                "part {part}: stopped at its last checkpoint by SIGUSR1 (the time limit is near)"
            )),
            "{log}"
        );
        assert!(
            log.contains(&format!(
                "requeueing job {} so that part {} resumes it",
                job.id,
                part + 1
            )),
            "{log}"
        );
    }
    assert!(log.contains("interrupted after"), "{log}");
    assert!(log.contains("part 3: the run is complete in"), "{log}");
    assert_eq!(job.field("Restarts"), "2");
    // slurmctld requeued it twice and ran it three times.
    let scheduler = job.scheduler_log();
    assert_eq!(
        scheduler
            .matches(&format!("Requeuing JobId={}", job.id))
            .count(),
        2,
        "{scheduler}"
    );
}

#[test]
fn slurm_worker_with_a_wrong_token_file_is_refused_and_the_run_goes_on() {
    let Some(cluster) =
        slurm_or_skip("slurm_worker_with_a_wrong_token_file_is_refused_and_the_run_goes_on")
    else {
        return;
    };
    let run = cluster.work().join("neat");
    let mut args = neat_args(&run);
    // The workers are frozen while the intruder knocks: their leases must outlast that.
    args.extend(["--lease-timeout-ms".into(), "60000".into()]);
    // Over TLS, with the test-only certificates: the intruder gets through TLS, not past the
    // token.
    let ca = tls_fixture("ca.pem").display().to_string();
    let tls = [
        ("BHA_TLS_CERT", tls_fixture("server.pem")),
        ("BHA_TLS_KEY", tls_fixture("server.key")),
        ("BHA_TLS_CA", tls_fixture("ca.pem")),
    ]
    .map(|(k, v)| (k.to_string(), v.display().to_string()));
    let job = cluster.submit_with_env(&tls, &args);
    job.wait_lines(&["coordinator (pid "], JOB_TIMEOUT);
    let (url, _) = job.coordinator();
    assert!(url.starts_with("https://"), "{url}");
    job.wait_lines(&["generation 2/"], JOB_TIMEOUT);
    job.signal_worker_steps("STOP");

    let wrong = cluster.work().join("wrong-token");
    std::fs::write(&wrong, "not-the-job-token\n").unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&wrong, std::fs::Permissions::from_mode(0o600)).unwrap();
    }
    let worker = binary("bha-worker").display().to_string();
    let mut env = cluster.env.clone();
    env.push(("BHA_TOKEN_FILE".into(), wrong.display().to_string()));
    let intruder = run_bounded(
        "srun",
        &[
            &format!("--jobid={}", job.id),
            "--overlap",
            "--nodes=1",
            "--ntasks=1",
            "--nodelist=n2",
            "--job-name=intruder",
            &worker,
            "--server",
            &url,
            "--tls-ca",
            &ca,
            "--name",
            "intruder",
        ],
        &env,
        COMMAND_TIMEOUT,
    );
    job.signal_worker_steps("CONT");
    let stderr = String::from_utf8_lossy(&intruder.stderr);
    eprintln!(
        "===== the intruder (srun --jobid={}) =====\n{stderr}",
        job.id
    );
    assert!(
        !intruder.status.success(),
        "the intruder was not refused:\n{stderr}"
    );
    assert!(
        stderr.contains("refused this worker's token"),
        "the intruder's error:\n{stderr}"
    );
    job.wait_lines(&["refused a worker"], JOB_TIMEOUT);
    job.wait_completed();
    job.report("a wrong token");
    assert_reference(&run, "the run an intruder knocked at");
    let log = job.log_text();
    assert!(log.contains("listening on 0.0.0.0:"), "{log}");
    assert!(log.contains("(TLS)"), "{log}");
    let mut names = joined(&log);
    names.sort();
    assert_eq!(
        names,
        ["n1", "n2", "n3"],
        "only the job's workers joined:\n{log}"
    );
}
