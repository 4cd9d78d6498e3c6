//! `report/trials.jsonl`: one line per trial of the complete cells — its algorithm, scenario,
//! number, seed, best fitness (every bit: JSON numbers round-trip) and fittest genome — so that
//! a published study can be checked without its run directories: decode a genome, simulate it,
//! and get the published fitness bit for bit.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use bha_eval::{EvalContext, TaskGenome};
use bha_evo::Evaluation;

use super::ExperimentReportError;
use crate::evaluator::Evaluator;
use crate::experiment::cell::{CellId, ScenarioName, TrialId};
use crate::experiment::matrix::Experiment;
use crate::experiment::results::Results;
use crate::files::SerialiseError;
use crate::run::designer::AlgorithmKind;

/// One line of `trials.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialLine {
    /// The trial's designer.
    pub algorithm: AlgorithmKind,
    /// The trial's scenario.
    pub scenario: ScenarioName,
    /// The trial's number, from 0.
    pub trial: u32,
    /// Its seed.
    pub seed: u64,
    /// Best fitness of the run, in voxel lengths.
    pub best_fitness_voxels: f64,
    /// The fittest genome, as the wire and `best_genome.json` carry it.
    pub genome: TaskGenome,
}

impl TrialLine {
    /// The trial the line is of.
    pub fn id(&self) -> TrialId {
        CellId::new(self.algorithm, self.scenario.clone()).trial(self.trial)
    }
}

/// The text of `trials.jsonl` (cells in spec order, trials by number).
pub fn trials_jsonl(results: &Results) -> Result<String, SerialiseError> {
    let mut out = String::new();
    for cell in &results.cells {
        for t in &cell.trials {
            let line = TrialLine {
                algorithm: cell.id.algorithm,
                scenario: cell.id.scenario.clone(),
                trial: t.trial,
                seed: t.seed,
                best_fitness_voxels: t.best_fitness,
                genome: t.best_genome.clone(),
            };
            let text = serde_json::to_string(&line).map_err(SerialiseError::of(format!(
                "the line of trial {} for trials.jsonl",
                line.id()
            )))?;
            out.push_str(&text);
            out.push('\n');
        }
    }
    Ok(out)
}

/// The lines of a `trials.jsonl` text; an error names the line and what is wrong.
pub fn parse_trials_jsonl(text: &str) -> Result<Vec<TrialLine>, ExperimentReportError> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|source| ExperimentReportError::TrialsLine {
                line: i + 1,
                source,
            })
        })
        .collect()
}

/// The fitness `line`'s genome gets now: decoded and simulated on its scenario's morphologies
/// with its trial's settings, as planned by `experiment` (the spec that made the line). The
/// trial must exist in the experiment and have the line's seed.
pub fn resimulate(
    experiment: &Experiment,
    line: &TrialLine,
    evaluator: &dyn Evaluator,
) -> Result<f64, ExperimentReportError> {
    let label = format!("{}/{}/trial {}", line.algorithm, line.scenario, line.trial);
    let id = line.id();
    let spec = &experiment.spec.path;
    let plan = experiment
        .trials
        .iter()
        .find(|t| t.id == id)
        .ok_or_else(|| ExperimentReportError::NoTrial {
            trial: label.clone(),
            spec: spec.clone(),
        })?;
    if plan.seed != line.seed {
        return Err(ExperimentReportError::Seed {
            trial: label,
            line_seed: line.seed,
            plan_seed: plan.seed,
            spec: spec.clone(),
        });
    }
    let morphologies = experiment.spec.scenarios[plan.scenario]
        .morphologies
        .iter()
        .map(|m| m.morphology.clone())
        .collect();
    let context = Arc::new(EvalContext::simulation(
        morphologies,
        plan.config.simulation.clone(),
        plan.config.designer.controller_spec(),
    ));
    let outcomes = evaluator
        .evaluate(&context, vec![line.genome.clone()], &|_| {})
        .map_err(|source| ExperimentReportError::Evaluate {
            trial: label.clone(),
            source,
        })?;
    match outcomes.first().map(|o| &o.evaluation) {
        Some(Evaluation::Fitness(f)) => Ok(*f),
        Some(Evaluation::Failed { reason }) => Err(ExperimentReportError::Failed {
            trial: label,
            reason: reason.clone(),
        }),
        None => Err(ExperimentReportError::NoResult { trial: label }),
    }
}
