//! `bha-server bench sim`: simulations per second of each profile asked for (the paper's by
//! default) on one thread, with the cost per step and the contact pairs per step.
//!
//! For each morphology the command times `repeat` complete simulations ([`bha_sim::simulate`]:
//! preparing the world and running it) after one untimed warm-up, and separately the run alone
//! on a prepared [`World`] (what an evolution does when it evaluates many controllers on one
//! morphology), each in wall time and in thread CPU time (which other processes on the machine
//! inflate much less). With `--batch L` it also times the batch engine ([`World::run_batch`]:
//! L phase fields in lock step, one per SIMD lane), per simulation. The phase field is the
//! file's own (a .vxa with PhaseOffset) or φ = 0 everywhere; a batch's lane `l` adds `l`/100 of
//! a period to it, so the lanes differ as an evolution's controllers do.
//!
//! Default morphologies: `builtin:bender`, plus the paper's `catheter_1..3.json` when the paper's
//! data is found ([`bha_paper_data::for_cli`]: `BHA_PAPER_DATA`, else `../shared` from the current
//! directory, else `../shared` beside the workspace of the executable).

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use bha_sim::{simulate, BatchPath, Environment, Profile, World};
use serde_json::json;

use super::cpu_time::thread_cpu_time;
use crate::cli::{BenchSimArgs, Format};
use crate::commands::simulate::settings_of;
use crate::serve::MAX_BATCH;
use bha_lab::input::load_morphology;

/// Progress is printed at most this often.
const PROGRESS_EVERY: Duration = Duration::from_secs(2);

/// The morphologies timed when none is given.
fn default_specs() -> Vec<String> {
    let mut specs = vec!["builtin:bender".to_owned()];
    if let Ok(data) = bha_paper_data::for_cli() {
        specs.extend(
            bha_paper_data::MORPHOLOGIES
                .iter()
                .filter_map(|f| data.path(f).ok())
                .map(|p| p.display().to_string()),
        );
    }
    specs
}

/// Timings of one morphology in one profile.
struct Timing {
    name: String,
    spec: String,
    profile: Profile,
    voxels: usize,
    bonds: usize,
    steps: u64,
    /// Contact pairs per step of the timed field: listed by the contact rule, and those whose
    /// forces were computed (the physical model leaves out the pairs out of reach).
    pairs_per_step: [f64; 2],
    /// Rebuilds of the timed field's collision list per 100 steps.
    rebuilds_per_100_steps: f64,
    /// Mean wall time of one complete simulation (prepare + run), in ms.
    ms_per_sim: f64,
    /// Mean thread CPU time of one complete simulation, in ms (if the OS reports it).
    cpu_ms_per_sim: Option<f64>,
    /// Mean wall time of one run on a prepared world, in ms.
    run_ms_per_sim: f64,
    /// Mean thread CPU time of one run on a prepared world, in ms (if the OS reports it).
    run_cpu_ms_per_sim: Option<f64>,
    /// Wall time of preparing the world once, in ms.
    prepare_ms: f64,
    /// The batch engine's figures, with `--batch`.
    batch: Option<BatchTiming>,
}

/// The batch engine's timings of one morphology.
struct BatchTiming {
    /// Fields per batch.
    lanes: usize,
    /// The instruction set the batches ran on.
    path: BatchPath,
    /// Mean wall time per simulation (batch time / lanes), in ms.
    run_ms_per_sim: f64,
    /// Mean thread CPU time per simulation, in ms (if the OS reports it).
    run_cpu_ms_per_sim: Option<f64>,
}

/// Runs `f` `repeat` times; its mean wall and thread CPU time per call, in ms, each divided by
/// `per_call` (simulations a call makes).
fn timed(
    repeat: usize,
    per_call: usize,
    mut f: impl FnMut(usize) -> anyhow::Result<()>,
) -> anyhow::Result<(f64, Option<f64>)> {
    let sims = (repeat * per_call) as f64;
    let cpu_start = thread_cpu_time();
    let start = Instant::now();
    for i in 0..repeat {
        f(i)?;
    }
    let wall = start.elapsed().as_secs_f64() * 1e3 / sims;
    let cpu = cpu_start
        .zip(thread_cpu_time())
        .map(|(a, b)| b.saturating_sub(a).as_secs_f64() * 1e3 / sims);
    Ok((wall, cpu))
}

