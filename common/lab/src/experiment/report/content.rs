//! The report's content, gathered once from the results: every row of Tables 2 and 3, every
//! point of the curves, every robustness value and aptitude summary, the statistics of every
//! scenario and the totals. The report's files, `report.md` and the command's summary are
//! renderings of one [`Content`]; none of them walks the results again.

use super::{paper, ExperimentReportError};
use crate::experiment::cell::{CellId, ScenarioName, TrialId};
use crate::experiment::matrix::Experiment;
use crate::experiment::results::{Cell, Results};
use crate::figures::palette::algorithm_label;
use crate::figures::CurvePoint;
use crate::stats::report::{Dataset, Group, Report};
use crate::stats::{describe, StatsError};

/// A sample's summary; one value has no standard deviation and a CI of zero width.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1); `None` for one value.
    pub std: Option<f64>,
    /// Median.
    pub median: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// 95 % CI of the mean (Student t), `(mean, mean)` for one value.
    pub ci: (f64, f64),
}

/// Summarises a non-empty finite sample with [`describe`].
pub fn summarize(values: &[f64]) -> Result<Summary, StatsError> {
    if let [v] = values {
        return Ok(Summary {
            n: 1,
            mean: *v,
            std: None,
            median: *v,
            min: *v,
            max: *v,
            ci: (*v, *v),
        });
    }
    let d = describe(values)?;
    Ok(Summary {
        n: d.n,
        mean: d.mean,
        std: Some(d.std),
        median: d.median,
        min: d.min,
        max: d.max,
        ci: d.ci95,
    })
}

/// One row of Table 2: a cell's best fitness over its trials, beside the paper's value.
#[derive(Clone, Debug)]
pub struct Table2Row {
    /// The cell.
    pub cell: CellId,
    /// The trials' best fitness, in voxel lengths.
    pub fitness: Summary,
    /// The paper's Table 2 value, where it has one.
    pub paper: Option<f64>,
}

/// One row of Table 3: the size of a cell's fittest controllers (NEAT and HyperNEAT cells).
#[derive(Clone, Debug)]
pub struct Table3Row {
    /// The cell.
    pub cell: CellId,
    /// Hidden nodes.
    pub hidden: Summary,
    /// Connections.
    pub connections: Summary,
    /// The paper's (hidden, connections), where it has them.
    pub paper: Option<(u32, u32)>,
    /// Fittest controllers that paint one phase offset on every acting voxel.
    pub uniform_fields: usize,
}

/// One trial's fittest controller on the robustness set.
#[derive(Clone, Debug)]
pub struct TrialRobustness {
    /// The trial.
    pub trial: TrialId,
    /// Its seed.
    pub seed: u64,
    /// Tip displacement on each robustness morphology, in voxel lengths, in spec order.
    pub tip_dz: Vec<f64>,
    /// Their mean.
    pub aptitude: f64,
}

/// A cell's aptitudes over its trials.
#[derive(Clone, Debug)]
pub struct AptitudeRow {
    /// The cell.
    pub cell: CellId,
    /// The trials' aptitudes.
    pub aptitude: Summary,
}

/// The statistics of one scenario: the report of `bha-server stats --paired` on the trials'
/// best fitness, one group per algorithm (display names, spec order).
pub struct ScenarioStats {
    /// The scenario.
    pub scenario: ScenarioName,
    /// The analysis.
    pub report: Report,
}

/// Everything the report shows.
pub struct Content {
    /// Table 2, scenario-major, both in spec order.
    pub table2: Vec<Table2Row>,
    /// Table 3, algorithm-major (spec order).
    pub table3: Vec<Table3Row>,
    /// The curves, per cell (algorithm-major) and generation: the mean best-so-far fitness
    /// over the trials and its 95 % CI.
    pub curves: Vec<CurvePoint>,
    /// Labels of the robustness morphologies, in spec order.
    pub robustness_labels: Vec<String>,
    /// Every trial with robustness data, per cell (algorithm-major) and trial.
    pub robustness: Vec<TrialRobustness>,
    /// The aptitudes per cell with robustness data, algorithm-major.
    pub aptitudes: Vec<AptitudeRow>,
    /// The statistics per scenario with a complete cell, spec order.
    pub stats: Vec<ScenarioStats>,
    /// Complete trials.
    pub trials: usize,
    /// Their evaluations.
    pub evaluations: u64,
    /// Their wall time, summed over trials, in s.
    pub trial_seconds: f64,
    /// The cells not complete.
    pub incomplete: Vec<CellId>,
}

