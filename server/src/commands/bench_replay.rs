//! `bha-server bench replay`: what the whole `evolve` pipeline costs per simulation, against
//! what the batch engine alone costs on the very fields that run evaluated.
//!
//! For each designer the command
//! 1. **runs `evolve`** as the command does: a coordinator with one embedded worker (batches of
//!    this CPU's SIMD lanes), the run's files written to a scratch directory; it measures the CPU
//!    time of the whole process, every thread, over the generations;
//! 2. **replays the run**: the same designer from the same seed, evaluated in this thread
//!    ([`InlineEvaluator`], the same batches), each generation's genomes recorded. Its best
//!    fitness must equal the run's bit for bit (the determinism contract), so the recorded
//!    genomes are the run's;
//! 3. **times the engine alone** on them: decodes each generation's genomes into their phase
//!    fields (timed apart) and runs them through [`World::run_batch`] in the batches the worker
//!    simulated (the generation in order, `lanes` at a time, on each morphology), in thread CPU
//!    time.
//!
//! The report splits each run's CPU per simulation into the engine, decoding (CPPN queries,
//! substrate networks), the rest of the in-process pipeline (the designer's selection and
//! reproduction, checkpoints and files: replay minus engine and decoding) and dispatch (the
//! coordinator and the worker thread: run minus replay), and gives the ratio run / engine.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use anyhow::{bail, Context};
use bha_eval::{lattice_of, Decoder, EvalContext, TaskGenome, TaskOutcome};
use bha_lab::evaluator::{BatchProgress, Evaluator, EvaluatorError, InlineEvaluator};
use bha_lab::input::load_morphology;
use bha_lab::run::config::RunConfig;
use bha_lab::run::designer::{AlgorithmKind, Designer};
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{plan_run, DesignerOptions, RunParams};
use bha_lab::run::progress::{plain_line, GenerationProgress, Progress};
use bha_lab::run::session::{Ending, Session};
use bha_lab::run::summary::Summary;
use bha_sim::{BatchPath, Morphology, World};
use serde_json::json;

use super::cpu_time::{process_cpu_seconds, Stopwatch};
use crate::cli::{BenchReplayArgs, Format};
use crate::serve::{Served, Workers};

/// The morphology of the runs when none is given and the paper's data is found.
const PAPER_MORPHOLOGY: &str = "morphologies/catheter_2.json";

/// One designer's figures, CPU seconds per simulation unless said otherwise.
struct Row {
    algorithm: AlgorithmKind,
    simulations: u64,
    best_fitness: f64,
    /// The `evolve` pipeline: the whole process, every thread.
    run: f64,
    /// The same run replayed in one thread (designer, decoding, engine, files; no dispatch).
    replay: f64,
    /// Decoding the genomes into phase fields.
    decode: f64,
    /// The batch engine on the run's fields.
    engine: f64,
    /// Wall seconds of the run.
    run_wall: f64,
}

impl Row {
    fn ratio(&self) -> f64 {
        self.run / self.engine
    }
}

pub fn run(args: BenchReplayArgs) -> anyhow::Result<ExitCode> {
    if args.population < 2 {
        bail!(
            "--population {}: a population needs at least 2 genomes",
            args.population
        );
    }
    if args.generations == 0 {
        bail!("--generations 0: a run needs at least 1 generation");
    }
    if let Some(environment) = &args.environment {
        environment
            .validate(args.profile)
            .with_context(|| format!("--environment {environment}"))?;
    }
    let specs = if args.morphology.is_empty() {
        vec![default_morphology()]
    } else {
        args.morphology.clone()
    };
    let morphologies = specs
        .iter()
        .map(|spec| {
            load_morphology(spec)
                .map(|loaded| loaded.morphology)
                .with_context(|| format!("--morphology {spec}"))
        })
        .collect::<anyhow::Result<Vec<Morphology>>>()?;
    // Every check of every designer's plan before the first run starts.
    let configs = args
        .algorithm
        .iter()
        .map(|&algorithm| {
            let params = RunParams {
                algorithm,
                seed: args.seed,
                generations: args.generations,
                population: Some(args.population as usize),
                profile: args.profile,
                environment: args.environment.unwrap_or_default(),
                options: DesignerOptions::default(),
            };
            plan_run(&params, &specs, &morphologies)
                .with_context(|| format!("--algorithm {algorithm}"))
        })
        .collect::<anyhow::Result<Vec<RunConfig>>>()?;
    let workers = Workers {
        local: 1,
        batch: World::batch_lanes(),
        listen: None,
        token: None,
        lease_timeout: None,
        tls: None,
    };
    let mut rows = Vec::with_capacity(configs.len());
    for config in configs {
        rows.push(measure(config, &morphologies, &workers, args.repeat)?);
    }
    let report = Report {
        specs,
        generations: args.generations,
        population: args.population,
        profile: args.profile,
        lanes: workers.batch,
        repeat: args.repeat,
        rows,
    };
    match args.format {
        Format::Json => report.print_json(),
        Format::Text => report.print_text(),
    }
    Ok(ExitCode::SUCCESS)
}

