//! The report's data files as text: `table2.csv`, `table3.csv`, `curves.csv`,
//! `robustness.csv` (formats of `notes/formats.md`; numbers in Rust's shortest round-trip
//! form, so a value read back is bit-identical) and the Markdown tables.

use std::fmt::Write;

use anyhow::Context;

use super::paper;
use crate::experiment::results::{Cell, Results};
use crate::experiment::spec::Spec;
use crate::figures::data::{CURVES_HEADER, ROBUSTNESS_HEADER};
use crate::figures::palette::{algorithm_label, scenario_label};
use crate::stats::describe;

/// The header of `table2.csv`.
pub const TABLE2_HEADER: &str = "scenario,algorithm,n,mean,std,median,min,max,ci_low,ci_high,paper";
/// The header of `table3.csv`.
pub const TABLE3_HEADER: &str = "algorithm,scenario,n,hidden_mean,hidden_ci_low,hidden_ci_high,\
connections_mean,connections_ci_low,connections_ci_high,paper_hidden,paper_connections";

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
pub fn summarize(values: &[f64]) -> anyhow::Result<Summary> {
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

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

/// The complete cells in Table 2 order: scenario-major, both in spec order.
pub fn by_scenario<'a>(spec: &Spec, results: &'a Results) -> Vec<&'a Cell> {
    let mut cells = Vec::new();
    for s in &spec.scenarios {
        for a in &spec.algorithms {
            if let Some(c) = results.cell(&a.kind.to_string(), &s.name) {
                cells.push(c);
            }
        }
    }
    cells
}

/// The best fitness of each trial of a cell.
pub fn best_fitness(cell: &Cell) -> Vec<f64> {
    cell.trials.iter().map(|t| t.best_fitness).collect()
}

/// `table2.csv`.
pub fn table2_csv(spec: &Spec, results: &Results) -> anyhow::Result<String> {
    let mut out = format!("{TABLE2_HEADER}\n");
    for cell in by_scenario(spec, results) {
        let s = summarize(&best_fitness(cell))
            .with_context(|| format!("table 2: {}/{}", cell.algorithm, cell.scenario))?;
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            cell.scenario,
            cell.algorithm,
            s.n,
            s.mean,
            opt(s.std),
            s.median,
            s.min,
            s.max,
            s.ci.0,
            s.ci.1,
            opt(paper::table2(&cell.scenario, &cell.algorithm))
        )?;
    }
    Ok(out)
}

/// `table2.md`: Table 2 beside the paper's values, with the difference.
pub fn table2_md(spec: &Spec, results: &Results) -> anyhow::Result<String> {
    let mut out = String::from(
        "| scenario | algorithm | n | mean | std | median | min | max | 95 % CI | paper | mean − paper |\n\
         | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |\n",
    );
    for cell in by_scenario(spec, results) {
        let s = summarize(&best_fitness(cell))?;
        let p = paper::table2(&cell.scenario, &cell.algorithm);
        let diff = p.map_or_else(
            || "–".into(),
            |p| format!("{:+.4} ({:+.1} %)", s.mean - p, 100.0 * (s.mean - p) / p),
        );
        writeln!(
            out,
            "| {} | {} | {} | {:.4} | {} | {:.4} | {:.4} | {:.4} | [{:.4}, {:.4}] | {} | {diff} |",
            scenario_label(&cell.scenario),
            algorithm_label(&cell.algorithm),
            s.n,
            s.mean,
            s.std.map_or_else(|| "–".into(), |v| format!("{v:.4}")),
            s.median,
            s.min,
            s.max,
            s.ci.0,
            s.ci.1,
            p.map_or_else(|| "–".into(), |p| format!("{p:.4}")),
        )?;
    }
    Ok(out)
}

/// The cells with a Table 3 entry (not the GA), in spec order (algorithm-major).
fn sized(results: &Results) -> impl Iterator<Item = (&Cell, Vec<f64>, Vec<f64>)> {
    results.cells.iter().filter_map(|cell| {
        let sizes: Option<Vec<_>> = cell.trials.iter().map(|t| t.size).collect();
        let sizes = sizes?;
        Some((
            cell,
            sizes.iter().map(|s| s.hidden as f64).collect(),
            sizes.iter().map(|s| s.connections as f64).collect(),
        ))
    })
}

