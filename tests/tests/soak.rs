//! Soak: one coordinator serving remote `bha-worker` processes through a seeded random schedule
//! of churn — workers joining, killed (`kill -9`), frozen (SIGSTOP) and continued, stopping
//! gracefully (SIGTERM) and new ones joining in their place — over a GA run of many generations
//! with a tiny evaluation (a timed probe: a known wait, then a known fitness). At the end:
//!
//! * no result lost, none invented: every genome of every generation has exactly one outcome,
//!   and it is the probe's fitness of that genome bit for bit (nothing failed);
//! * the run is bit-identical to the same run on one embedded worker (every fitness and the
//!   final population);
//! * the server's memory (VmRSS of this process, which is the server: the coordinator runs in
//!   it, every worker is a separate process) is flat after warm-up.
//!
//! The short form (the default, for CI) runs 60 generations with at most 8 workers; `BHA_SOAK=long`
//! runs 400 generations with at most 32 workers and faults twice as often. Both print their
//! figures (generations, workers started, faults by kind, RSS) on stderr (`--nocapture`).

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use bha_eval::{probe_fitness, EvalContext};
use bha_evo::Evaluation;
use bha_lab::run::designer::{AlgorithmKind, Designer, DesignerSettings};
use bha_server::coordinator::{Coordinator, CoordinatorConfig, SchedulerSettings};
use bha_tests::{start_worker_with, Proc, Signal, TOKEN};

/// The sizes of one soak.
#[derive(Clone, Copy, Debug)]
struct Plan {
    generations: u32,
    population: usize,
    /// Most worker processes alive at once.
    max_workers: usize,
    /// The wait of one evaluation, in µs.
    eval_wait_us: u64,
    /// Range of the pause between two schedule events, in ms.
    pause_ms: (u64, u64),
    /// Range of how long a frozen worker stays frozen, in ms (beyond the lease timeout, its
    /// leases are re-dispatched and its late results are duplicates).
    frozen_ms: (u64, u64),
}

const SHORT: Plan = Plan {
    generations: 60,
    population: 16,
    max_workers: 8,
    eval_wait_us: 500,
    pause_ms: (20, 120),
    frozen_ms: (50, 900),
};

const LONG: Plan = Plan {
    generations: 400,
    population: 24,
    max_workers: 32,
    eval_wait_us: 500,
    pause_ms: (10, 60),
    frozen_ms: (50, 900),
};

/// The lease timeout of the soaked coordinator: short, so frozen workers' tasks move on.
const LEASE: Duration = Duration::from_millis(300);
/// The seed of the schedule and of the run.
const SEED: u64 = 17;

fn plan() -> Plan {
    match std::env::var("BHA_SOAK").as_deref() {
        Ok("long") => LONG,
        _ => SHORT,
    }
}

/// A small deterministic generator for the schedule (splitmix64): the schedule is a function of
/// the seed, though what it hits depends on timing.
struct Schedule(u64);

impl Schedule {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn between(&mut self, (lo, hi): (u64, u64)) -> Duration {
        Duration::from_millis(lo + self.next() % (hi - lo + 1))
    }
}

/// What the churn did.
#[derive(Debug, Default)]
struct Faults {
    /// Workers started, the first ones included.
    joined: usize,
    /// Of which started at the beginning (the others joined during the run).
    initial: usize,
    killed: usize,
    frozen: usize,
    /// Frozen workers continued (during the run; the others are continued at its end).
    continued: usize,
    terminated: usize,
    most_alive: usize,
}

/// A worker process of the churn, and when a frozen one is continued.
struct Churned {
    proc: Proc,
    frozen_until: Option<Instant>,
}