/// `catheter_2.json` of the paper's data where it is found, else the built-in morphology.
fn default_morphology() -> String {
    bha_paper_data::for_cli()
        .ok()
        .and_then(|data| data.path(PAPER_MORPHOLOGY).ok())
        .map_or_else(
            || super::evolve::DEFAULT_MORPHOLOGY.to_string(),
            |p| p.display().to_string(),
        )
}

/// The three measurements of one designer, `repeat` rounds of them, each figure the least of
/// its rounds (the machine's load only ever adds time).
fn measure(
    config: RunConfig,
    morphologies: &[Morphology],
    workers: &Workers,
    repeat: u32,
) -> anyhow::Result<Row> {
    let algorithm = config.run.algorithm;
    let mut row: Option<Row> = None;
    for round in 1..=repeat {
        let label = format!("{algorithm} (round {round}/{repeat})");
        eprintln!("{label}: the run, through the coordinator and one embedded worker");
        let (run_cpu, run_wall, summary) = time_run(&config, morphologies, workers)?;
        eprintln!("{label}: the replay, in this thread, recording the genomes");
        let (replay_cpu, replayed, generations) =
            time_replay(&config, morphologies, workers.batch)?;
        if replayed.best_fitness_voxels.map(f64::to_bits)
            != summary.best_fitness_voxels.map(f64::to_bits)
        {
            bail!(
                "{algorithm}: the replay's best fitness {:?} differs from the run's {:?}: the run \
                 is not reproducible (a defect; please report it)",
                replayed.best_fitness_voxels,
                summary.best_fitness_voxels
            );
        }
        eprintln!("{label}: the engine alone on the run's fields");
        let (decode, engine, simulations) = time_engine(&generations, workers.batch)?;
        if simulations != summary.evaluations * morphologies.len() as u64 {
            bail!(
                "{algorithm}: {simulations} simulations replayed, but the run made {} \
                 evaluations on {} morphologies",
                summary.evaluations,
                morphologies.len()
            );
        }
        let per_sim = |seconds: f64| seconds / simulations as f64;
        let this = Row {
            algorithm,
            simulations,
            best_fitness: summary.best_fitness_voxels.unwrap_or(f64::NAN),
            run: per_sim(run_cpu),
            replay: per_sim(replay_cpu),
            decode: per_sim(decode.as_secs_f64()),
            engine: per_sim(engine.as_secs_f64()),
            run_wall,
        };
        row = Some(match row {
            None => this,
            Some(least) => Row {
                run: least.run.min(this.run),
                replay: least.replay.min(this.replay),
                decode: least.decode.min(this.decode),
                engine: least.engine.min(this.engine),
                run_wall: least.run_wall.min(this.run_wall),
                ..least
            },
        });
    }
    row.context("no round was measured")
}

/// `evolve`'s pipeline: the process's CPU seconds over the run, its wall seconds, its summary.
fn time_run(
    config: &RunConfig,
    morphologies: &[Morphology],
    workers: &Workers,
) -> anyhow::Result<(f64, f64, Summary)> {
    let algorithm = config.run.algorithm;
    let scratch = Scratch::new(algorithm, "run")?;
    let mut session = new_session(&scratch, config, morphologies)?;
    let progress = quiet_progress(algorithm, "run");
    let served = Served::start(workers, &progress)?;
    let cpu_start = process_cpu_seconds("self");
    let clock = Stopwatch::start();
    let ending = session.run(&served.evaluator, &progress);
    let wall = clock.wall().as_secs_f64();
    let cpu = process_cpu_seconds("self")
        .zip(cpu_start)
        .map(|(b, a)| b - a)
        .context("the process's CPU time is unavailable here (/proc/self/stat)")?;
    progress.finish();
    served.shutdown();
    Ok((cpu, wall, complete(ending?)?))
}