/// The instruction set a batch of `lanes` fields runs on: the one it fills where this CPU has it,
/// else this CPU's default.
fn batch_path(lanes: usize) -> BatchPath {
    BatchPath::available()
        .into_iter()
        .find(|p| p.lanes() == lanes)
        .unwrap_or_else(BatchPath::default_for_cpu)
}

fn time_morphology(
    spec: &str,
    profile: Profile,
    environment: Option<Environment>,
    repeat: usize,
    batch: Option<usize>,
) -> anyhow::Result<Timing> {
    let loaded = load_morphology(spec)?;
    let morphology = &loaded.morphology;
    let settings = settings_of(spec, profile, environment, None)?;
    let phases = loaded
        .phase_offsets
        .clone()
        .unwrap_or_else(|| vec![0.0; morphology.cell_count()]);
    let prepare_start = Instant::now();
    let world = World::new(morphology, &settings).with_context(|| spec.to_owned())?;
    let prepare_ms = prepare_start.elapsed().as_secs_f64() * 1e3;
    let warm = world.run(&phases).with_context(|| spec.to_owned())?; // untimed
    let per_step = |n: u64| n as f64 / warm.steps.max(1) as f64;
    let pairs_per_step = [
        per_step(warm.collision_pair_steps),
        per_step(warm.contact_pair_steps),
    ];
    let rebuilds_per_100_steps = 100.0 * per_step(warm.collision_rebuilds as u64);

    let mut last_progress = Instant::now();
    let mut progress = |phase: &str, i: usize| {
        if last_progress.elapsed() >= PROGRESS_EVERY {
            eprintln!("bench sim: {spec} ({profile}): {phase} {i}/{repeat}");
            last_progress = Instant::now();
        }
    };
    let (ms_per_sim, cpu_ms_per_sim) = timed(repeat, 1, |i| {
        std::hint::black_box(simulate(morphology, &phases, &settings)?);
        progress("complete simulations", i + 1);
        Ok(())
    })?;
    let (run_ms_per_sim, run_cpu_ms_per_sim) = timed(repeat, 1, |i| {
        std::hint::black_box(world.run(&phases)?);
        progress("runs on a prepared world", i + 1);
        Ok(())
    })?;
    let batch = match batch {
        None => None,
        Some(lanes) => {
            let fields: Vec<Vec<f64>> = (0..lanes)
                .map(|l| phases.iter().map(|p| p + l as f64 * 0.01).collect())
                .collect();
            let fields: Vec<&[f64]> = fields.iter().map(Vec::as_slice).collect();
            let batches = repeat.div_ceil(lanes);
            let path = batch_path(lanes);
            let (run_ms_per_sim, run_cpu_ms_per_sim) = timed(batches, lanes, |i| {
                for outcome in std::hint::black_box(world.run_batch_on(path, &fields)) {
                    outcome?;
                }
                progress("batched runs", (i + 1) * lanes);
                Ok(())
            })?;
            Some(BatchTiming {
                lanes,
                path,
                run_ms_per_sim,
                run_cpu_ms_per_sim,
            })
        }
    };
    Ok(Timing {
        name: morphology.name.clone(),
        spec: spec.to_owned(),
        profile,
        voxels: world.voxels(),
        bonds: world.bonds(),
        steps: world.steps(),
        pairs_per_step,
        rebuilds_per_100_steps,
        ms_per_sim,
        cpu_ms_per_sim,
        run_ms_per_sim,
        run_cpu_ms_per_sim,
        prepare_ms,
        batch,
    })
}

