//! The live dashboard (`--dashboard`), end to end: a real `bha-server` with the dashboard on
//! port 0 and remote workers on another port of 127.0.0.1.
//!
//! The runs are open-ended (see `bha_tests::open_ended`): every check waits for what the run
//! itself reports on the dashboard's event stream (a generation done, a worker refused, a worker
//! joined), never for a time; the test then ends the run with SIGTERM.

use std::net::SocketAddr;
use std::path::Path;
use std::process::Command;

use bha_tests::http::{get, EventStream};
use bha_tests::open_ended::{EXIT_INTERRUPTED, OPEN_ENDED_GENERATIONS};
use bha_tests::{binary, start_server, start_worker, Proc, Signal, TIMEOUT};
use serde_json::Value;

/// The dashboard's token in these tests.
const DASH_TOKEN: &str = "dash-token";
/// Updates a wait may read (the stream sends at least one a second): a safety net.
const MAX_UPDATES: usize = 240;

/// An open-ended experiment: NEAT and the GA on the built-in bender, two trials each.
fn write_spec(dir: &Path) -> std::path::PathBuf {
    let spec = dir.join("live.toml");
    std::fs::write(
        &spec,
        format!(
            "name = \"live\"\nalgorithms = [\"neat\", \"ga\"]\ntrials = 2\n\
             generations = {OPEN_ENDED_GENERATIONS}\npopulation = 6\nprofile = \"paper\"\n\
             base_seed = 3\nrobustness = [\"builtin:bender\"]\n\n[[scenarios]]\n\
             name = \"bender\"\nmorphologies = [\"builtin:bender\"]\n"
        ),
    )
    .unwrap();
    spec
}

/// Ends an open-ended run with SIGTERM: it must stop cleanly at a checkpoint (exit status 130).
fn stop(server: &mut Proc) {
    server.signal(Signal::Term);
    let status = server.wait(TIMEOUT);
    assert_eq!(
        status.code(),
        Some(EXIT_INTERRUPTED),
        "{}",
        server.stderr_text()
    );
}

/// The address in the server's `dashboard on http://ADDR/` line.
fn dashboard_addr(server: &Proc) -> SocketAddr {
    let line = server.wait_for_stderr("dashboard on http://", TIMEOUT);
    let rest = &line[line.find("http://").unwrap() + "http://".len()..];
    rest.trim_end_matches('/')
        .split('/')
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|e| panic!("no address in {line:?}: {e}"))
}

fn has_event(update: &Value, kind: &str) -> bool {
    update["events"]
        .as_array()
        .is_some_and(|es| es.iter().any(|e| e["kind"] == kind))
}

fn connected_worker<'a>(update: &'a Value, name: &str) -> Option<&'a Value> {
    update["workers"]
        .as_array()?
        .iter()
        .find(|w| w["name"] == name && w["left"].is_null())
}

/// The value of the first sample of `metric` in a Prometheus scrape.
fn sample(scrape: &prometheus_parse::Scrape, metric: &str) -> f64 {
    let s = scrape
        .samples
        .iter()
        .find(|s| s.metric == metric)
        .unwrap_or_else(|| panic!("no sample {metric} in /metrics"));
    match &s.value {
        prometheus_parse::Value::Counter(v)
        | prometheus_parse::Value::Gauge(v)
        | prometheus_parse::Value::Untyped(v) => *v,
        other => panic!("{metric}: unexpected value {other:?}"),
    }
}

/// The services a gRPC reflection client lists on `addr` (no token).
fn reflected_services(addr: SocketAddr) -> Vec<String> {
    use tonic_reflection::pb::v1::server_reflection_client::ServerReflectionClient;
    use tonic_reflection::pb::v1::server_reflection_request::MessageRequest;
    use tonic_reflection::pb::v1::server_reflection_response::MessageResponse;
    use tonic_reflection::pb::v1::ServerReflectionRequest;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    runtime.block_on(async {
        let channel = tonic::transport::Channel::from_shared(format!("http://{addr}"))
            .expect("a URL")
            .connect()
            .await
            .expect("connect the reflection client");
        let mut client = ServerReflectionClient::new(channel);
        let request = ServerReflectionRequest {
            host: String::new(),
            message_request: Some(MessageRequest::ListServices(String::new())),
        };
        let mut responses = client
            .server_reflection_info(tokio_stream::iter([request]))
            .await
            .expect("the reflection call")
            .into_inner();
        let response = responses
            .message()
            .await
            .expect("a reflection response")
            .expect("a reflection response");
        match response.message_response {
            Some(MessageResponse::ListServicesResponse(list)) => {
                list.service.into_iter().map(|s| s.name).collect()
            }
            other => panic!("unexpected reflection answer {other:?}"),
        }
    })
}

