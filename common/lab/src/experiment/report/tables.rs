//! The report's data files as text: `table2.csv`, `table3.csv`, `curves.csv`,
//! `robustness.csv` (formats of `notes/formats.md`; numbers in Rust's shortest round-trip
//! form, so a value read back is bit-identical) and the Markdown tables.

use std::fmt::Write;

use anyhow::Context;

use super::paper;
use crate::experiment::results::{Cell, ControllerSize, Results};
use crate::experiment::spec::Spec;
use crate::figures::data::{CURVES_HEADER, ROBUSTNESS_HEADER};
use crate::figures::palette::{algorithm_label, scenario_label};
use crate::stats::describe;

/// The header of `table2.csv`.
pub const TABLE2_HEADER: &str = "scenario,algorithm,n,mean,std,median,min,max,ci_low,ci_high,paper";
/// The header of `table3.csv`.
pub const TABLE3_HEADER: &str = "algorithm,scenario,n,hidden_mean,hidden_ci_low,hidden_ci_high,\
connections_mean,connections_ci_low,connections_ci_high,paper_hidden,paper_connections,\
uniform_fields";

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

/// A table rendered twice from the same rows: as CSV (numbers in shortest round-trip form) and
/// as Markdown (rounded, with labels for people).
struct Table {
    /// The CSV header line.
    csv_header: &'static str,
    /// The Markdown header row and alignment row.
    md_header: &'static str,
    /// Per row: the CSV fields and the Markdown cells.
    rows: Vec<(Vec<String>, Vec<String>)>,
}

impl Table {
    fn csv(&self) -> String {
        let mut out = format!("{}\n", self.csv_header);
        for (fields, _) in &self.rows {
            out.push_str(&fields.join(","));
            out.push('\n');
        }
        out
    }

    fn md(&self) -> String {
        let mut out = format!("{}\n", self.md_header);
        for (_, cells) in &self.rows {
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
        out
    }
}

/// `x` to 4 decimals, `–` for none.
fn md4(v: Option<f64>) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.4}"))
}

fn table2(spec: &Spec, results: &Results) -> anyhow::Result<Table> {
    let mut rows = Vec::new();
    for cell in by_scenario(spec, results) {
        let s = summarize(&best_fitness(cell))
            .with_context(|| format!("table 2: {}/{}", cell.algorithm, cell.scenario))?;
        let p = paper::table2(&cell.scenario, &cell.algorithm);
        let csv = vec![
            cell.scenario.clone(),
            cell.algorithm.clone(),
            s.n.to_string(),
            s.mean.to_string(),
            opt(s.std),
            s.median.to_string(),
            s.min.to_string(),
            s.max.to_string(),
            s.ci.0.to_string(),
            s.ci.1.to_string(),
            opt(p),
        ];
        let diff = p.map_or_else(
            || "–".into(),
            |p| format!("{:+.4} ({:+.1} %)", s.mean - p, 100.0 * (s.mean - p) / p),
        );
        let md = vec![
            scenario_label(&cell.scenario),
            algorithm_label(&cell.algorithm),
            s.n.to_string(),
            md4(Some(s.mean)),
            md4(s.std),
            md4(Some(s.median)),
            md4(Some(s.min)),
            md4(Some(s.max)),
            format!("[{:.4}, {:.4}]", s.ci.0, s.ci.1),
            md4(p),
            diff,
        ];
        rows.push((csv, md));
    }
    Ok(Table {
        csv_header: TABLE2_HEADER,
        md_header: "| scenario | algorithm | n | mean | std | median | min | max | 95 % CI | paper | mean − paper |\n\
                    | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |",
        rows,
    })
}

/// `table2.csv`.
pub fn table2_csv(spec: &Spec, results: &Results) -> anyhow::Result<String> {
    Ok(table2(spec, results)?.csv())
}

/// `table2.md`: Table 2 beside the paper's values, with the difference.
pub fn table2_md(spec: &Spec, results: &Results) -> anyhow::Result<String> {
    Ok(table2(spec, results)?.md())
}

/// The cells with a Table 3 entry (not the GA), in spec order (algorithm-major), with their
/// controllers' sizes.
fn sized(results: &Results) -> impl Iterator<Item = (&Cell, Vec<ControllerSize>)> {
    results.cells.iter().filter_map(|cell| {
        let sizes: Option<Vec<_>> = cell.trials.iter().map(|t| t.size).collect();
        Some((cell, sizes?))
    })
}

fn table3(results: &Results) -> anyhow::Result<Table> {
    let mut rows = Vec::new();
    for (cell, sizes) in sized(results) {
        let hidden: Vec<f64> = sizes.iter().map(|s| s.hidden as f64).collect();
        let connections: Vec<f64> = sizes.iter().map(|s| s.connections as f64).collect();
        let uniform = sizes.iter().filter(|s| s.distinct_phases == 1).count();
        let h = summarize(&hidden)?;
        let c = summarize(&connections)?;
        let p = paper::table3(&cell.algorithm);
        let csv = vec![
            cell.algorithm.clone(),
            cell.scenario.clone(),
            h.n.to_string(),
            h.mean.to_string(),
            h.ci.0.to_string(),
            h.ci.1.to_string(),
            c.mean.to_string(),
            c.ci.0.to_string(),
            c.ci.1.to_string(),
            p.map(|p| p.0.to_string()).unwrap_or_default(),
            p.map(|p| p.1.to_string()).unwrap_or_default(),
            uniform.to_string(),
        ];
        let with_ci = |s: &Summary| format!("{:.2} [{:.2}, {:.2}]", s.mean, s.ci.0, s.ci.1);
        let md = vec![
            algorithm_label(&cell.algorithm),
            scenario_label(&cell.scenario),
            h.n.to_string(),
            with_ci(&h),
            with_ci(&c),
            p.map_or_else(|| "–".into(), |p| p.0.to_string()),
            p.map_or_else(|| "–".into(), |p| p.1.to_string()),
            format!("{uniform} of {}", h.n),
        ];
        rows.push((csv, md));
    }
    Ok(Table {
        csv_header: TABLE3_HEADER,
        md_header: "| algorithm | scenario | n | hidden nodes (95 % CI) | connections (95 % CI) | paper hidden | paper connections | uniform phase fields |\n\
                    | --- | --- | ---: | --- | --- | ---: | ---: | ---: |",
        rows,
    })
}

/// `table3.csv`.
pub fn table3_csv(results: &Results) -> anyhow::Result<String> {
    Ok(table3(results)?.csv())
}

/// `table3.md`.
pub fn table3_md(results: &Results) -> anyhow::Result<String> {
    Ok(table3(results)?.md())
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