impl Timing {
    /// The CPU time (else wall time) per step of a run on the prepared world, in µs: the batch
    /// engine's per simulation where it was timed, else the single run's.
    fn run_us_per_step(&self) -> f64 {
        let ms = match &self.batch {
            Some(b) => b.run_cpu_ms_per_sim.unwrap_or(b.run_ms_per_sim),
            None => self.run_cpu_ms_per_sim.unwrap_or(self.run_ms_per_sim),
        };
        ms * 1e3 / self.steps.max(1) as f64
    }

    /// This row's cost per step over the paper profile's row of the same morphology, if both
    /// were timed.
    fn per_step_ratio(&self, all: &[Timing]) -> Option<f64> {
        let paper = all
            .iter()
            .find(|t| t.spec == self.spec && t.profile == Profile::Paper)?;
        Some(self.run_us_per_step() / paper.run_us_per_step())
    }
}

pub fn run(args: BenchSimArgs) -> anyhow::Result<ExitCode> {
    if args.repeat == 0 {
        bail!("--repeat 0: at least one simulation per morphology is needed");
    }
    if let Some(lanes) = args.batch {
        if !(1..=MAX_BATCH).contains(&lanes) {
            bail!("--batch {lanes}: must be in 1..={MAX_BATCH} (phase fields per batch)");
        }
    }
    let specs = if args.morphology.is_empty() {
        default_specs()
    } else {
        args.morphology.clone()
    };
    let mut profiles = args.profile.clone();
    profiles.dedup();
    let mut timings = Vec::with_capacity(specs.len() * profiles.len());
    for spec in &specs {
        for &profile in &profiles {
            eprintln!(
                "bench sim: {spec}: {} simulations ({profile} profile, one thread)",
                args.repeat
            );
            let environment = args.environment.filter(|_| profile == Profile::Physical);
            timings.push(time_morphology(
                spec,
                profile,
                environment,
                args.repeat,
                args.batch,
            )?);
        }
    }
    let environment = args
        .environment
        .as_ref()
        .filter(|e| !e.is_none() && profiles.contains(&Profile::Physical))
        .map(|e| e.to_string());
    let report = Report {
        args: &args,
        profiles: &profiles,
        environment: environment.as_deref(),
        timings: &timings,
    };
    match args.format {
        Format::Json => report.print_json(),
        Format::Text => report.print_text(),
    }
    Ok(ExitCode::SUCCESS)
}

/// What `bench sim` measured, to print.
struct Report<'a> {
    args: &'a BenchSimArgs,
    profiles: &'a [Profile],
    /// The `physical` rows' environment, where one was given.
    environment: Option<&'a str>,
    timings: &'a [Timing],
}

