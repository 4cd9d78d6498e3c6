//! `bha-server evolve`: parse (clap, in `cli.rs`) → validate into a typed [`Plan`] → act.
//!
//! Validation happens before anything is written or any socket is opened, so bad input leaves
//! no trace. Acting starts the coordinator (embedded local workers and, with `--listen`, a gRPC
//! endpoint for remote workers), then runs the [`Session`] to its last generation.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use bha_sim::{Morphology, Profile};

use crate::cli::{EvolveArgs, Format};
use crate::serve::{Served, Workers};
use bha_lab::experiment::CellId;
use bha_lab::input::{self, load_neat_config, spec_label};
use bha_lab::run::config::{RunConfig, RunFlags};
use bha_lab::run::designer::{AlgorithmKind, Designer};
use bha_lab::run::dir::RunDir;
use bha_lab::run::plan::{plan_run, DesignerOptions, OptionError, RunParams, PAPER_GENERATIONS};
use bha_lab::run::progress::Progress;
use bha_lab::run::session::{morphology_sha256, Ending, ExtendError, Session};
use bha_lab::run::summary::Summary;
use bha_lab::run::watch::{RunWatch, SharedWatch, TrialStart, TrialState};
use bha_lab::run::RunSetting;
use bha_lab::run::{DirInUse, RunError};
use bha_server::dashboard::{Board, DashboardSettings, RunInfo, TrialPlan as BoardTrial};
use std::sync::Arc;

/// The morphology of a run when no `--morphology` is given.
pub const DEFAULT_MORPHOLOGY: &str = "builtin:bender";

/// Exit code of a run stopped by SIGINT/SIGTERM (128 + SIGINT), resumable.
const EXIT_INTERRUPTED: u8 = 130;

/// What to run: a new run or the continuation of a stopped one.
pub enum Start {
    /// A new run in an empty directory.
    New {
        /// The run directory (created, empty).
        dir: RunDir,
        /// The resolved config.
        config: RunConfig,
        /// The loaded morphologies.
        morphologies: Vec<Morphology>,
    },
    /// `--resume`, extended to `extend_to` generations when `--generations` asks for more than
    /// the run has.
    Resume {
        /// The stopped (or finished) run.
        session: Session,
        /// The larger number of generations to extend it to.
        extend_to: Option<u32>,
    },
}

/// A validated `evolve` command line.
pub struct Plan {
    /// New run or resume.
    pub start: Start,
    /// Workers.
    pub workers: Workers,
    /// Report format.
    pub format: Format,
    /// The live dashboard, if asked for.
    pub dashboard: Option<DashboardSettings>,
}

/// A designer setting that does not fit, named by its flag (`neat_share` → `--neat-share`).
fn flag_error(e: OptionError) -> anyhow::Error {
    anyhow::anyhow!("--{} {}", e.option.replace('_', "-"), e.problem)
}

pub fn run(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    let plan = Plan::from_args(args)?;
    execute(plan)
}

