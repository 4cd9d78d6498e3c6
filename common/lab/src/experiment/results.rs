//! What the report is made of: each complete cell's trials read back from their run
//! directories (best fitness, best-so-far curve, fittest genome), the size of each fittest
//! controller (Table 3), and its robustness (each fittest controller simulated on every
//! robustness morphology, through the same evaluator as the trials).

use std::collections::BTreeSet;
use std::sync::Arc;

use bha_eval::{EvalContext, TaskGenome};
use bha_evo::{hyperneat, Complexity, Evaluation};
use bha_sim::Morphology;

use super::cell::CellId;
use super::error::{ExperimentError, SizeError};
use super::matrix::{Experiment, TrialPlan};
use crate::evaluator::Evaluator;
use crate::run::designer::{AlgorithmKind, DesignerSettings};
use crate::run::dir::RunDir;
use crate::run::session::Session;

/// The size of a fittest controller, as the paper's Table 3 counts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ControllerSize {
    /// NEAT: hidden node genes of the CPPN; HyperNEAT: hidden substrate neurons on a path to
    /// the output.
    pub hidden: usize,
    /// NEAT: enabled connection genes of the CPPN; HyperNEAT: expressed substrate links.
    pub connections: usize,
    /// Distinct phase offsets (bit for bit) the controller paints on the acting voxels (a
    /// material with a non-zero expansion coefficient) of the scenario's first morphology:
    /// 1 is a uniform phase field, whatever the controller's size.
    pub distinct_phases: usize,
}

/// One complete trial.
#[derive(Clone, Debug)]
pub struct TrialResult {
    /// Trial number, from 0.
    pub trial: u32,
    /// Its seed.
    pub seed: u64,
    /// Best fitness of the run, in voxel lengths.
    pub best_fitness: f64,
    /// The fittest genome.
    pub best_genome: TaskGenome,
    /// Best-so-far fitness after each generation (from 0), in voxel lengths; a run that ended
    /// early at the NEAT fitness threshold keeps its last value to the last generation.
    pub best_so_far: Vec<f64>,
    /// The fittest controller's size (`None` for the GA, whose genome is the offsets).
    pub size: Option<ControllerSize>,
    /// Tip displacement of the fittest controller on each robustness morphology, in voxel
    /// lengths, in spec order.
    pub robustness: Vec<f64>,
    /// Evaluations made.
    pub evaluations: u64,
    /// Wall time of the run, summed over its sessions, in s.
    pub seconds: f64,
}

/// One algorithm × scenario with all its trials complete.
#[derive(Clone, Debug)]
pub struct Cell {
    /// Which cell.
    pub id: CellId,
    /// Its trials, by number.
    pub trials: Vec<TrialResult>,
}

/// The complete cells, in spec order (algorithm-major), and the labels of the others.
#[derive(Clone, Debug)]
pub struct Results {
    /// Cells whose every trial is complete.
    pub cells: Vec<Cell>,
    /// The cells with a trial missing or unfinished.
    pub incomplete: Vec<CellId>,
}

impl Results {
    /// The cell of `algorithm` on `scenario`, if complete.
    pub fn cell(&self, algorithm: AlgorithmKind, scenario: &str) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|c| c.id.algorithm == algorithm && c.id.scenario == *scenario)
    }
}

/// Reads every complete cell of `experiment` and simulates its fittest controllers on the
/// robustness set with `evaluator`.
pub fn collect(
    experiment: &Experiment,
    evaluator: &dyn Evaluator,
) -> Result<Results, ExperimentError> {
    let mut cells = Vec::new();
    let mut incomplete = Vec::new();
    let spec = &experiment.spec;
    for a in 0..spec.algorithms.len() {
        for s in 0..spec.scenarios.len() {
            let plans: Vec<&TrialPlan> = experiment
                .trials
                .iter()
                .filter(|t| t.algorithm == a && t.scenario == s)
                .collect();
            let id = CellId::new(spec.algorithms[a].kind, spec.scenarios[s].name.as_str());
            let mut trials = Vec::new();
            for plan in &plans {
                match read_trial(experiment, plan)? {
                    Some(t) => trials.push(t),
                    None => break,
                }
            }
            if trials.len() < plans.len() {
                incomplete.push(id);
                continue;
            }
            robustness(experiment, plans[0], &mut trials, evaluator)?;
            cells.push(Cell { id, trials });
        }
    }
    Ok(Results { cells, incomplete })
}