/// The run again in this thread: its thread CPU seconds, its summary, and every generation's
/// genomes.
fn time_replay(
    config: &RunConfig,
    morphologies: &[Morphology],
    lanes: usize,
) -> anyhow::Result<(f64, Summary, Recorded)> {
    let algorithm = config.run.algorithm;
    let scratch = Scratch::new(algorithm, "replay")?;
    let mut session = new_session(&scratch, config, morphologies)?;
    let recorder = Recorder {
        inner: InlineEvaluator::new(lanes),
        generations: Mutex::new(Vec::new()),
    };
    let progress = quiet_progress(algorithm, "replay");
    let clock = Stopwatch::start();
    let ending = session.run(&recorder, &progress);
    let cpu = clock.elapsed().as_secs_f64();
    progress.finish();
    let summary = complete(ending?)?;
    let generations = recorder
        .generations
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner);
    Ok((cpu, summary, generations))
}

/// Progress of a timed run on stderr: its plain line every tenth generation and at the last.
fn quiet_progress(algorithm: AlgorithmKind, what: &'static str) -> Progress {
    Progress::observed(
        format!("{algorithm} {what}"),
        Arc::new(move |p: &GenerationProgress<'_>| {
            let generation = p.row.generation + 1;
            if generation.is_multiple_of(10) || generation == p.total_generations {
                eprintln!("{algorithm} {what}: {}", plain_line(p));
            }
        }),
    )
}

/// The summary of a run that ran to its end.
fn complete(ending: Ending) -> anyhow::Result<Summary> {
    match ending {
        Ending::Complete(summary) => Ok(*summary),
        Ending::Interrupted(done) => bail!("interrupted after {done} generations"),
    }
}

fn new_session(
    scratch: &Scratch,
    config: &RunConfig,
    morphologies: &[Morphology],
) -> anyhow::Result<Session> {
    let designer = Designer::new(&config.designer, config.run.seed)?;
    Ok(Session::create(
        RunDir::create(&scratch.0)?,
        config.clone(),
        morphologies.to_vec(),
        designer,
    )?)
}

/// A scratch run directory under the system's temporary directory, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(algorithm: AlgorithmKind, what: &str) -> anyhow::Result<Scratch> {
        let dir = std::env::temp_dir().join(format!(
            "bha-bench-replay-{}-{algorithm}-{what}",
            std::process::id()
        ));
        if dir.exists() {
            std::fs::remove_dir_all(&dir)
                .with_context(|| format!("clear the scratch directory {}", dir.display()))?;
        }
        Ok(Scratch(dir))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Every generation's evaluation context and genomes, in order.
type Recorded = Vec<(Arc<EvalContext>, Vec<TaskGenome>)>;

/// Evaluates in this thread like [`InlineEvaluator`], keeping every generation's genomes.
struct Recorder {
    inner: InlineEvaluator,
    generations: Mutex<Recorded>,
}

