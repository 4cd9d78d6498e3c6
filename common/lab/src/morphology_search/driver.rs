//! Starting, resuming and running a search in its directory, with progress on stderr.

use std::path::Path;

use bha_evo::Algorithm;

use super::files::{check_new_dir, read_checkpoint, write_all, SearchDirError};
use super::{SearchConfig, SearchState};
use crate::run::progress::Progress;
use crate::run::watch::GenerationProgress;
use crate::Evaluator;

/// Creates a search in `dir` (absent or empty) and writes its first checkpoint. Nothing is
/// written when the config or the directory is refused.
pub fn start(dir: &Path, config: SearchConfig) -> Result<SearchState, SearchDirError> {
    check_new_dir(dir)?;
    let state = SearchState::new(config).map_err(|problem| SearchDirError::Config {
        path: None,
        problem,
    })?;
    write_all(dir, &state)?;
    Ok(state)
}

/// The stopped search in `dir`, from its checkpoint.
pub fn resume(dir: &Path) -> Result<SearchState, SearchDirError> {
    read_checkpoint(dir)
}

/// A progress reporter for `state` (its completed generations already counted).
pub fn progress_for(state: &SearchState) -> Progress {
    let total = state.config.generations;
    Progress::new(total, state.neat.generation().min(total))
}

/// Runs `state` to its last generation, writing the directory after every generation; stops
/// with the evaluator's error (e.g. interrupted), keeping the last checkpoint.
pub fn run(
    dir: &Path,
    state: &mut SearchState,
    evaluator: &dyn Evaluator,
    progress: &Progress,
) -> Result<(), SearchDirError> {
    let total = state.config.generations;
    let tasks = |p: crate::BatchProgress| progress.tasks(p.finished, p.total, p.workers);
    if state.reference_scores.is_none() {
        state.score_references(evaluator, &tasks)?;
        for score in state.reference_scores.iter().flatten() {
            progress.message(&format!(
                "reference {}: {}",
                score.name,
                match &score.evaluation {
                    bha_evo::Evaluation::Fitness(f) => format!("{f:.5} voxel lengths"),
                    bha_evo::Evaluation::Failed { reason } => format!("failed: {reason}"),
                }
            ));
        }
        write_all(dir, state)?;
    }
    while state.neat.generation() < total {
        let (row, evaluated) = state.step(evaluator, &tasks)?;
        write_all(dir, state)?;
        progress.generation(&GenerationProgress {
            row: &row,
            total_generations: total,
            evaluations_per_second: evaluated as f64 / row.seconds.max(1e-9),
            workers: evaluator.workers(),
            best: None,
        });
    }
    Ok(())
}
