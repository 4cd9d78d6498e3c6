//! The generational loop: NEAT asks for CPPNs, each is decoded into a design on the server
//! ([`super::cppn::decode`]), the valid designs go to the evaluator as morphology tasks, the
//! scores go back to NEAT, and the archive keeps the best distinct designs. The whole state
//! serialises, so a checkpoint after every generation lets a stopped search continue bit for bit.

use std::sync::Arc;
use std::time::Instant;

use bha_eval::{EvalContext, MorphologyContext, TaskGenome, TaskOutcome};
use bha_evo::{Algorithm, Evaluation, Neat};
use bha_sim::Morphology;
use serde::{Deserialize, Serialize};

use super::config::SearchConfig;
use super::constraints::paper_morphology;
use super::cppn::decode;
use super::distinct::{Archive, Design};
use crate::run::history::GenerationRow;
use crate::{BatchProgress, Evaluator, EvaluatorError};

/// A reference morphology's score under the search's controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceScore {
    /// Its name.
    pub name: String,
    /// Tip displacement in voxel lengths, or why the simulation failed.
    pub evaluation: Evaluation,
}

/// Everything a search is at a generation boundary (the checkpoint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchState {
    /// The settings.
    pub config: SearchConfig,
    /// The NEAT run over design CPPNs.
    pub neat: Neat,
    /// The best distinct designs so far.
    pub archive: Archive,
    /// One row per evaluated generation (designs rejected by the decoder count as failed).
    pub history: Vec<GenerationRow>,
    /// The references' scores (computed before generation 0).
    pub reference_scores: Option<Vec<ReferenceScore>>,
}

/// Why a search stopped early.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// The evaluator stopped (interrupted, or the coordinator failed).
    #[error(transparent)]
    Evaluator(#[from] EvaluatorError),
    /// The evaluator broke its contract or NEAT refused the evaluations (a defect).
    #[error("{0}")]
    Internal(String),
}

impl SearchState {
    /// A new search (the config must be valid, see [`SearchConfig::validate`]).
    pub fn new(config: SearchConfig) -> Result<SearchState, String> {
        config.validate()?;
        let neat = Neat::new(config.neat.clone(), config.seed)
            .map_err(|e| format!("NEAT settings: {e}"))?;
        let archive = Archive::new(config.keep, config.min_difference);
        Ok(SearchState {
            config,
            neat,
            archive,
            history: Vec::new(),
            reference_scores: None,
        })
    }

    /// The best score so far, if any design was scored.
    pub fn best_fitness(&self) -> Option<f64> {
        self.neat.best().map(|(_, f)| f)
    }

    /// Whether every generation has been evaluated.
    pub fn is_complete(&self) -> bool {
        self.neat.generation() >= self.config.generations && self.reference_scores.is_some()
    }

    /// The evaluation context of every task: the profile and the uniform phase.
    pub fn context(&self) -> Arc<EvalContext> {
        Arc::new(EvalContext::Morphology(Box::new(MorphologyContext {
            settings: self.config.settings.clone(),
            phase: self.config.phase,
        })))
    }

    /// Kept design `rank` as a named morphology.
    pub fn design_morphology(&self, rank: usize) -> Morphology {
        paper_morphology(
            &self.config.design_name(rank),
            self.archive.designs[rank].cells.clone(),
        )
    }

    /// Scores the references (once, before generation 0).
    pub fn score_references(
        &mut self,
        evaluator: &dyn Evaluator,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<(), SearchError> {
        let tasks = self
            .config
            .references
            .iter()
            .map(|r| TaskGenome::Morphology(Box::new(paper_morphology(&r.name, r.cells.clone()))))
            .collect::<Vec<_>>();
        let outcomes = evaluate_all(evaluator, &self.context(), tasks, progress)?;
        self.reference_scores = Some(
            self.config
                .references
                .iter()
                .zip(outcomes)
                .map(|(r, o)| ReferenceScore {
                    name: r.name.clone(),
                    evaluation: o.evaluation,
                })
                .collect(),
        );
        Ok(())
    }

    /// Evaluates the current generation and breeds the next; returns its row and how many
    /// designs went to the evaluator (the others broke a constraint).
    pub fn step(
        &mut self,
        evaluator: &dyn Evaluator,
        progress: &(dyn Fn(BatchProgress) + Sync),
    ) -> Result<(GenerationRow, usize), SearchError> {
        let start = Instant::now();
        let generation = self.neat.generation();
        let decoded: Vec<_> = self
            .neat
            .population()
            .iter()
            .map(|genome| {
                decode(
                    genome,
                    &self.config.decoding,
                    &self.config.constraints,
                    &format!("generation-{generation}-genome-{}", genome.key),
                )
            })
            .collect();
        let tasks: Vec<TaskGenome> = decoded
            .iter()
            .flatten()
            .map(|m| TaskGenome::Morphology(Box::new(m.clone())))
            .collect();
        let evaluated = tasks.len();
        let mut outcomes = evaluate_all(evaluator, &self.context(), tasks, progress)?.into_iter();
        let mut candidates = Vec::new();
        let mut evaluations = Vec::with_capacity(decoded.len());
        for (genome, design) in self.neat.population().iter().zip(decoded) {
            let evaluation = match design {
                Err(why) => Evaluation::Failed {
                    reason: why.to_string(),
                },
                Ok(m) => {
                    let outcome = outcomes.next().ok_or_else(|| {
                        SearchError::Internal("the evaluator returned too few outcomes".into())
                    })?;
                    if let Some(fitness) = bha_evo::fitness_rank(&outcome.evaluation) {
                        candidates.push(Design {
                            cells: m.cells,
                            fitness,
                            generation,
                            genome_key: genome.key,
                        });
                    }
                    outcome.evaluation
                }
            };
            evaluations.push(evaluation);
        }
        let report = self
            .neat
            .tell(&evaluations)
            .map_err(|e| SearchError::Internal(e.to_string()))?;
        self.archive.offer(candidates, &self.config.references);
        let best_so_far = self.neat.best().map(|(_, f)| f);
        let row = GenerationRow::new(&report, best_so_far, start.elapsed().as_secs_f64());
        self.history.push(row.clone());
        Ok((row, evaluated))
    }
}

/// Evaluates `tasks`, checking that one outcome per task came back.
fn evaluate_all(
    evaluator: &dyn Evaluator,
    context: &Arc<EvalContext>,
    tasks: Vec<TaskGenome>,
    progress: &(dyn Fn(BatchProgress) + Sync),
) -> Result<Vec<TaskOutcome>, SearchError> {
    let n = tasks.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let outcomes = evaluator.evaluate(context, tasks, progress)?;
    if outcomes.len() != n {
        return Err(SearchError::Internal(format!(
            "the evaluator returned {} outcomes for {n} designs",
            outcomes.len()
        )));
    }
    Ok(outcomes)
}