/// A trial's results, or `None` when it has not run to its end.
fn read_trial(
    experiment: &Experiment,
    plan: &TrialPlan,
) -> Result<Option<TrialResult>, ExperimentError> {
    if !plan.dir.join("config.toml").is_file() {
        return Ok(None);
    }
    let session = RunDir::open(&plan.dir)
        .and_then(|dir| Session::open(dir, &experiment.flags(plan)))
        .map_err(|source| ExperimentError::Trial {
            id: plan.id.clone(),
            source: Box::new(source),
        })?;
    if !session.is_complete() {
        return Ok(None);
    }
    let Some((genome, fitness)) = session.checkpoint.designer.best() else {
        return Err(ExperimentError::NoFittest(plan.id.clone()));
    };
    let mut rows = Vec::with_capacity(session.checkpoint.history.len());
    let mut evaluations = 0u64;
    for row in &session.checkpoint.history {
        let value = row
            .best_so_far
            .ok_or_else(|| ExperimentError::NoBestSoFar {
                id: plan.id.clone(),
                generation: row.generation,
            })?;
        evaluations += row.evaluations as u64;
        rows.push((evaluations, value));
    }
    let generations = plan.config.run.generations as usize;
    let best_so_far = if plan.config.run.algorithm.is_budgeted() {
        // One point per `population` evaluations (the budget's generations), so that every
        // designer's curve has the same axis: the best so far after the last generation that
        // ended within them (CMA-ES's generations are smaller than the population).
        let step = plan.config.run.population as u64;
        (1..=generations as u64)
            .filter_map(|k| {
                let within = rows.partition_point(|&(e, _)| e <= k * step);
                rows.get(within.saturating_sub(1)).map(|&(_, v)| v)
            })
            .collect()
    } else {
        let mut values: Vec<f64> = rows.iter().map(|&(_, v)| v).collect();
        if let Some(&last) = values.last() {
            values.resize(generations, last);
        }
        values
    };
    let morphology = &experiment.spec.scenarios[plan.scenario].morphologies[0].morphology;
    let size =
        controller_size(&session.config.designer, &genome, morphology).map_err(|source| {
            ExperimentError::Size {
                id: plan.id.clone(),
                source,
            }
        })?;
    Ok(Some(TrialResult {
        trial: plan.id.trial,
        seed: plan.seed,
        best_fitness: fitness,
        best_genome: genome,
        best_so_far,
        size,
        robustness: Vec::new(),
        evaluations: session.checkpoint.evaluations,
        seconds: session.checkpoint.seconds,
    }))
}

/// The Table 3 size of a fittest controller, its phase field counted on `morphology`.
pub fn controller_size(
    designer: &DesignerSettings,
    genome: &TaskGenome,
    morphology: &Morphology,
) -> Result<Option<ControllerSize>, SizeError> {
    let (hidden, connections) = match (designer, genome) {
        (DesignerSettings::Neat(d), TaskGenome::Neat(g)) => {
            let c = Complexity::of(g, d.neat.genome.num_outputs);
            (c.hidden_nodes, c.enabled_connections)
        }
        (DesignerSettings::HyperNeat(d), TaskGenome::HyperNeat { cppn, .. }) => {
            let c = hyperneat::complexity(cppn, &d.hyperneat)?;
            (c.hidden_neurons, c.links)
        }
        (
            DesignerSettings::Ga(_) | DesignerSettings::Cmaes(_) | DesignerSettings::NeatCmaes(_),
            TaskGenome::Ga(_),
        ) => return Ok(None),
        (d, g) => {
            return Err(SizeError::Kind {
                genome: g.kind(),
                run: d.kind(),
            })
        }
    };
    let offsets = designer.phase_offsets(genome, morphology)?;
    Ok(Some(ControllerSize {
        hidden,
        connections,
        distinct_phases: distinct_acting_phases(morphology, &offsets),
    }))
}

/// The distinct offsets (bit for bit) on the cells whose material acts.
pub fn distinct_acting_phases(morphology: &Morphology, offsets: &[f64]) -> usize {
    morphology
        .cells
        .iter()
        .zip(offsets)
        .filter(|(id, _)| {
            morphology
                .palette
                .get(id)
                .is_some_and(|m| m.cte_per_k != 0.0)
        })
        .map(|(_, v)| v.to_bits())
        .collect::<BTreeSet<u64>>()
        .len()
}

/// Simulates the fittest controller of every trial of one cell on the robustness set (one
/// batch; the cell's trials share their simulation and decoding settings).
fn robustness(
    experiment: &Experiment,
    first: &TrialPlan,
    trials: &mut [TrialResult],
    evaluator: &dyn Evaluator,
) -> Result<(), ExperimentError> {
    let set = &experiment.spec.robustness;
    if set.is_empty() {
        return Ok(());
    }
    let context = Arc::new(EvalContext::simulation(
        set.iter().map(|m| m.morphology.clone()).collect(),
        first.config.simulation.clone(),
        first.config.designer.controller_spec(),
    ));
    let genomes = trials.iter().map(|t| t.best_genome.clone()).collect();
    let outcomes = evaluator
        .evaluate(&context, genomes, &|_| {})
        .map_err(|source| ExperimentError::Robustness {
            first: first.id.clone(),
            source,
        })?;
    if outcomes.len() != trials.len() {
        return Err(ExperimentError::RobustnessControllers {
            results: outcomes.len(),
            controllers: trials.len(),
        });
    }
    for (trial, outcome) in trials.iter_mut().zip(outcomes) {
        if let Evaluation::Failed { reason } = &outcome.evaluation {
            return Err(ExperimentError::RobustnessFailed {
                trial: trial.trial,
                first: first.id.clone(),
                reason: reason.clone(),
            });
        }
        if outcome.morphologies.len() != set.len() {
            return Err(ExperimentError::RobustnessMorphologies {
                results: outcome.morphologies.len(),
                morphologies: set.len(),
            });
        }
        trial.robustness = outcome
            .morphologies
            .iter()
            .map(|m| m.tip_dz_voxels)
            .collect();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_phases_count_only_the_acting_voxels() {
        let bender = bha_sim::builtin::builtin("bender").unwrap();
        let acting = |id: &u8| bender.palette.get(id).is_some_and(|m| m.cte_per_k != 0.0);
        let first_acting = bender.cells.iter().position(acting).unwrap();
        let first_passive = bender
            .cells
            .iter()
            .position(|id| *id != 0 && !acting(id))
            .unwrap();
        let mut offsets = vec![0.25; bender.cells.len()];
        assert_eq!(distinct_acting_phases(&bender, &offsets), 1);
        offsets[first_passive] = 0.75;
        assert_eq!(
            distinct_acting_phases(&bender, &offsets),
            1,
            "passive cells do not act"
        );
        offsets[first_acting] = 0.5;
        assert_eq!(distinct_acting_phases(&bender, &offsets), 2);
    }
}