impl Evaluator for Recorder {
    fn evaluate(
        &self,
        context: &Arc<EvalContext>,
        genomes: Vec<TaskGenome>,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<Vec<TaskOutcome>, EvaluatorError> {
        self.generations
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push((Arc::clone(context), genomes.clone()));
        self.inner.evaluate(context, genomes, progress)
    }

    fn workers(&self) -> usize {
        1
    }
}

/// Decodes and simulates the recorded generations, `lanes` genomes at a time on each
/// morphology; the thread CPU time of decoding and of the engine, and the simulations made.
fn time_engine(generations: &Recorded, lanes: usize) -> anyhow::Result<(Duration, Duration, u64)> {
    let mut decode = Duration::ZERO;
    let mut engine = Duration::ZERO;
    let mut simulations = 0u64;
    let started = std::time::Instant::now();
    let mut last_line = started;
    for (done, (context, genomes)) in generations.iter().enumerate() {
        let EvalContext::Simulation(sim) = context.as_ref() else {
            bail!("the run evaluated something other than simulations");
        };
        let substrate = sim.substrate_id()?;
        for batch in genomes.chunks(lanes) {
            let clock = Stopwatch::start();
            let mut decoders = batch
                .iter()
                .map(|genome| Decoder::new(&sim.controller, substrate, genome))
                .collect::<Result<Vec<_>, _>>()?;
            decode += clock.elapsed();
            for (index, morphology) in sim.morphologies.iter().enumerate() {
                let world = sim.world(index)?;
                let lattice = lattice_of(morphology);
                let clock = Stopwatch::start();
                let fields = decoders
                    .iter_mut()
                    .map(|d| d.offsets(&lattice).map(|o| o.values))
                    .collect::<Result<Vec<_>, _>>()?;
                decode += clock.elapsed();
                let values: Vec<&[f64]> = fields.iter().map(Vec::as_slice).collect();
                let clock = Stopwatch::start();
                let runs = match values.as_slice() {
                    [one] => vec![world.run(one)],
                    many => world.run_batch(many),
                };
                engine += clock.elapsed();
                simulations += std::hint::black_box(runs).len() as u64;
            }
        }
        if last_line.elapsed() > Duration::from_secs(10) {
            last_line = std::time::Instant::now();
            eprintln!(
                "engine: generation {}/{} ({:.0} s)",
                done + 1,
                generations.len(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    Ok((decode, engine, simulations))
}

/// Everything measured, for printing.
struct Report {
    specs: Vec<String>,
    generations: u32,
    population: u32,
    profile: bha_sim::Profile,
    lanes: usize,
    repeat: u32,
    rows: Vec<Row>,
}

impl Report {
    fn print_json(&self) {
        let rows: Vec<_> = self
            .rows
            .iter()
            .map(|r| {
                json!({
                    "algorithm": r.algorithm.to_string(),
                    "simulations": r.simulations,
                    "best_fitness_voxels": r.best_fitness,
                    "run_cpu_ms_per_sim": r.run * 1e3,
                    "replay_cpu_ms_per_sim": r.replay * 1e3,
                    "decode_cpu_ms_per_sim": r.decode * 1e3,
                    "engine_cpu_ms_per_sim": r.engine * 1e3,
                    "designer_and_files_cpu_ms_per_sim": (r.replay - r.decode - r.engine) * 1e3,
                    "dispatch_cpu_ms_per_sim": (r.run - r.replay) * 1e3,
                    "run_over_engine": r.ratio(),
                    "run_wall_seconds": r.run_wall,
                })
            })
            .collect();
        let out = json!({
            "morphologies": self.specs,
            "generations": self.generations,
            "population": self.population,
            "profile": self.profile.name(),
            "lanes": self.lanes,
            "repeat": self.repeat,
            "batch_path": BatchPath::default_for_cpu().name(),
            "rows": rows,
        });
        println!("{out:#}");
    }

    fn print_text(&self) {
        println!(
            "{} generations x {} genomes on {}, {} profile; one embedded worker, batches of {} on the {} path",
            self.generations,
            self.population,
            self.specs.join(" + "),
            self.profile.name(),
            self.lanes,
            BatchPath::default_for_cpu().name()
        );
        if self.repeat > 1 {
            println!(
                "CPU ms per simulation, the least of {} rounds:",
                self.repeat
            );
        } else {
            println!("CPU ms per simulation:");
        }
        println!(
            "{:<10} {:>7} {:>8} {:>8} {:>8} {:>9} {:>9} {:>8} {:>11}",
            "designer",
            "sims",
            "run",
            "replay",
            "engine",
            "decoding",
            "designer",
            "dispatch",
            "run/engine"
        );
        for r in &self.rows {
            println!(
                "{:<10} {:>7} {:>8.3} {:>8.3} {:>8.3} {:>9.3} {:>9.3} {:>8.3} {:>11.3}",
                r.algorithm.to_string(),
                r.simulations,
                r.run * 1e3,
                r.replay * 1e3,
                r.engine * 1e3,
                r.decode * 1e3,
                (r.replay - r.decode - r.engine) * 1e3,
                (r.run - r.replay) * 1e3,
                r.ratio()
            );
        }
        println!(
            "run: the evolve pipeline, process CPU; replay: the same run in one thread; engine: \
             the batch engine alone on the run's fields; designer: replay - engine - decoding \
             (selection, reproduction, checkpoints and files); dispatch: run - replay"
        );
    }
}