#[test]
fn the_dashboard_reports_an_experiment_live_with_workers_metrics_and_reflection() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path());
    let out = dir.path().join("live");
    let args: Vec<String> = [
        "experiment",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--local-workers",
        "1",
        "--dashboard",
        "127.0.0.1:0",
        "--dashboard-token",
        DASH_TOKEN,
    ]
    .map(String::from)
    .to_vec();
    let (mut server, grpc) = start_server(&args, 2000);
    let web = dashboard_addr(&server);

    // The token is required; the page is served with it.
    assert_eq!(get(web, "/api/state", None).status, 401);
    assert_eq!(get(web, "/api/state", Some("wrong")).status, 401);
    let page = get(web, &format!("/?token={DASH_TOKEN}"), None);
    assert_eq!(page.status, 200);
    assert!(page.body.contains("<title>bha dashboard</title>"));
    assert!(page
        .header("content-type")
        .unwrap()
        .starts_with("text/html"));

    // Generations are reported as they finish.
    let mut stream = EventStream::open(web, "/api/events", Some(DASH_TOKEN));
    assert_eq!(stream.status, 200);
    let update = stream.until(MAX_UPDATES, "a finished generation", |u| {
        u["generations_done"].as_u64() > Some(0) && !u["new_points"].as_array().unwrap().is_empty()
    });
    assert_eq!(update["run"]["command"], "experiment");
    assert_eq!(
        update["run"]["algorithms"],
        serde_json::json!(["neat", "ga"])
    );
    assert_eq!(update["trials_total"], 4);
    assert_eq!(update["cells"].as_array().unwrap().len(), 2);
    assert!(
        connected_worker(&update, "embedded-0").is_some(),
        "{update}"
    );

    // A worker with a wrong token is refused, and the refusal shows as it happens.
    let intruder = Proc::spawn(
        "intruder",
        &binary("bha-worker"),
        [
            "--server",
            &format!("http://{grpc}"),
            "--token",
            "not-the-token",
            "--name",
            "intruder",
        ],
    );
    let update = stream.until(MAX_UPDATES, "the refused worker", |u| {
        has_event(u, "worker_refused")
    });
    let refusal = update["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "worker_refused")
        .unwrap();
    assert!(
        refusal["text"].as_str().unwrap().contains("wrong token"),
        "{refusal}"
    );
    drop(intruder);

    // A worker with the right token joins, and its row fills in.
    let _helper = start_worker("helper", grpc, 1);
    let update = stream.until(MAX_UPDATES, "the joined worker with a result", |u| {
        connected_worker(u, "helper").is_some_and(|w| w["tasks_done"].as_u64() > Some(0))
    });
    let helper = connected_worker(&update, "helper").unwrap();
    assert_eq!(helper["kind"], "remote");
    assert!(helper["address"]
        .as_str()
        .unwrap()
        .starts_with("127.0.0.1:"));

    // The JSON API gives the same run to scripts.
    let state = get(web, "/api/state", Some(DASH_TOKEN)).json();
    assert!(state["generations_done"].as_u64() > Some(0));
    assert!(state["events"]
        .as_array()
        .unwrap()
        .iter()
        .any(|e| e["kind"] == "worker_joined" && e["text"].as_str().unwrap().contains("helper")));
    let trial = state["trials"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["generations_done"].as_u64() > Some(0))
        .expect("a trial with a generation");
    let label = trial["label"].as_str().unwrap();
    let curve = get(web, &format!("/api/curve?trial={label}"), Some(DASH_TOKEN)).json();
    assert!(!curve.as_array().unwrap().is_empty());
    assert_eq!(
        get(web, "/api/curve?trial=nobody", Some(DASH_TOKEN)).status,
        404
    );

    // The best controller's pictures: its phase field, and a NEAT trial's CPPN.
    let phase = get(web, "/api/best.svg", Some(DASH_TOKEN));
    assert_eq!(phase.status, 200, "{}", phase.body);
    assert!(phase.body.contains("<svg"));
    let update = stream.until(MAX_UPDATES, "a NEAT trial's fittest controller", |u| {
        u["trials"]
            .as_array()
            .unwrap()
            .iter()
            .any(|t| t["algorithm"] == "neat" && !t["best_version"].is_null())
    });
    let neat = update["trials"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["algorithm"] == "neat" && !t["best_version"].is_null())
        .unwrap()["label"]
        .as_str()
        .unwrap()
        .to_string();
    let cppn = get(
        web,
        &format!("/api/cppn.svg?trial={neat}"),
        Some(DASH_TOKEN),
    );
    assert_eq!(cppn.status, 200, "{}", cppn.body);
    assert!(cppn.body.contains("<svg") && cppn.body.contains(">material<"));

    // /metrics parses as Prometheus text.
    let metrics = get(web, "/metrics", Some(DASH_TOKEN));
    assert_eq!(metrics.status, 200);
    let lines = metrics.body.lines().map(|l| Ok(l.to_string()));
    let scrape = prometheus_parse::Scrape::parse(lines).expect("Prometheus text");
    assert!(sample(&scrape, "bha_evaluations_total") > 0.0);
    assert!(sample(&scrape, "bha_workers_connected") >= 2.0);
    assert!(sample(&scrape, "bha_workers_refused_total") >= 1.0);
    assert!(sample(&scrape, "bha_generations") >= 1.0);
    assert!(sample(&scrape, "bha_best_fitness_voxels").is_finite());
    let histogram = scrape
        .samples
        .iter()
        .find(|s| s.metric == "bha_evaluation_seconds")
        .expect("the evaluation-time histogram");
    match &histogram.value {
        prometheus_parse::Value::Histogram(buckets) => {
            assert!(buckets.last().unwrap().count > 0.0, "{buckets:?}")
        }
        other => panic!("bha_evaluation_seconds is not a histogram: {other:?}"),
    }

    // Reflection lists the coordinator's service, without the token.
    let services = reflected_services(grpc);
    assert!(
        services.iter().any(|s| s == "bha.v1.Coordinator"),
        "{services:?}"
    );
    assert!(
        services.iter().any(|s| s == "grpc.health.v1.Health"),
        "{services:?}"
    );

    // Many tabs: streams beyond the cap are refused; the run goes on for the others.
    let held: Vec<EventStream> = (0..bha_server::dashboard::MAX_STREAMS - 1)
        .map(|_| EventStream::open(web, "/api/events", Some(DASH_TOKEN)))
        .collect();
    assert!(held.iter().all(|s| s.status == 200));
    let refused = get(web, "/api/events", Some(DASH_TOKEN));
    assert_eq!(refused.status, 503, "{}", refused.body);
    let before = stream.next_update()["generations_done"].as_u64().unwrap();
    stream.until(
        MAX_UPDATES,
        "a generation while every stream is taken",
        |u| u["generations_done"].as_u64() > Some(before),
    );
    drop(held);

    stop(&mut server);
}

