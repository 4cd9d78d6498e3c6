//! The deployment files are checked against the binaries: `deploy/docker-compose.yml` and the
//! Kubernetes manifests parse as YAML, and every command-line flag, environment variable, port
//! and probe they use exists in the `--help` (and the defaults) of the `bha-server` and
//! `bha-worker` built next to this test, so a renamed flag breaks this test instead of a user's
//! cluster. Needs no Docker engine.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use bha_tests::binary;
use serde_norway::Value;

/// A file of `deploy/`.
fn deploy(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../deploy")
        .join(relative)
}

fn read(relative: &str) -> String {
    let path = deploy(relative);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every YAML document of a file (documents are separated by `---` lines).
fn yaml_documents(relative: &str) -> Vec<Value> {
    let text = read(relative);
    let mut docs = vec![String::new()];
    for line in text.lines() {
        if line.trim_end() == "---" {
            docs.push(String::new());
        } else {
            let doc = docs.last_mut().unwrap();
            doc.push_str(line);
            doc.push('\n');
        }
    }
    docs.iter()
        .filter(|d| {
            d.lines()
                .any(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        })
        .map(|d| {
            serde_norway::from_str::<Value>(d).unwrap_or_else(|e| panic!("deploy/{relative}: {e}"))
        })
        .collect()
}

/// The `--help` text of a binary's (sub)command.
fn help(bin: &str, command: &[&str]) -> String {
    let out = Command::new(binary(bin))
        .args(command)
        .arg("--help")
        .output()
        .unwrap_or_else(|e| panic!("run {bin}: {e}"));
    assert!(out.status.success(), "{bin} {command:?} --help failed");
    String::from_utf8(out.stdout).expect("help is UTF-8")
}

/// The long flags (`--name`) a text mentions.
fn flags_in(text: &str) -> BTreeSet<String> {
    let mut flags = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("--") {
        let tail = &rest[i + 2..];
        let name: String = tail
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '-')
            .collect();
        let before = rest[..i].chars().last();
        if !name.is_empty()
            && name.starts_with(|c: char| c.is_ascii_lowercase())
            && !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '-')
        {
            flags.insert(format!("--{name}"));
        }
        rest = &tail[name.len()..];
    }
    flags
}

/// The flags of `args` (values and positional words skipped).
fn flags_of(args: &[String]) -> Vec<String> {
    args.iter()
        .filter(|a| a.starts_with("--"))
        .map(|a| a.split('=').next().unwrap().to_string())
        .collect()
}

fn assert_flags_exist(args: &[String], help: &str, what: &str) {
    let known = flags_in(help);
    for flag in flags_of(args) {
        assert!(
            known.contains(&flag),
            "{what} uses {flag}, which is not in the binary's --help:\n{help}"
        );
    }
}

/// The value after `flag` in `args`.
fn value_of<'a>(args: &'a [String], flag: &str) -> &'a str {
    let i = args
        .iter()
        .position(|a| a == flag)
        .unwrap_or_else(|| panic!("no {flag} in {args:?}"));
    args.get(i + 1)
        .unwrap_or_else(|| panic!("{flag} has no value in {args:?}"))
}

/// A compose value with its `${NAME:-default}` references replaced by their defaults (what
/// `docker compose up` uses with no settings).
fn with_defaults(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find("${") {
        out.push_str(&rest[..i]);
        let end = rest[i..].find('}').expect("an unclosed ${") + i;
        let inner = &rest[i + 2..end];
        match inner.split_once(":-") {
            Some((_, default)) => out.push_str(default),
            None => panic!("${{{inner}}} has no default"),
        }
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    out
}

fn strings(value: &Value) -> Vec<String> {
    value
        .as_sequence()
        .unwrap_or_else(|| panic!("not a list: {value:?}"))
        .iter()
        .map(|v| match v {
            Value::String(s) => s.clone(),
            Value::Number(n) => n.to_string(),
            other => panic!("not a string: {other:?}"),
        })
        .collect()
}

fn get<'a>(value: &'a Value, path: &[&str]) -> &'a Value {
    path.iter().fold(value, |v, key| {
        v.get(*key)
            .unwrap_or_else(|| panic!("no {key:?} (of {path:?}) in {v:?}"))
    })
}

