//! Progress of a whole experiment on stderr: trials done/running/total, generations,
//! evaluations per second, workers and the estimated time left — a bar on a terminal, else a
//! line when a trial ends and at most every [`LINE_INTERVAL`] in between. The time left is
//! extrapolated from this invocation's pace in simulations, not generations (a set-of-nine
//! generation costs nine single-morphology ones):
//!
//! ```text
//! experiment: trials 3/60 done, 2 running | generations 640/12000 | 95.1 evals/s | 2 workers | eta 1h59m
//! ```

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::ProgressBar;

use super::matrix::Experiment;
use crate::run::progress::{clear, print_above, terminal_bar};
use crate::run::watch::GenerationProgress;
use crate::run::watch::SharedWatch;

/// Least time between two plain progress lines while trials run.
pub const LINE_INTERVAL: Duration = Duration::from_secs(10);

#[derive(Debug)]
struct State {
    trials_total: usize,
    trials_done: usize,
    running: usize,
    generations_total: u64,
    generations_done: u64,
    /// The ETA's unit, work: a generation weighs its trial's simulations per genome (the
    /// morphologies of its scenario: a set-of-nine generation weighs nine).
    work_total: u64,
    work_done: u64,
    /// Work and evaluations done by this invocation (for the ETA and the rate).
    session_work: u64,
    session_evaluations: u64,
    workers: usize,
    last_line: Option<Instant>,
}

/// Receives every finished generation of every trial of an observed experiment
/// ([`MatrixProgress::observed`]), with the trial's label (`neat/bha2/trial-03`).
pub type TrialObserver = Arc<dyn Fn(&str, &GenerationProgress<'_>) + Send + Sync>;

/// The experiment's progress reporter, shared by every trial thread.
pub struct MatrixProgress {
    state: Mutex<State>,
    bar: Option<ProgressBar>,
    start: Instant,
    watch: Option<SharedWatch>,
    observer: Option<TrialObserver>,
}

impl MatrixProgress {
    /// A reporter for `trials` trials of `generations` generations each, every generation of
    /// weight 1.
    pub fn new(trials: usize, generations: u32) -> MatrixProgress {
        let total = trials as u64 * u64::from(generations);
        MatrixProgress::with_totals(trials, total, total)
    }

    /// A reporter for the selected trials of `experiment`: their planned generations (CMA-ES
    /// trials have more, smaller generations than the others: see
    /// [`crate::run::designer::DesignerSettings::planned_generations`]), each weighing its
    /// trial's simulations per genome in the estimate of the time left.
    pub fn for_experiment(experiment: &Experiment) -> MatrixProgress {
        let (mut generations, mut work) = (0u64, 0u64);
        for &i in &experiment.selected {
            let trial = &experiment.trials[i];
            let planned = u64::from(trial.planned_generations());
            generations += planned;
            work += planned * trial.weight();
        }
        MatrixProgress::with_totals(experiment.selected.len(), generations, work)
    }

    fn with_totals(trials: usize, generations_total: u64, work_total: u64) -> MatrixProgress {
        let bar = terminal_bar(
            generations_total,
            "gen {pos}/{len} [{bar:30}] {elapsed_precise} | {msg}",
        );
        MatrixProgress {
            state: Mutex::new(State {
                trials_total: trials,
                trials_done: 0,
                running: 0,
                generations_total,
                generations_done: 0,
                work_total,
                work_done: 0,
                session_work: 0,
                session_evaluations: 0,
                workers: 0,
                last_line: None,
            }),
            bar,
            start: Instant::now(),
            watch: None,
            observer: None,
        }
    }

    /// The same reporter, with an observer that hears of every finished generation of every
    /// trial (Python's `experiment(callback=...)`).
    pub fn observed(mut self, observer: TrialObserver) -> MatrixProgress {
        self.observer = Some(observer);
        self
    }

    /// The same reporter, with a live view that hears of every trial and generation.
    pub fn watched(mut self, watch: SharedWatch) -> MatrixProgress {
        self.watch = Some(watch);
        self
    }

    /// The live view, if any.
    pub fn watch(&self) -> Option<&SharedWatch> {
        self.watch.as_ref()
    }

    fn update(&self, force_line: bool, f: impl FnOnce(&mut State)) {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut s);
        let text = self.line(&s);
        match &self.bar {
            Some(bar) => {
                bar.set_position(s.generations_done);
                bar.set_message(text);
            }
            None => {
                let due = s.last_line.is_none_or(|t| t.elapsed() >= LINE_INTERVAL);
                if force_line || due {
                    s.last_line = Some(Instant::now());
                    eprintln!("experiment: {text}");
                }
            }
        }
    }

    fn line(&self, s: &State) -> String {
        let elapsed = self.start.elapsed().as_secs_f64();
        let rate = s.session_evaluations as f64 / elapsed.max(1e-9);
        let eta = if s.session_work == 0 {
            "-".to_string()
        } else {
            let left = s.work_total.saturating_sub(s.work_done) as f64;
            duration_text(left * elapsed / s.session_work as f64)
        };
        format!(
            "trials {}/{} done, {} running | generations {}/{} | {rate:.1} evals/s | {} workers | eta {eta}",
            s.trials_done,
            s.trials_total,
            s.running,
            s.generations_done,
            s.generations_total,
            s.workers
        )
    }

    /// A trial found already complete (skipped), with its generations and their `weight`
    /// ([`super::matrix::TrialPlan::weight`]).
    pub fn trial_skipped(&self, generations: u32, weight: u64) {
        self.update(false, |s| {
            s.trials_done += 1;
            s.generations_done += u64::from(generations);
            s.work_done += u64::from(generations) * weight;
        });
    }

    /// A trial of generations of `weight` starts or continues after `generations_done`.
    pub fn trial_started(&self, generations_done: u32, weight: u64) {
        self.update(false, |s| {
            s.running += 1;
            s.generations_done += u64::from(generations_done);
            s.work_done += u64::from(generations_done) * weight;
        });
    }

    /// A generation of `weight` of the running trial `trial` (its label) is done.
    pub fn generation(&self, trial: &str, p: &GenerationProgress<'_>, weight: u64) {
        self.update(false, |s| {
            s.generations_done += 1;
            s.work_done += weight;
            s.session_work += weight;
            s.session_evaluations += p.row.evaluations as u64;
            s.workers = p.workers;
        });
        if let Some(observer) = &self.observer {
            observer(trial, p);
        }
    }

    /// A running trial of generations of `weight` ended: complete (`finished`) or interrupted.
    /// A run that stopped early at the NEAT fitness threshold is complete with
    /// `skipped_generations` never evaluated.
    pub fn trial_ended(&self, label: &str, finished: bool, skipped_generations: u32, weight: u64) {
        self.message(&format!(
            "{label}: {}",
            if finished { "complete" } else { "interrupted" }
        ));
        self.update(true, |s| {
            s.running = s.running.saturating_sub(1);
            if finished {
                s.trials_done += 1;
                s.generations_done += u64::from(skipped_generations);
                s.work_done += u64::from(skipped_generations) * weight;
            }
        });
    }

    /// The generations and the work (generations weighted by simulations per genome) of the
    /// trials this reporter counts.
    pub fn totals(&self) -> (u64, u64) {
        let s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        (s.generations_total, s.work_total)
    }

    /// Prints a message without disturbing the bar.
    pub fn message(&self, text: &str) {
        print_above(&self.bar, text);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        clear(&self.bar);
    }

    /// Seconds since the reporter was made.
    pub fn elapsed_seconds(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

/// `1h02m`, `3m05s`, `12s`.
pub fn duration_text(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}