/// `table3.csv`.
pub fn table3_csv(results: &Results) -> anyhow::Result<String> {
    let mut out = format!("{TABLE3_HEADER}\n");
    for (cell, hidden, connections) in sized(results) {
        let h = summarize(&hidden)?;
        let c = summarize(&connections)?;
        let p = paper::table3(&cell.algorithm);
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            cell.algorithm,
            cell.scenario,
            h.n,
            h.mean,
            h.ci.0,
            h.ci.1,
            c.mean,
            c.ci.0,
            c.ci.1,
            p.map(|p| p.0.to_string()).unwrap_or_default(),
            p.map(|p| p.1.to_string()).unwrap_or_default(),
        )?;
    }
    Ok(out)
}

/// `table3.md`.
pub fn table3_md(results: &Results) -> anyhow::Result<String> {
    let mut out = String::from(
        "| algorithm | scenario | n | hidden nodes (95 % CI) | connections (95 % CI) | paper hidden | paper connections |\n\
         | --- | --- | ---: | --- | --- | ---: | ---: |\n",
    );
    for (cell, hidden, connections) in sized(results) {
        let h = summarize(&hidden)?;
        let c = summarize(&connections)?;
        let p = paper::table3(&cell.algorithm);
        writeln!(
            out,
            "| {} | {} | {} | {:.2} [{:.2}, {:.2}] | {:.2} [{:.2}, {:.2}] | {} | {} |",
            algorithm_label(&cell.algorithm),
            scenario_label(&cell.scenario),
            h.n,
            h.mean,
            h.ci.0,
            h.ci.1,
            c.mean,
            c.ci.0,
            c.ci.1,
            p.map_or_else(|| "–".into(), |p| p.0.to_string()),
            p.map_or_else(|| "–".into(), |p| p.1.to_string()),
        )?;
    }
    Ok(out)
}

/// `curves.csv`: per cell and generation, the mean best-so-far over the trials and its CI.
pub fn curves_csv(results: &Results) -> anyhow::Result<String> {
    let mut out = format!("{CURVES_HEADER}\n");
    for cell in &results.cells {
        let generations = cell.trials.iter().map(|t| t.best_so_far.len()).min();
        for g in 0..generations.unwrap_or(0) {
            let values: Vec<f64> = cell.trials.iter().map(|t| t.best_so_far[g]).collect();
            let s = summarize(&values)?;
            writeln!(
                out,
                "{},{},{g},{},{},{},{}",
                cell.algorithm, cell.scenario, s.n, s.mean, s.ci.0, s.ci.1
            )?;
        }
    }
    Ok(out)
}

/// `robustness.csv`: one row per trial × robustness morphology.
pub fn robustness_csv(spec: &Spec, results: &Results) -> anyhow::Result<String> {
    let mut out = format!("{ROBUSTNESS_HEADER}\n");
    let labels: Vec<String> = spec.robustness.iter().map(|m| m.label()).collect();
    for cell in &results.cells {
        for t in &cell.trials {
            if t.robustness.is_empty() {
                continue;
            }
            let aptitude = t.robustness.iter().sum::<f64>() / t.robustness.len() as f64;
            for (label, dz) in labels.iter().zip(&t.robustness) {
                writeln!(
                    out,
                    "{},{},{},{},{label},{dz},{aptitude}",
                    cell.algorithm, cell.scenario, t.trial, t.seed
                )?;
            }
        }
    }
    Ok(out)
}

/// The robustness summary for `report.md`: per cell, the aptitudes' mean and CI.
pub fn robustness_md(results: &Results) -> anyhow::Result<String> {
    let mut out = String::from(
        "| algorithm | scenario | n | mean aptitude (95 % CI) | worst | best |\n\
         | --- | --- | ---: | --- | ---: | ---: |\n",
    );
    for cell in &results.cells {
        let aptitudes: Vec<f64> = cell
            .trials
            .iter()
            .filter(|t| !t.robustness.is_empty())
            .map(|t| t.robustness.iter().sum::<f64>() / t.robustness.len() as f64)
            .collect();
        if aptitudes.is_empty() {
            continue;
        }
        let s = summarize(&aptitudes)?;
        writeln!(
            out,
            "| {} | {} | {} | {:.4} [{:.4}, {:.4}] | {:.4} | {:.4} |",
            algorithm_label(&cell.algorithm),
            scenario_label(&cell.scenario),
            s.n,
            s.mean,
            s.ci.0,
            s.ci.1,
            s.min,
            s.max
        )?;
    }
    Ok(out)
}