/// Runs the churn schedule against `addr` until `stop` is set; then continues every frozen
/// worker and kills them all.
fn churn(addr: SocketAddr, plan: Plan, stop: Arc<AtomicBool>) -> Faults {
    let url = format!("http://{addr}");
    let mut rng = Schedule(SEED);
    let mut faults = Faults::default();
    let mut workers: Vec<Churned> = Vec::new();
    let join = |workers: &mut Vec<Churned>, faults: &mut Faults, rng: &mut Schedule| {
        let capacity = 1 + rng.below(4);
        let name = format!("soak-{}", faults.joined);
        let extra = ["--capacity".to_string(), capacity.to_string()];
        workers.push(Churned {
            proc: start_worker_with(&name, &url, 1, &extra),
            frozen_until: None,
        });
        faults.joined += 1;
    };
    for _ in 0..plan.max_workers.min(4) {
        join(&mut workers, &mut faults, &mut rng);
    }
    faults.initial = faults.joined;
    while !stop.load(Ordering::Relaxed) {
        std::thread::sleep(rng.between(plan.pause_ms));
        let now = Instant::now();
        for w in &mut workers {
            if w.frozen_until.is_some_and(|t| t <= now) {
                w.proc.signal(Signal::Cont);
                w.frozen_until = None;
                faults.continued += 1;
            }
        }
        let running = workers.iter().filter(|w| w.frozen_until.is_none()).count();
        let event = if running < 2 { 0 } else { rng.below(8) };
        match event {
            // Join (two chances in eight).
            0 | 1 if workers.len() < plan.max_workers => {
                join(&mut workers, &mut faults, &mut rng);
            }
            2 | 3 => {
                let i = rng.below(workers.len());
                let w = workers.swap_remove(i);
                w.proc.signal(Signal::Kill);
                faults.killed += 1;
            }
            4 | 5 => {
                let i = rng.below(workers.len());
                if workers[i].frozen_until.is_none() {
                    workers[i].proc.signal(Signal::Stop);
                    workers[i].frozen_until = Some(now + rng.between(plan.frozen_ms));
                    faults.frozen += 1;
                }
            }
            6 => {
                // A graceful disconnect: the worker hands its leases back and leaves; a new one
                // takes its place at a later join.
                let i = rng.below(workers.len());
                if workers[i].frozen_until.is_none() {
                    let mut w = workers.swap_remove(i);
                    w.proc.signal(Signal::Term);
                    let _ = w.proc.wait(Duration::from_secs(60));
                    faults.terminated += 1;
                }
            }
            _ => {
                if workers.len() < plan.max_workers {
                    join(&mut workers, &mut faults, &mut rng);
                }
            }
        }
        faults.most_alive = faults.most_alive.max(workers.len());
    }
    for w in &workers {
        if w.frozen_until.is_some() {
            w.proc.signal(Signal::Cont);
        }
    }
    drop(workers);
    faults
}

/// This process's resident set size, in KiB (`VmRSS` of /proc/self/status).
fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("read /proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("a VmRSS line in kB")
}

/// What a run gives: every fitness of every generation (as bits) and the final population.
#[derive(Debug, PartialEq)]
struct Evolved {
    fitness_bits: Vec<u64>,
    final_population: String,
}

