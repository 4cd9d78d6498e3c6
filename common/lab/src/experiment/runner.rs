//! Running the selected trials of an [`Experiment`]: several trials in flight at once, each
//! on its own thread driving one [`Session`] through the same evaluator, so that the workers
//! stay busy even when one generation has fewer genomes than they have threads (and while a
//! trial breeds). Every trial is a pure function of its config and seed, so its results do
//! not depend on how many ran together. A trial directory that already holds a complete run
//! is skipped, a stopped one continues from its checkpoint.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::error::ExperimentError;
use super::matrix::{Experiment, TrialPlan};
use super::progress::MatrixProgress;
use crate::evaluator::Evaluator;
use crate::files::FileError;
use crate::run::designer::Designer;
use crate::run::dir::RunDir;
use crate::run::progress::{GenerationObserver, Progress};
use crate::run::session::{Ending, Session};
use crate::run::watch::{TrialStart, TrialState};
use crate::run::RunError;

/// Trials in flight when nothing else is known: one breeds while the other is evaluated.
pub const MIN_IN_FLIGHT: usize = 2;
/// How often the scheduler looks at finished trials and the number of workers.
const POLL: Duration = Duration::from_millis(50);

/// How the trials are run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// At most this many trials at once; `None`: enough to give every worker two genomes
    /// ([`in_flight`]).
    pub max_in_flight: Option<usize>,
}

/// How the selected trials ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatrixEnding {
    /// Every selected trial is complete.
    Complete,
    /// Interrupted (SIGINT/SIGTERM); every trial keeps its last checkpoint.
    Interrupted,
}

/// Trials to keep in flight for `workers` workers and generations of `population` genomes:
/// enough that every worker can hold two tasks, at least [`MIN_IN_FLIGHT`].
pub fn in_flight(workers: usize, population: usize) -> usize {
    (2 * workers).div_ceil(population.max(1)).max(MIN_IN_FLIGHT)
}

enum TrialEnd {
    Complete,
    Interrupted,
}

/// Runs the selected trials of `experiment` (after [`Experiment::start`]).
pub fn run_trials(
    experiment: &Experiment,
    evaluator: &dyn Evaluator,
    progress: &Arc<MatrixProgress>,
    options: RunOptions,
) -> Result<MatrixEnding, ExperimentError> {
    experiment.start()?;
    let queue: Mutex<VecDeque<&TrialPlan>> = Mutex::new(
        experiment
            .selected
            .iter()
            .map(|&i| &experiment.trials[i])
            .collect(),
    );
    let stop = AtomicBool::new(false);
    let mut interrupted = false;
    let mut first_error: Option<ExperimentError> = None;
    std::thread::scope(|scope| {
        let mut running = Vec::new();
        loop {
            let mut still = Vec::new();
            for handle in running.drain(..) {
                let handle: std::thread::ScopedJoinHandle<'_, Result<TrialEnd, ExperimentError>> =
                    handle;
                if !handle.is_finished() {
                    still.push(handle);
                    continue;
                }
                match handle.join() {
                    Ok(Ok(TrialEnd::Complete)) => {}
                    Ok(Ok(TrialEnd::Interrupted)) => {
                        interrupted = true;
                        stop.store(true, Ordering::SeqCst);
                    }
                    Ok(Err(e)) => {
                        stop.store(true, Ordering::SeqCst);
                        first_error.get_or_insert(e);
                    }
                    Err(_) => {
                        stop.store(true, Ordering::SeqCst);
                        first_error.get_or_insert(ExperimentError::Panicked);
                    }
                }
            }
            running = still;
            let target = options
                .max_in_flight
                .unwrap_or_else(|| in_flight(evaluator.workers(), experiment.spec.population));
            while !stop.load(Ordering::SeqCst) && running.len() < target.max(1) {
                let next = queue.lock().unwrap_or_else(|e| e.into_inner()).pop_front();
                let Some(trial) = next else { break };
                running
                    .push(scope.spawn(move || run_trial(experiment, trial, evaluator, progress)));
            }
            let queue_empty = queue.lock().unwrap_or_else(|e| e.into_inner()).is_empty();
            if running.is_empty() && (queue_empty || stop.load(Ordering::SeqCst)) {
                break;
            }
            std::thread::sleep(POLL);
        }
    });
    if let Some(e) = first_error {
        return Err(e);
    }
    Ok(if interrupted {
        MatrixEnding::Interrupted
    } else {
        MatrixEnding::Complete
    })
}

