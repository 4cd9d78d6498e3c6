//! A live view of runs (the dashboard of `bha-server`): what a run tells an onlooker while it goes
//! on. A [`RunWatch`] hears every trial start and end and every finished generation, with the
//! fittest controller whenever it improves. It is called on the runs' own threads, so an
//! implementation must only record (briefly, without blocking) and do its work elsewhere; it
//! changes nothing in the run.

use std::sync::Arc;

use bha_eval::TaskGenome;

use super::history::GenerationRow;
/// The progress of a generation, as a watcher hears it (it lives with the progress line).
pub use super::progress::GenerationProgress;

/// The fittest controller of a run, when it has just improved.
#[derive(Clone, Debug)]
pub struct BestController {
    /// Its genome.
    pub genome: TaskGenome,
    /// Its fitness: mean tip displacement over the run's morphologies, in voxel lengths.
    pub fitness: f64,
    /// The generation (from 0) in which it was evaluated.
    pub generation: u32,
    /// Its phase offsets on the run's first morphology, one per lattice cell (z, y, x order).
    pub offsets: Vec<f64>,
}

/// How a trial (or the one run of `evolve`) stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrialState {
    /// Running in this invocation.
    Running,
    /// Complete (found complete, or finished now).
    Complete,
    /// Stopped at a checkpoint (interrupted, or the invocation ended on an error elsewhere).
    Stopped,
    /// Ended on an error.
    Failed,
}

impl TrialState {
    /// Lower-case name, as the dashboard's JSON gives it.
    pub fn name(self) -> &'static str {
        match self {
            TrialState::Running => "running",
            TrialState::Complete => "complete",
            TrialState::Stopped => "stopped",
            TrialState::Failed => "failed",
        }
    }
}

/// What a watcher hears of a trial when it starts or is found complete: its history so far
/// (every generation already in its checkpoint) and its fittest controller so far.
pub struct TrialStart<'a> {
    /// Generations already done (non-empty on resume, or for a complete trial).
    pub history: &'a [GenerationRow],
    /// Generations the trial will have in all.
    pub total_generations: u32,
    /// Its fittest controller so far, if any genome succeeded.
    pub best: Option<BestController>,
    /// `Running` or `Complete` (a trial skipped because it is done).
    pub state: TrialState,
}

/// Receives what runs do. `label` names the trial (`ALGORITHM/SCENARIO/trial-NN`, or the run
/// directory's name for `evolve`).
pub trait RunWatch: Send + Sync {
    /// A trial starts, continues from its checkpoint, or is found complete.
    fn trial_started(&self, label: &str, start: TrialStart<'_>);
    /// A generation of a running trial is done (`p.best` is set when its fittest controller
    /// improved).
    fn generation(&self, label: &str, p: &GenerationProgress<'_>);
    /// A running trial ended.
    fn trial_ended(&self, label: &str, state: TrialState);
}

/// A watcher shared by the runs that report to it.
pub type SharedWatch = Arc<dyn RunWatch>;