impl Plan {
    /// Validates the arguments: every check that can fail happens here, before acting.
    pub fn from_args(args: EvolveArgs) -> anyhow::Result<Self> {
        let workers = Workers::from_args(&args.workers)?;
        let dashboard = args.dashboard.settings()?;
        if let Some(p) = args.population {
            if p < 2 {
                bail!("--population {p}: a population needs at least 2 genomes");
            }
        }
        if args.generations == Some(0) {
            bail!("--generations 0: a run needs at least 1 generation");
        }
        let algorithm = args.algorithm;
        let profile = args.profile;
        let start = match &args.resume {
            Some(dir) => {
                let morphologies = if args.morphology.is_empty() {
                    None
                } else {
                    Some(
                        load_morphologies(&args.morphology)?
                            .iter()
                            .zip(&args.morphology)
                            .map(|(m, spec)| Ok((spec.clone(), morphology_sha256(m)?)))
                            .collect::<anyhow::Result<_>>()?,
                    )
                };
                let flags = RunFlags {
                    algorithm,
                    profile,
                    // Checked below: more generations than the run has extends it.
                    generations: None,
                    population: args.population.map(|p| p as usize),
                    seed: args.seed,
                    morphologies,
                    allow_engine_change: args.allow_engine_change,
                };
                let session = Session::open(RunDir::open(dir)?, &flags).map_err(resume_error)?;
                let extend_to = match args.generations {
                    Some(n) if session.check_extension(n).map_err(extend_error)? => Some(n),
                    _ => None,
                };
                Start::Resume { session, extend_to }
            }
            None => {
                let algorithm = algorithm.unwrap_or(AlgorithmKind::Neat);
                let seed = args.seed.unwrap_or(0);
                let specs = if args.morphology.is_empty() {
                    vec![DEFAULT_MORPHOLOGY.to_string()]
                } else {
                    args.morphology.clone()
                };
                let morphologies = load_morphologies(&specs)?;
                let mut options = DesignerOptions {
                    neat_config: None,
                    neat_share: args.neat_share,
                    sigma0: args.sigma0,
                    ga_variant: args.ga_variant,
                    substrate: None,
                };
                options.check(algorithm).map_err(flag_error)?;
                if let Some(path) = &args.neat_config {
                    options.neat_config = Some(load_neat_config(path).context("--neat-config")?);
                    options.check(algorithm).map_err(flag_error)?;
                }
                if let Some(environment) = &args.environment {
                    environment
                        .validate(profile.unwrap_or(Profile::Paper))
                        .with_context(|| format!("--environment {environment}"))?;
                }
                let params = RunParams {
                    algorithm,
                    seed,
                    generations: args.generations.unwrap_or(PAPER_GENERATIONS),
                    population: args.population.map(|p| p as usize),
                    profile: profile.unwrap_or(Profile::Paper),
                    environment: args.environment.unwrap_or_default(),
                    options,
                };
                let config = plan_run(&params, &specs, &morphologies)?;
                let out = args
                    .out
                    .clone()
                    .unwrap_or_else(|| PathBuf::from(format!("runs/{algorithm}-seed{seed}")));
                Start::New {
                    dir: RunDir::create(&out).map_err(out_error)?,
                    config,
                    morphologies,
                }
            }
        };
        Ok(Self {
            start,
            workers,
            format: args.format,
            dashboard,
        })
    }
}

fn load_morphologies(specs: &[String]) -> anyhow::Result<Vec<Morphology>> {
    specs
        .iter()
        .map(|spec| {
            input::load_morphology(spec)
                .map(|loaded| loaded.morphology)
                .with_context(|| format!("--morphology {spec}"))
        })
        .collect()
}

/// The flag that sets a run-defining setting.
fn flag_of(setting: RunSetting) -> &'static str {
    match setting {
        RunSetting::Algorithm => "--algorithm",
        RunSetting::Profile => "--profile",
        RunSetting::Generations => "--generations",
        RunSetting::Population => "--population",
        RunSetting::Seed => "--seed",
        RunSetting::Morphologies => "--morphology",
    }
}

/// A `--resume` whose flags contradict the run, or whose run another engine made, in the flags'
/// names.
fn resume_error(e: RunError) -> anyhow::Error {
    match e {
        RunError::Mismatch {
            dir,
            setting,
            stored,
            given,
        } => {
            let flag = flag_of(setting);
            anyhow::anyhow!(
                "--resume {}: {flag} {given} does not match the run's {flag} {stored} \
                 (config.toml); drop the flag to continue the run, or start a new run with --out",
                dir.display()
            )
        }
        RunError::EngineChange(e) => super::engine_change_error(e),
        other => other.into(),
    }
}

/// A directory that cannot take the new run, in the flags' names.
fn out_error(e: RunError) -> anyhow::Error {
    match e {
        RunError::DirInUse {
            dir,
            problem: DirInUse::HoldsARun,
        } => anyhow::anyhow!(
            "--out {0}: already holds a run; continue it with --resume {0}, or choose another --out",
            dir.display()
        ),
        RunError::DirInUse { dir, problem } => {
            anyhow::anyhow!("--out {}: {problem}", dir.display())
        }
        other => other.into(),
    }
}

/// A `--generations` that cannot extend the run, in the flag's name.
fn extend_error(e: ExtendError) -> anyhow::Error {
    anyhow::anyhow!("--generations {}: {}", e.generations, e.reason)
}