impl Report<'_> {
    fn print_json(&self) {
        let (args, profiles, environment, timings) =
            (self.args, self.profiles, self.environment, self.timings);
        let rows: Vec<_> = timings
            .iter()
            .map(|t| {
                json!({
                    "morphology": t.name,
                    "spec": t.spec,
                    "profile": t.profile.name(),
                    "listed_pairs_per_step": t.pairs_per_step[0],
                    "computed_pairs_per_step": t.pairs_per_step[1],
                    "rebuilds_per_100_steps": t.rebuilds_per_100_steps,
                    "run_us_per_step": t.run_us_per_step(),
                    "per_step_vs_paper": t.per_step_ratio(timings),
                    "voxels": t.voxels,
                    "bonds": t.bonds,
                    "steps": t.steps,
                    "ms_per_sim": t.ms_per_sim,
                    "cpu_ms_per_sim": t.cpu_ms_per_sim,
                    "sims_per_s": 1e3 / t.ms_per_sim,
                    "run_ms_per_sim": t.run_ms_per_sim,
                    "run_cpu_ms_per_sim": t.run_cpu_ms_per_sim,
                    "prepare_ms": t.prepare_ms,
                    "batch": t.batch.as_ref().map(|b| json!({
                        "lanes": b.lanes,
                        "path": b.path.name(),
                        "run_ms_per_sim": b.run_ms_per_sim,
                        "run_cpu_ms_per_sim": b.run_cpu_ms_per_sim,
                        "speedup_cpu": b.run_cpu_ms_per_sim
                            .zip(t.run_cpu_ms_per_sim)
                            .map(|(b, s)| s / b),
                    })),
                })
            })
            .collect();
        let report = json!({
            "profiles": profiles.iter().map(|p| p.name()).collect::<Vec<_>>(),
            "environment": environment,
            "threads": 1,
            "repeat": args.repeat,
            "batch_lanes_of_cpu": World::batch_lanes(),
            "morphologies": rows,
        });
        println!("{report}");
    }

    fn print_text(&self) {
        let (args, profiles, environment, timings) =
            (self.args, self.profiles, self.environment, self.timings);
        let names: Vec<&str> = profiles.iter().map(|p| p.name()).collect();
        println!(
            "{} profile{}{}, one thread, {} simulations per morphology",
            names.join(" and "),
            if names.len() > 1 { "s" } else { "" },
            environment.map_or(String::new(), |e| format!(" (physical in {e})")),
            args.repeat
        );
        println!(
            "{:<28} {:>8} {:>6} {:>6} {:>5} {:>10} {:>9} {:>12} {:>10} {:>14}",
            "morphology",
            "profile",
            "voxels",
            "bonds",
            "steps",
            "ms/sim",
            "sims/s",
            "run ms/sim",
            "CPU ms/sim",
            "run CPU ms/sim"
        );
        let cpu = |ms: Option<f64>| ms.map_or("n/a".to_owned(), |ms| format!("{ms:.3}"));
        for t in timings {
            println!(
                "{:<28} {:>8} {:>6} {:>6} {:>5} {:>10.3} {:>9.1} {:>12.3} {:>10} {:>14}",
                t.name,
                t.profile.name(),
                t.voxels,
                t.bonds,
                t.steps,
                t.ms_per_sim,
                1e3 / t.ms_per_sim,
                t.run_ms_per_sim,
                cpu(t.cpu_ms_per_sim),
                cpu(t.run_cpu_ms_per_sim)
            );
        }
        if let Some(lanes) = args.batch {
            println!(
                "batch engine, {lanes} fields per batch on the {} path (this CPU's default: {} lanes):",
                batch_path(lanes).name(),
                World::batch_lanes()
            );
            println!(
                "{:<28} {:>8} {:>18} {:>22} {:>16}",
                "morphology", "profile", "batch run ms/sim", "batch run CPU ms/sim", "CPU speed-up"
            );
            for t in timings {
                let Some(b) = &t.batch else { continue };
                let speedup = b
                    .run_cpu_ms_per_sim
                    .zip(t.run_cpu_ms_per_sim)
                    .map_or("n/a".to_owned(), |(b, s)| format!("{:.2}x", s / b));
                println!(
                    "{:<28} {:>8} {:>18.3} {:>22} {:>16}",
                    t.name,
                    t.profile.name(),
                    b.run_ms_per_sim,
                    cpu(b.run_cpu_ms_per_sim),
                    speedup
                );
            }
        }
        println!(
            "per step ({} run, CPU where the OS reports it) and contact pairs per step:",
            if args.batch.is_some() {
                "batch"
            } else {
                "single"
            }
        );
        println!(
            "{:<28} {:>8} {:>10} {:>10} {:>14} {:>16} {:>18}",
            "morphology",
            "profile",
            "us/step",
            "vs paper",
            "listed pairs",
            "computed pairs",
            "rebuilds/100 steps"
        );
        for t in timings {
            let ratio = t
                .per_step_ratio(timings)
                .map_or("n/a".to_owned(), |r| format!("{r:.2}x"));
            println!(
                "{:<28} {:>8} {:>10.2} {:>10} {:>14.1} {:>16.1} {:>18.1}",
                t.name,
                t.profile.name(),
                t.run_us_per_step(),
                ratio,
                t.pairs_per_step[0],
                t.pairs_per_step[1],
                t.rebuilds_per_100_steps,
            );
        }
    }
}