fn text(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        other => panic!("not a scalar: {other:?}"),
    }
}

/// The port of `HOST:PORT` or `scheme://HOST:PORT`.
fn port_of(addr: &str) -> u16 {
    let tail = addr.rsplit(':').next().unwrap();
    tail.trim_end_matches('/')
        .parse()
        .unwrap_or_else(|_| panic!("no port in {addr:?}"))
}

/// The environment variables run-server.sh reads (`$BHA_X` or `${BHA_X...}`).
fn run_server_env() -> BTreeSet<String> {
    let script = read("run-server.sh");
    let mut names = BTreeSet::new();
    for (i, _) in script.match_indices("BHA_") {
        let before = script[..i].chars().last();
        if matches!(before, Some('$') | Some('{')) {
            let name: String = script[i..]
                .chars()
                .take_while(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || *c == '_')
                .collect();
            names.insert(name);
        }
    }
    names
}

/// Asserts that an environment variable given to the server container is read by
/// run-server.sh or by bha-server itself.
fn assert_server_env(name: &str, evolve_help: &str, what: &str) {
    if name == "RUST_LOG" {
        // The log filter of every binary (tracing's EnvFilter).
        return;
    }
    assert!(
        run_server_env().contains(name) || evolve_help.contains(&format!("[env: {name}")),
        "{what} sets {name}, which neither run-server.sh nor `bha-server evolve` reads"
    );
}