/// Runs the GA for `plan.generations` through `coordinator`, checking every outcome against the
/// probe, and calls `each` after every generation.
async fn evolve(coordinator: &Coordinator, plan: Plan, mut each: impl FnMut(u32)) -> Evolved {
    let bender = bha_sim::builtin::builtin("bender").unwrap();
    let mut settings = DesignerSettings::paper(AlgorithmKind::Ga);
    settings.set_population(plan.population);
    settings.validate(std::slice::from_ref(&bender)).unwrap();
    let mut designer = Designer::new(&settings, SEED).unwrap();
    let context = Arc::new(EvalContext::TimedProbe {
        wait_us: plan.eval_wait_us,
    });
    let mut fitness_bits = Vec::new();
    for generation in 0..plan.generations {
        let genomes = designer.genomes();
        let outcomes = tokio::time::timeout(
            Duration::from_secs(300),
            coordinator.evaluate_generation(Arc::clone(&context), genomes.clone()),
        )
        .await
        .unwrap_or_else(|_| panic!("generation {generation} did not finish"))
        .unwrap();
        assert_eq!(outcomes.len(), genomes.len(), "generation {generation}");
        let evaluations: Vec<Evaluation> = outcomes.into_iter().map(|o| o.evaluation).collect();
        for (i, (e, g)) in evaluations.iter().zip(&genomes).enumerate() {
            let expected = probe_fitness(g);
            match e {
                Evaluation::Fitness(f) => assert_eq!(
                    f.to_bits(),
                    expected.to_bits(),
                    "generation {generation}, genome {i}: a wrong result"
                ),
                Evaluation::Failed { reason } => {
                    panic!("generation {generation}, genome {i}: lost ({reason})")
                }
            }
            fitness_bits.push(expected.to_bits());
        }
        designer
            .tell(&evaluations, &settings, std::slice::from_ref(&bender), SEED)
            .unwrap();
        each(generation);
    }
    Evolved {
        fitness_bits,
        final_population: serde_json::to_string(&designer.genomes()).unwrap(),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn churn_loses_nothing_changes_nothing_and_memory_stays_flat() {
    let plan = plan();
    let embedded = Coordinator::start(CoordinatorConfig {
        local_workers: 1,
        ..CoordinatorConfig::embedded()
    })
    .await
    .unwrap();
    let reference = evolve(&embedded, plan, |_| {}).await;
    embedded.shutdown().await;

    let coordinator = Coordinator::start(CoordinatorConfig {
        listen: Some(SocketAddr::from(([127, 0, 0, 1], 0))),
        token: Some(TOKEN.into()),
        local_workers: 0,
        scheduler: SchedulerSettings {
            lease_timeout: LEASE,
            max_task_time: Duration::from_secs(120),
            // Churn may take a task's lease away many times; it must never fail for that.
            max_attempts: 1_000,
        },
        ..CoordinatorConfig::embedded()
    })
    .await
    .unwrap();
    let addr = coordinator.local_addr().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let churner = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || churn(addr, plan, stop))
    };
    let started = Instant::now();
    let mut rss = Vec::new();
    let soaked = evolve(&coordinator, plan, |_| rss.push(rss_kib())).await;
    let seconds = started.elapsed().as_secs_f64();
    stop.store(true, Ordering::Relaxed);
    let faults = churner.join().expect("the churn thread");
    coordinator.shutdown().await;

    let quarter = rss.len() / 4;
    // The high-water mark of each quarter of the run: the first is the warm-up.
    let bounds = [0, quarter, 2 * quarter, 3 * quarter, rss.len()];
    let quarters: Vec<u64> = bounds
        .windows(2)
        .map(|w| *rss[w[0]..w[1]].iter().max().unwrap())
        .collect();
    let (warm, late) = (quarters[0], quarters[3]);
    let end = *rss.last().unwrap();
    let identical = soaked == reference;
    eprintln!(
        "soak: {} generations × {} genomes in {seconds:.1} s, every result exactly once and \
         right (none lost, none wrong); workers started {} ({} at the start, {} joined later), at \
         most {} alive; faults: {} killed, {} frozen ({} continued during the run), {} stopped \
         gracefully; bit-identical to the embedded run: {}; server RSS high-water by quarter \
         of the run {quarters:?} KiB (after warm-up {warm}, last quarter {late}), end {end} KiB",
        plan.generations,
        plan.population,
        faults.joined,
        faults.initial,
        faults.joined - faults.initial,
        faults.most_alive,
        faults.killed,
        faults.frozen,
        faults.continued,
        faults.terminated,
        if identical { "yes" } else { "no" },
    );
    assert!(
        faults.killed + faults.frozen + faults.terminated > 0,
        "the schedule injected no fault"
    );
    assert!(
        identical,
        "the churned run differs from the embedded one: {soaked:?}\nvs {reference:?}"
    );
    // Flat: the last quarter stays within 16 MiB (or 25 %) of the high-water mark after warm-up.
    let allowance = (warm / 4).max(16 * 1024);
    assert!(
        late <= warm + allowance,
        "server memory grew after warm-up: {warm} KiB → {late} KiB ({rss:?})"
    );
}
