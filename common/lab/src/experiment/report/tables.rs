//! The report's data files as text: `table2.csv`, `table3.csv`, `curves.csv`,
//! `robustness.csv` (formats of `notes/formats.md`; numbers in Rust's shortest round-trip
//! form, so a value read back is bit-identical) and the Markdown tables.

use super::content::{Content, Summary};
use crate::figures::data::{CURVES_HEADER, ROBUSTNESS_HEADER};
use crate::figures::palette::{algorithm_label, scenario_label};

/// The header of `table2.csv`.
pub const TABLE2_HEADER: &str = "scenario,algorithm,n,mean,std,median,min,max,ci_low,ci_high,paper";
/// The header of `table3.csv`.
pub const TABLE3_HEADER: &str = "algorithm,scenario,n,hidden_mean,hidden_ci_low,hidden_ci_high,\
connections_mean,connections_ci_low,connections_ci_high,paper_hidden,paper_connections,\
uniform_fields";

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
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

fn table2(content: &Content) -> Table {
    let mut rows = Vec::new();
    for row in &content.table2 {
        let (s, p) = (&row.fitness, row.paper);
        let csv = vec![
            row.cell.scenario.to_string(),
            row.cell.algorithm.to_string(),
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
            scenario_label(row.cell.scenario.as_str()),
            algorithm_label(row.cell.algorithm).to_string(),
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
    Table {
        csv_header: TABLE2_HEADER,
        md_header: "| scenario | algorithm | n | mean | std | median | min | max | 95 % CI | paper | mean − paper |\n\
                    | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |",
        rows,
    }
}

/// `table2.csv`.
pub fn table2_csv(content: &Content) -> String {
    table2(content).csv()
}

/// `table2.md`: Table 2 beside the paper's values, with the difference.
pub fn table2_md(content: &Content) -> String {
    table2(content).md()
}

fn table3(content: &Content) -> Table {
    let mut rows = Vec::new();
    for row in &content.table3 {
        let (h, c, p, uniform) = (&row.hidden, &row.connections, row.paper, row.uniform_fields);
        let csv = vec![
            row.cell.algorithm.to_string(),
            row.cell.scenario.to_string(),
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
            algorithm_label(row.cell.algorithm).to_string(),
            scenario_label(row.cell.scenario.as_str()),
            h.n.to_string(),
            with_ci(h),
            with_ci(c),
            p.map_or_else(|| "–".into(), |p| p.0.to_string()),
            p.map_or_else(|| "–".into(), |p| p.1.to_string()),
            format!("{uniform} of {}", h.n),
        ];
        rows.push((csv, md));
    }
    Table {
        csv_header: TABLE3_HEADER,
        md_header: "| algorithm | scenario | n | hidden nodes (95 % CI) | connections (95 % CI) | paper hidden | paper connections | uniform phase fields |\n\
                    | --- | --- | ---: | --- | --- | ---: | ---: | ---: |",
        rows,
    }
}

/// `table3.csv`.
pub fn table3_csv(content: &Content) -> String {
    table3(content).csv()
}

/// `table3.md`.
pub fn table3_md(content: &Content) -> String {
    table3(content).md()
}

/// `curves.csv`: per cell and generation, the mean best-so-far over the trials and its CI.
pub fn curves_csv(content: &Content) -> String {
    let mut out = format!("{CURVES_HEADER}\n");
    for p in &content.curves {
        out.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            p.cell.algorithm, p.cell.scenario, p.generation, p.n, p.mean, p.ci_low, p.ci_high
        ));
    }
    out
}

/// `robustness.csv`: one row per trial × robustness morphology.
pub fn robustness_csv(content: &Content) -> String {
    let mut out = format!("{ROBUSTNESS_HEADER}\n");
    for t in &content.robustness {
        for (label, dz) in content.robustness_labels.iter().zip(&t.tip_dz) {
            out.push_str(&format!(
                "{},{},{},{},{label},{dz},{}\n",
                t.trial.cell.algorithm, t.trial.cell.scenario, t.trial.trial, t.seed, t.aptitude
            ));
        }
    }
    out
}

/// The robustness summary for `report.md`: per cell, the aptitudes' mean and CI.
pub fn robustness_md(content: &Content) -> String {
    let mut out = String::from(
        "| algorithm | scenario | n | mean aptitude (95 % CI) | worst | best |\n\
         | --- | --- | ---: | --- | ---: | ---: |\n",
    );
    for row in &content.aptitudes {
        let s = &row.aptitude;
        out.push_str(&format!(
            "| {} | {} | {} | {:.4} [{:.4}, {:.4}] | {:.4} | {:.4} |\n",
            algorithm_label(row.cell.algorithm),
            scenario_label(row.cell.scenario.as_str()),
            s.n,
            s.mean,
            s.ci.0,
            s.ci.1,
            s.min,
            s.max
        ));
    }
    out
}