/// The lines of a script that are not comments.
fn code_lines(script: &str) -> String {
    script
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_compose_file_uses_only_what_the_binaries_have() {
    let evolve = help("bha-server", &["evolve"]);
    let health = help("bha-server", &["health"]);
    let worker_help = help("bha-worker", &[]);
    let docs = yaml_documents("docker-compose.yml");
    assert_eq!(docs.len(), 1);
    let compose = &docs[0];
    let server = get(compose, &["services", "server"]);
    let worker = get(compose, &["services", "worker"]);

    // Both run the configurable image; the server's results live in the named volume.
    for service in [server, worker] {
        assert_eq!(text(get(service, &["image"])), "${BHA_IMAGE:-bha:latest}");
        for key in ["restart", "cpus", "mem_limit"] {
            get(service, &[key]);
        }
        assert_eq!(
            strings(get(service, &["env_file"])),
            ["${BHA_ENV_FILE:-bha.env}"]
        );
        // `up --build` builds the multi-stage Dockerfile from the workspace root.
        let context = deploy(&text(get(service, &["build", "context"])));
        let dockerfile = context.join(text(get(service, &["build", "dockerfile"])));
        assert!(dockerfile.is_file(), "{}", dockerfile.display());
        assert!(
            context.join("Cargo.toml").is_file(),
            "{}",
            context.display()
        );
    }
    assert!(get(compose, &["volumes"]).get("runs").is_some());
    assert_eq!(strings(get(server, &["volumes"])), ["runs:/runs"]);

    // The server: run-server.sh with evolve's flags; its defaults are the README's main job.
    assert_eq!(strings(get(server, &["entrypoint"])), ["bha-run-server"]);
    let command: Vec<String> = strings(get(server, &["command"]))
        .iter()
        .map(|a| with_defaults(a))
        .collect();
    assert_flags_exist(&command, &evolve, "the compose server's command");
    assert_eq!(value_of(&command, "--algorithm"), "neat");
    assert!(evolve.contains("[default: neat]"), "{evolve}");
    assert_eq!(value_of(&command, "--generations"), "200");
    assert!(evolve.contains("the paper's 200"), "{evolve}");
    assert_eq!(value_of(&command, "--population"), "50");
    assert!(evolve.contains("the paper's 50"), "{evolve}");
    assert_eq!(value_of(&command, "--seed"), "0");
    assert!(evolve.contains("[default: 0]"), "{evolve}");
    assert_eq!(value_of(&command, "--morphology"), "builtin:bender");

    let env = get(server, &["environment"]).as_mapping().unwrap();
    for (name, value) in env {
        assert_server_env(&text(name), &evolve, "the compose server");
        let _ = text(value);
    }
    let listen = with_defaults(&text(get(server, &["environment", "BHA_LISTEN"])));
    let lease = with_defaults(&text(get(server, &["environment", "BHA_LEASE_TIMEOUT_MS"])));
    assert!(
        evolve.contains(&format!("[default: {lease}]")),
        "BHA_LEASE_TIMEOUT_MS {lease} is not evolve's default:\n{evolve}"
    );
    let port = port_of(&listen);
    let published = with_defaults(&strings(get(server, &["ports"]))[0]);
    assert_eq!(port_of(&published), port, "{published}");

    // The token comes from the env file and both binaries read it.
    let example = read("bha.env.example");
    assert!(
        code_lines(&example).contains("BHA_TOKEN="),
        "bha.env.example: {example}"
    );
    assert!(evolve.contains("[env: BHA_TOKEN"), "{evolve}");
    assert!(worker_help.contains("[env: BHA_TOKEN"), "{worker_help}");

    // The healthcheck is the image's own probe, at the server's port.
    let probe = strings(get(server, &["healthcheck", "test"]));
    assert_eq!(probe[..3], ["CMD", "bha-server", "health"]);
    assert_flags_exist(&probe, &health, "the compose healthcheck");
    assert_eq!(port_of(value_of(&probe, "--addr")), port);
    assert!(
        health.contains("[default: bha.v1.Coordinator]"),
        "the probe asks about the coordinator service:\n{health}"
    );

    // Workers: bha-worker dialling the server service once it is healthy.
    assert_eq!(strings(get(worker, &["entrypoint"])), ["bha-worker"]);
    let command = strings(get(worker, &["command"]));
    assert_flags_exist(&command, &worker_help, "the compose worker's command");
    assert_eq!(
        value_of(&command, "--server"),
        format!("http://server:{port}")
    );
    assert_eq!(
        text(get(worker, &["depends_on", "server", "condition"])),
        "service_healthy"
    );
    for (name, _) in get(worker, &["environment"]).as_mapping().unwrap() {
        let name = text(name);
        assert!(
            name == "RUST_LOG" || worker_help.contains(&format!("[env: {name}")),
            "the compose worker sets {name}, which bha-worker does not read"
        );
    }
}

#[test]
fn the_kubernetes_manifests_use_only_what_the_binaries_have() {
    let evolve = help("bha-server", &["evolve"]);
    let health = help("bha-server", &["health"]);
    let worker_help = help("bha-worker", &[]);

    // The kustomization applies every manifest of the directory.
    let kustomization = &yaml_documents("k8s/kustomization.yaml")[0];
    let listed: BTreeSet<String> = strings(get(kustomization, &["resources"]))
        .into_iter()
        .collect();
    let present: BTreeSet<String> = std::fs::read_dir(deploy("k8s"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml") && n != "kustomization.yaml")
        .collect();
    assert_eq!(listed, present);

    let mut objects = Vec::new();
    for file in &listed {
        for doc in yaml_documents(&format!("k8s/{file}")) {
            let kind = text(get(&doc, &["kind"]));
            let name = text(get(&doc, &["metadata", "name"]));
            objects.push((kind, name, doc));
        }
    }
    let find = |kind: &str, name: &str| -> &Value {
        &objects
            .iter()
            .find(|(k, n, _)| k == kind && n == name)
            .unwrap_or_else(|| panic!("no {kind} {name} in deploy/k8s"))
            .2
    };
    let secret = find("Secret", "bha-token");
    get(secret, &["stringData", "token"]);
    let service = find("Service", "bha-server");
    let service_port = &get(service, &["spec", "ports"]).as_sequence().unwrap()[0];

    let mut container_port = None;
    for (deployment, binary_name) in [
        ("bha-server", "bha-run-server"),
        ("bha-worker", "bha-worker"),
    ] {
        let d = find("Deployment", deployment);
        let pod = get(d, &["spec", "template", "spec"]);
        assert_eq!(text(get(pod, &["securityContext", "runAsUser"])), "10001");
        let container = &get(pod, &["containers"]).as_sequence().unwrap()[0];
        assert_eq!(strings(get(container, &["command"])), [binary_name]);
        let args = strings(get(container, &["args"]));
        let own_help = if binary_name == "bha-worker" {
            &worker_help
        } else {
            &evolve
        };
        assert_flags_exist(&args, own_help, &format!("the {deployment} Deployment"));
        for env in get(container, &["env"]).as_sequence().unwrap() {
            let name = text(get(env, &["name"]));
            if let Some(from) = env.get("valueFrom") {
                if let Some(secret) = from.get("secretKeyRef") {
                    assert_eq!(text(get(secret, &["name"])), "bha-token");
                    assert_eq!(text(get(secret, &["key"])), "token");
                }
            }
            if args.iter().any(|a| a.contains(&format!("$({name})"))) {
                // Only substituted into the arguments (Kubernetes' `$(NAME)`).
                continue;
            }
            if binary_name == "bha-worker" {
                assert!(
                    worker_help.contains(&format!("[env: {name}")),
                    "the worker Deployment sets {name}, which bha-worker does not read"
                );
            } else {
                assert_server_env(&name, &evolve, "the server Deployment");
            }
        }
        if binary_name == "bha-run-server" {
            let env = get(container, &["env"]).as_sequence().unwrap();
            let listen = env
                .iter()
                .find(|e| text(get(e, &["name"])) == "BHA_LISTEN")
                .map(|e| text(get(e, &["value"])))
                .expect("BHA_LISTEN");
            let ports = get(container, &["ports"]).as_sequence().unwrap();
            let port: u16 = text(get(&ports[0], &["containerPort"])).parse().unwrap();
            assert_eq!(port_of(&listen), port);
            assert_eq!(
                text(get(&ports[0], &["name"])),
                text(get(service_port, &["targetPort"]))
            );
            let probe = strings(get(container, &["readinessProbe", "exec", "command"]));
            assert_eq!(probe[..2], ["bha-server", "health"]);
            assert_flags_exist(&probe, &health, "the server's readinessProbe");
            assert_eq!(port_of(value_of(&probe, "--addr")), port);
            let claim = text(get(
                &get(pod, &["volumes"]).as_sequence().unwrap()[0],
                &["persistentVolumeClaim", "claimName"],
            ));
            find("PersistentVolumeClaim", &claim);
            container_port = Some(port);
        } else {
            let url = value_of(&args, "--server");
            assert_eq!(
                url,
                format!("http://bha-server:{}", text(get(service_port, &["port"])))
            );
        }
    }
    assert!(container_port.is_some());
    let hpa = find("HorizontalPodAutoscaler", "bha-worker");
    assert_eq!(
        text(get(hpa, &["spec", "scaleTargetRef", "name"])),
        "bha-worker"
    );
    find("Deployment", "bha-worker");
}

#[test]
fn the_scripts_pass_only_flags_the_binaries_have() {
    let evolve = help("bha-server", &["evolve"]);
    let worker_help = help("bha-worker", &[]);

    let run_server = code_lines(&read("run-server.sh"));
    let used: Vec<String> = flags_in(&run_server).into_iter().collect();
    assert!(used.contains(&"--resume".to_string()), "{used:?}");
    assert_flags_exist(&used, &evolve, "run-server.sh");

    // local-cluster.sh: its own options (its usage line) aside, every flag is one of evolve's
    // or bha-worker's.
    let script = read("local-cluster.sh");
    let usage = script
        .lines()
        .find(|l| l.starts_with("#   deploy/local-cluster.sh --workers"))
        .expect("local-cluster.sh has a usage line");
    let own = flags_in(usage.split("[evolve args]").next().unwrap());
    assert!(own.contains("--bin-dir"), "{own:?}");
    // Messages (`echo` lines) may quote other commands, e.g. cargo's.
    let local: String = code_lines(&script)
        .lines()
        .filter(|l| !l.contains("echo "))
        .collect::<Vec<_>>()
        .join("\n");
    let both = format!("{evolve}\n{worker_help}");
    let passed: Vec<String> = flags_in(&local)
        .into_iter()
        .filter(|f| !own.contains(f))
        .collect();
    assert!(
        passed.contains(&"--local-workers".to_string()),
        "{passed:?}"
    );
    assert_flags_exist(&passed, &both, "local-cluster.sh");
}

#[test]
fn both_images_have_the_same_user_volume_port_and_entrypoint() {
    let directives = |file: &str| -> BTreeSet<String> {
        read(file)
            .lines()
            .map(str::trim)
            .filter(|l| {
                ["USER ", "VOLUME ", "EXPOSE ", "ENTRYPOINT ", "WORKDIR "]
                    .iter()
                    .any(|d| l.starts_with(d))
            })
            .map(str::to_string)
            .collect()
    };
    let multi_stage = directives("Dockerfile");
    // The build stage has its own WORKDIR; compare the runtime stage's.
    let runtime: BTreeSet<String> = multi_stage
        .into_iter()
        .filter(|l| l != "WORKDIR /src")
        .collect();
    let local = directives("Dockerfile.local");
    assert_eq!(runtime, local);
    assert!(local.contains("USER 10001:10001"), "{local:?}");
    assert!(local.contains("VOLUME [\"/runs\"]"), "{local:?}");
    assert!(local.contains("ENTRYPOINT [\"bha-worker\"]"), "{local:?}");
    // Both install run-server.sh under the name the compose file and the manifests run.
    assert!(read("Dockerfile").contains("/usr/local/bin/bha-run-server"));
    assert!(read("build-image.sh").contains("/usr/local/bin/bha-run-server"));
    // Both carry the project's morphologies of the set of nine as files.
    assert!(read("Dockerfile").contains("COPY data/morphologies /usr/share/bha/morphologies"));
    assert!(read("build-image.sh").contains("/usr/share/bha/morphologies/"));
}

#[test]
fn the_slurm_batch_script_passes_only_flags_the_binaries_have() {
    let evolve = help("bha-server", &["evolve"]);
    let experiment = help("bha-server", &["experiment"]);
    let worker_help = help("bha-worker", &[]);
    let script = read("slurm/bha.sbatch");
    // Its code: no comments (#SBATCH directives among them) and no messages.
    let code: String = code_lines(&script)
        .lines()
        .filter(|l| {
            !["say ", "die "]
                .iter()
                .any(|m| l.trim_start().starts_with(m))
        })
        .collect::<Vec<_>>()
        .join("\n");
    // The options of the Slurm commands it runs: the `srun` that starts the worker steps and
    // the `scancel` that stops them.
    let slurm = [
        "--nodes",
        "--ntasks",
        "--cpus-per-task",
        "--nodelist",
        "--job-name",
        "--output",
        "--open-mode",
        "--signal",
    ];
    let passed: Vec<String> = flags_in(&code)
        .into_iter()
        .filter(|f| !slurm.contains(&f.as_str()))
        .collect();
    for flag in [
        "--listen",
        "--local-workers",
        "--resume",
        "--server",
        "--threads",
    ] {
        assert!(passed.contains(&flag.to_string()), "{passed:?}");
    }
    let server_flags = format!("{evolve}\n{experiment}");
    let both = format!("{server_flags}\n{worker_help}");
    assert_flags_exist(&passed, &both, "bha.sbatch");
    // The token reaches both binaries as a file named in the environment, on no command line.
    for help in [&evolve, &experiment, &worker_help] {
        assert!(help.contains("[env: BHA_TOKEN_FILE"), "{help}");
    }
    assert!(code.contains("export BHA_TOKEN_FILE"), "{code}");
    for line in code.lines().filter(|l| l.contains("_bin\" ")) {
        assert!(!line.contains("--token"), "{line}");
    }
}