/// Opens the trial's run (continuing it) or creates it. A trial directory without
/// `config.toml` is a run whose creation was cut short (the config is written last); it is
/// emptied and created again.
pub fn open_or_create(
    experiment: &Experiment,
    trial: &TrialPlan,
) -> Result<Session, ExperimentError> {
    let scenario = &experiment.spec.scenarios[trial.scenario];
    let of_trial = |source| ExperimentError::Trial {
        id: trial.id.clone(),
        source: Box::new(source),
    };
    if trial.dir.join("config.toml").is_file() {
        return RunDir::open(&trial.dir)
            .and_then(|dir| Session::open(dir, &experiment.flags(trial)))
            .map_err(of_trial);
    }
    if trial.dir.exists() {
        std::fs::remove_dir_all(&trial.dir).map_err(FileError::at(
            &trial.dir,
            "cannot clear an unfinished trial",
        ))?;
    }
    let morphologies = scenario
        .morphologies
        .iter()
        .map(|m| m.morphology.clone())
        .collect();
    Designer::new(&trial.config.designer, trial.config.run.seed)
        .map_err(RunError::from)
        .and_then(|designer| {
            let dir = RunDir::create(&trial.dir)?;
            Session::create(dir, trial.config.clone(), morphologies, designer)
        })
        .map_err(of_trial)
}

fn run_trial(
    experiment: &Experiment,
    trial: &TrialPlan,
    evaluator: &dyn Evaluator,
    progress: &Arc<MatrixProgress>,
) -> Result<TrialEnd, ExperimentError> {
    let mut session = open_or_create(experiment, trial)?;
    let of_trial = |source| ExperimentError::Trial {
        id: trial.id.clone(),
        source: Box::new(source),
    };
    let weight = trial.weight();
    let watch = progress.watch().cloned();
    let complete = session.is_complete();
    if let Some(watch) = &watch {
        watch.trial_started(
            &trial.label(),
            TrialStart {
                history: &session.checkpoint.history,
                total_generations: session.planned_generations(),
                best: session.best_controller().map_err(of_trial)?,
                state: if complete {
                    TrialState::Complete
                } else {
                    TrialState::Running
                },
            },
        );
    }
    if complete {
        progress.trial_skipped(session.planned_generations(), weight);
        return Ok(TrialEnd::Complete);
    }
    progress.trial_started(session.checkpoint.generations_done, weight);
    let shared = Arc::clone(progress);
    let label = trial.label();
    let observer: GenerationObserver = Arc::new(move |p| shared.generation(&label, p, weight));
    let mut run_progress = Progress::observed(trial.label(), observer);
    if let Some(watch) = &watch {
        run_progress = run_progress.watched(trial.label(), Arc::clone(watch));
    }
    let ending = session.run(evaluator, &run_progress).map_err(of_trial);
    let (state, end) = match ending {
        Ok(Ending::Complete(_)) => {
            let skipped = session
                .planned_generations()
                .saturating_sub(session.checkpoint.generations_done);
            progress.trial_ended(&trial.label(), true, skipped, weight);
            (TrialState::Complete, Ok(TrialEnd::Complete))
        }
        Ok(Ending::Interrupted(_)) => {
            progress.trial_ended(&trial.label(), false, 0, weight);
            (TrialState::Stopped, Ok(TrialEnd::Interrupted))
        }
        Err(e) => {
            progress.trial_ended(&trial.label(), false, 0, weight);
            (TrialState::Failed, Err(e))
        }
    };
    if let Some(watch) = &watch {
        watch.trial_ended(&trial.label(), state);
    }
    end
}