/// Chromium from Debian's package, if installed.
fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser"].into_iter().find(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// Runs headless Chromium on `url` with `extra` flags and returns its stdout. The page holds its
/// event stream open, so Chromium is told to stop loading after a while (`--timeout`, then the
/// DOM is dumped or the screenshot taken); it is killed if it is still running long after.
fn browser(chrome: &str, extra: &[String], url: &str) -> String {
    let profile = tempfile::tempdir().unwrap();
    let mut child = Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--timeout=5000",
            &format!("--user-data-dir={}", profile.path().display()),
        ])
        .args(extra)
        .arg(url)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run chromium");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while child.try_wait().expect("wait for chromium").is_none() {
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            panic!("chromium did not finish within 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let out = child.wait_with_output().expect("chromium's output");
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The text inside the element with `id` in a dumped DOM.
fn element_text<'a>(dom: &'a str, id: &str) -> Option<&'a str> {
    let start = dom.find(&format!("id=\"{id}\""))?;
    let open = start + dom[start..].find('>')? + 1;
    let close = open + dom[open..].find('<')?;
    Some(&dom[open..close])
}

#[test]
fn a_real_browser_renders_the_live_page() {
    let Some(chrome) = chromium() else {
        eprintln!("SKIPPED: chromium is not installed (apt-get install chromium)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let generations = OPEN_ENDED_GENERATIONS.to_string();
    let args = [
        "evolve",
        "--algorithm",
        "neat",
        "--generations",
        &generations,
        "--population",
        "8",
        "--seed",
        "4",
        "--out",
        out.to_str().unwrap(),
        "--local-workers",
        "1",
        "--dashboard",
        "0",
    ];
    let mut server = Proc::spawn("server", &binary("bha-server"), args);
    let web = dashboard_addr(&server);
    let mut stream = EventStream::open(web, "/api/events", None);
    stream.until(MAX_UPDATES, "two generations and a best controller", |u| {
        u["generations_done"].as_u64() >= Some(2) && !u["best"].is_null()
    });
    drop(stream);

    let url = format!("http://{web}/");
    let dom = browser(chrome, &["--dump-dom".to_string()], &url);
    let generation: u64 = element_text(&dom, "generation")
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or_else(|| panic!("no generation number on the page:\n{dom}"));
    assert!(generation > 0, "{dom}");
    assert!(
        dom.contains("class=\"curve-best_so_far\""),
        "no curve:\n{dom}"
    );
    assert!(
        dom.contains(">embedded-0<"),
        "no worker row on the page:\n{dom}"
    );
    assert!(
        dom.contains("/api/best.svg?trial="),
        "no best controller:\n{dom}"
    );
    if let Ok(path) = std::env::var("BHA_DASHBOARD_SCREENSHOT") {
        browser(
            chrome,
            &[
                format!("--screenshot={path}"),
                "--window-size=1400,1100".to_string(),
                "--hide-scrollbars".to_string(),
            ],
            &url,
        );
        eprintln!("screenshot written to {path}");
    }
    stop(&mut server);
}