impl Content {
    /// Gathers the report's content from the complete cells of `experiment`.
    pub fn gather(
        experiment: &Experiment,
        results: &Results,
    ) -> Result<Content, ExperimentReportError> {
        let spec = &experiment.spec;
        let trials: Vec<_> = results.cells.iter().flat_map(|c| &c.trials).collect();
        let mut table2 = Vec::new();
        for s in &spec.scenarios {
            for a in &spec.algorithms {
                if let Some(cell) = results.cell(a.kind, &s.name) {
                    table2.push(Table2Row {
                        cell: cell.id.clone(),
                        fitness: summary(&best_fitness(cell), || format!("table 2: {}", cell.id))?,
                        paper: paper::table2(&cell.id),
                    });
                }
            }
        }
        let mut content = Content {
            table2,
            table3: Vec::new(),
            curves: Vec::new(),
            robustness_labels: spec.robustness.iter().map(|m| m.label()).collect(),
            robustness: Vec::new(),
            aptitudes: Vec::new(),
            stats: scenario_stats(experiment, results)?,
            trials: trials.len(),
            evaluations: trials.iter().map(|t| t.evaluations).sum(),
            trial_seconds: trials.iter().map(|t| t.seconds).sum(),
            incomplete: results.incomplete.clone(),
        };
        for cell in &results.cells {
            content.add_cell(cell)?;
        }
        Ok(content)
    }

    /// The Table 3 row, the curve, the robustness and the aptitudes of one cell.
    fn add_cell(&mut self, cell: &Cell) -> Result<(), ExperimentReportError> {
        let sizes: Option<Vec<_>> = cell.trials.iter().map(|t| t.size).collect();
        if let Some(sizes) = sizes {
            let hidden: Vec<f64> = sizes.iter().map(|s| s.hidden as f64).collect();
            let connections: Vec<f64> = sizes.iter().map(|s| s.connections as f64).collect();
            self.table3.push(Table3Row {
                cell: cell.id.clone(),
                hidden: summary(&hidden, || format!("table 3: {}: hidden", cell.id))?,
                connections: summary(&connections, || {
                    format!("table 3: {}: connections", cell.id)
                })?,
                paper: paper::table3(cell.id.algorithm),
                uniform_fields: sizes.iter().filter(|s| s.distinct_phases == 1).count(),
            });
        }
        let generations = cell.trials.iter().map(|t| t.best_so_far.len()).min();
        for generation in 0..generations.unwrap_or(0) {
            let values: Vec<f64> = cell
                .trials
                .iter()
                .map(|t| t.best_so_far[generation])
                .collect();
            let best_so_far = summary(&values, || {
                format!("curves: {} generation {generation}", cell.id)
            })?;
            self.curves.push(CurvePoint {
                cell: cell.id.clone(),
                generation: generation as u32,
                n: best_so_far.n as u32,
                mean: best_so_far.mean,
                ci_low: best_so_far.ci.0,
                ci_high: best_so_far.ci.1,
            });
        }
        let mut aptitudes = Vec::new();
        for t in cell.trials.iter().filter(|t| !t.robustness.is_empty()) {
            let aptitude = t.robustness.iter().sum::<f64>() / t.robustness.len() as f64;
            aptitudes.push(aptitude);
            self.robustness.push(TrialRobustness {
                trial: cell.id.trial(t.trial),
                seed: t.seed,
                tip_dz: t.robustness.clone(),
                aptitude,
            });
        }
        if !aptitudes.is_empty() {
            self.aptitudes.push(AptitudeRow {
                cell: cell.id.clone(),
                aptitude: summary(&aptitudes, || format!("aptitudes: {}", cell.id))?,
            });
        }
        Ok(())
    }
}

/// [`summarize`], the error naming the sample with `what`.
fn summary(
    values: &[f64],
    what: impl FnOnce() -> String,
) -> Result<Summary, ExperimentReportError> {
    summarize(values).map_err(|source| ExperimentReportError::Summary {
        what: what(),
        source,
    })
}

/// The best fitness of each trial of a cell.
fn best_fitness(cell: &Cell) -> Vec<f64> {
    cell.trials.iter().map(|t| t.best_fitness).collect()
}

/// The per-scenario statistics of the complete cells.
fn scenario_stats(
    experiment: &Experiment,
    results: &Results,
) -> Result<Vec<ScenarioStats>, ExperimentReportError> {
    let mut out = Vec::new();
    for s in &experiment.spec.scenarios {
        let groups: Vec<Group> = experiment
            .spec
            .algorithms
            .iter()
            .filter_map(|a| results.cell(a.kind, &s.name))
            .map(|cell| Group {
                name: algorithm_label(cell.id.algorithm).to_string(),
                values: best_fitness(cell),
            })
            .collect();
        if groups.is_empty() {
            continue;
        }
        let data =
            Dataset::new(groups, true).map_err(|source| ExperimentReportError::Statistics {
                scenario: s.name.clone(),
                source,
            })?;
        out.push(ScenarioStats {
            scenario: s.name.as_str().into(),
            report: Report::compute(&data),
        });
    }
    Ok(out)
}