fn execute(plan: Plan) -> anyhow::Result<ExitCode> {
    let mut session = match plan.start {
        Start::Resume {
            mut session,
            extend_to,
        } => {
            if let Some(n) = extend_to {
                let from = session.config.run.generations;
                session.extend(n)?;
                eprintln!(
                    "extending {} from {from} to {n} generations",
                    session.dir.root().display()
                );
            }
            session
        }
        Start::New {
            dir,
            config,
            morphologies,
        } => {
            let designer = Designer::new(&config.designer, config.run.seed)?;
            Session::create(dir, config, morphologies, designer)?
        }
    };
    let progress = Progress::new(
        session.planned_generations(),
        session.checkpoint.generations_done,
    );
    if session.is_complete() {
        progress.message(&format!(
            "{}: the run is already complete",
            session.dir.root().display()
        ));
        report(&session.summary(), plan.format)?;
        return Ok(ExitCode::SUCCESS);
    }
    if session.checkpoint.generations_done > 0 {
        progress.message(&format!(
            "resuming {} after generation {} of {}",
            session.dir.root().display(),
            session.checkpoint.generations_done,
            session.planned_generations()
        ));
    }
    let served = Served::start(&plan.workers, &progress)?;
    // A run killed between its checkpoint and the derived files is made consistent again, now
    // that everything has been checked.
    session.write_derived()?;
    let watch = match &plan.dashboard {
        Some(settings) => {
            let (label, board) = board_of(&session)?;
            served.serve_dashboard(
                settings,
                Arc::clone(&board),
                session.config.simulation.clone(),
                &|m| progress.message(m),
            )?;
            Some((label, board))
        }
        None => None,
    };
    let progress = match &watch {
        Some((label, board)) => progress.watched(label.clone(), Arc::clone(board) as SharedWatch),
        None => progress,
    };
    let ending = session.run(&served.evaluator, &progress);
    if let Some((label, board)) = &watch {
        let state = match &ending {
            Ok(Ending::Complete(_)) => TrialState::Complete,
            Ok(Ending::Interrupted(_)) => TrialState::Stopped,
            Err(_) => TrialState::Failed,
        };
        board.trial_ended(label, state);
    }
    progress.finish();
    served.shutdown();
    match ending? {
        Ending::Complete(summary) => {
            report(&summary, plan.format)?;
            Ok(ExitCode::SUCCESS)
        }
        Ending::Interrupted(done) => {
            eprintln!(
                "interrupted after {done} complete generations; continue with \
                 `bha-server evolve --resume {}`",
                session.dir.root().display()
            );
            Ok(ExitCode::from(EXIT_INTERRUPTED))
        }
    }
}

/// The dashboard's board of one run, told where the run stands; and the run's label (its
/// directory's name).
fn board_of(session: &Session) -> anyhow::Result<(String, Arc<Board>)> {
    let config = &session.config;
    let label = session
        .dir
        .root()
        .file_name()
        .map_or_else(|| "run".to_string(), |n| n.to_string_lossy().into_owned());
    let algorithm = config.run.algorithm;
    let info = RunInfo {
        command: "evolve".into(),
        name: label.clone(),
        algorithms: vec![algorithm],
        morphologies: config.morphologies.iter().map(|m| m.spec.clone()).collect(),
        profile: config.run.profile,
        seed: config.run.seed,
        population: config.run.population,
    };
    let plan = BoardTrial {
        label: label.clone(),
        cell: CellId::new(
            algorithm,
            config
                .morphologies
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(" + "),
        ),
        seed: config.run.seed,
        generations: session.planned_generations(),
        simulations_per_genome: session.morphologies.len() as u64,
        morphology: Arc::new(Morphology {
            name: spec_label(&config.morphologies[0].spec),
            ..session.morphologies[0].clone()
        }),
    };
    let board = Arc::new(Board::new(info, vec![plan]));
    board.trial_started(
        &label,
        TrialStart {
            history: &session.checkpoint.history,
            total_generations: session.planned_generations(),
            best: session.best_controller()?,
            state: TrialState::Running,
        },
    );
    Ok((label, board))
}

fn report(summary: &Summary, format: Format) -> anyhow::Result<()> {
    match format {
        Format::Text => println!("{}", summary.text()),
        Format::Json => println!(
            "{}",
            serde_json::to_string(summary).context("serialise the summary")?
        ),
    }
    Ok(())
}
