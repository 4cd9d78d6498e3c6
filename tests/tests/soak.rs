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
//! The churn lands by construction (as in `bha_tests::open_ended`), not by wall time: the
//! schedule is keyed to generations — its events for generation g are applied while g is being
//! evaluated (its tasks just submitted), and a frozen worker is continued after a number of
//! generations — so the faults of a run are a function of the seed, the same on a fast machine
//! and a slow one; only what each one catches in flight depends on timing.
//!
//! The short form (the default, for CI) runs 60 generations with at most 8 workers; `BHA_SOAK=long`
//! runs 400 generations with at most 32 workers and faults twice as often. Both print their
//! figures (generations, workers started, faults by kind, RSS) on stderr (`--nocapture`).

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use bha_eval::{probe_fitness, EvalContext};
use bha_evo::Evaluation;
use bha_lab::run::designer::{AlgorithmKind, Budget, Designer, DesignerPreset};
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
    /// Churn events applied during every generation.
    events_per_generation: usize,
    /// Range of how many generations a frozen worker stays frozen (its leases expire and are
    /// re-dispatched; its late results are duplicates).
    frozen_generations: (u32, u32),
}

const SHORT: Plan = Plan {
    generations: 60,
    population: 16,
    max_workers: 8,
    eval_wait_us: 500,
    events_per_generation: 1,
    frozen_generations: (1, 3),
};

const LONG: Plan = Plan {
    generations: 400,
    population: 24,
    max_workers: 32,
    eval_wait_us: 500,
    events_per_generation: 2,
    frozen_generations: (1, 3),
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

    fn between(&mut self, (lo, hi): (u32, u32)) -> u32 {
        lo + (self.next() % u64::from(hi - lo + 1)) as u32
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

/// A worker process of the churn, and the generation from which a frozen one is continued.
struct Churned {
    proc: Proc,
    frozen_until: Option<u32>,
}

/// The churn against one coordinator: its worker processes, its schedule and what it did.
struct Churn {
    url: String,
    plan: Plan,
    rng: Schedule,
    workers: Vec<Churned>,
    faults: Faults,
}

impl Churn {
    /// Starts the first workers against `addr`.
    fn start(addr: SocketAddr, plan: Plan) -> Churn {
        let mut churn = Churn {
            url: format!("http://{addr}"),
            plan,
            rng: Schedule(SEED),
            workers: Vec::new(),
            faults: Faults::default(),
        };
        for _ in 0..plan.max_workers.min(4) {
            churn.join();
        }
        churn.faults.initial = churn.faults.joined;
        churn
    }

    fn join(&mut self) {
        let capacity = 1 + self.rng.below(4);
        let name = format!("soak-{}", self.faults.joined);
        let extra = ["--capacity".to_string(), capacity.to_string()];
        self.workers.push(Churned {
            proc: start_worker_with(&name, &self.url, 1, &extra),
            frozen_until: None,
        });
        self.faults.joined += 1;
    }

    /// The schedule's events of `generation`: continues the frozen workers whose time is up,
    /// then applies `events_per_generation` events.
    fn step(&mut self, generation: u32) {
        for w in &mut self.workers {
            if w.frozen_until.is_some_and(|g| g <= generation) {
                w.proc.signal(Signal::Cont);
                w.frozen_until = None;
                self.faults.continued += 1;
            }
        }
        for _ in 0..self.plan.events_per_generation {
            self.event(generation);
        }
        self.faults.most_alive = self.faults.most_alive.max(self.workers.len());
    }

    fn event(&mut self, generation: u32) {
        let running = self
            .workers
            .iter()
            .filter(|w| w.frozen_until.is_none())
            .count();
        let event = if running < 2 { 0 } else { self.rng.below(8) };
        match event {
            // Join (two chances in eight).
            0 | 1 if self.workers.len() < self.plan.max_workers => self.join(),
            2 | 3 => {
                let i = self.rng.below(self.workers.len());
                let w = self.workers.swap_remove(i);
                w.proc.signal(Signal::Kill);
                self.faults.killed += 1;
            }
            4 | 5 => {
                let i = self.rng.below(self.workers.len());
                if self.workers[i].frozen_until.is_none() {
                    self.workers[i].proc.signal(Signal::Stop);
                    let frozen = self.rng.between(self.plan.frozen_generations);
                    self.workers[i].frozen_until = Some(generation + frozen);
                    self.faults.frozen += 1;
                }
            }
            6 => {
                // A graceful disconnect: the worker hands its leases back and leaves; a new one
                // takes its place at a later join.
                let i = self.rng.below(self.workers.len());
                if self.workers[i].frozen_until.is_none() {
                    let mut w = self.workers.swap_remove(i);
                    w.proc.signal(Signal::Term);
                    let _ = w.proc.wait(Duration::from_secs(60));
                    self.faults.terminated += 1;
                }
            }
            _ => {
                if self.workers.len() < self.plan.max_workers {
                    self.join();
                }
            }
        }
    }

    /// Continues every frozen worker, kills them all, and says what the churn did.
    fn finish(self) -> Faults {
        for w in &self.workers {
            if w.frozen_until.is_some() {
                w.proc.signal(Signal::Cont);
            }
        }
        drop(self.workers);
        self.faults
    }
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
/// probe; calls `during` while each generation is being evaluated (its tasks submitted) and
/// `after` once it is done.
async fn evolve(
    coordinator: &Coordinator,
    plan: Plan,
    mut during: impl FnMut(u32),
    mut after: impl FnMut(u32),
) -> Evolved {
    let bender = bha_sim::builtin::builtin("bender").unwrap();
    let mut preset = DesignerPreset::paper(AlgorithmKind::Ga);
    preset.set_population(plan.population);
    let settings = preset
        .plan(&Budget {
            generations: 1,
            simulation: &bha_sim::SimSettings::paper(),
            morphologies: std::slice::from_ref(&bender),
        })
        .unwrap();
    let mut designer = Designer::new(&settings, SEED).unwrap();
    let context = Arc::new(EvalContext::TimedProbe {
        wait_us: plan.eval_wait_us,
    });
    let mut fitness_bits = Vec::new();
    for generation in 0..plan.generations {
        let genomes = designer.genomes();
        // The evaluation submits its tasks when first polled, before `during` runs (blocking
        // this thread only: the coordinator runs on the runtime's worker threads).
        let (outcomes, ()) = tokio::join!(
            tokio::time::timeout(
                Duration::from_secs(300),
                coordinator.evaluate_generation(Arc::clone(&context), genomes.clone()),
            ),
            async { tokio::task::block_in_place(|| during(generation)) },
        );
        let outcomes = outcomes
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
            .tell(&evaluations, std::slice::from_ref(&bender), SEED)
            .unwrap();
        after(generation);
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
    let reference = evolve(&embedded, plan, |_| {}, |_| {}).await;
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
    let mut churn = Churn::start(addr, plan);
    let started = Instant::now();
    let mut rss = Vec::new();
    let soaked = evolve(
        &coordinator,
        plan,
        |generation| churn.step(generation),
        |_| rss.push(rss_kib()),
    )
    .await;
    let seconds = started.elapsed().as_secs_f64();
    let faults = churn.finish();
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
