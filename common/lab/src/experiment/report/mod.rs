//! `DIR/report/`: Tables 2 and 3 (CSV and Markdown, beside the paper's values), the
//! robustness and curve data, the statistics, every trial's seed, best fitness and fittest
//! genome (`trials.jsonl`), Figures 3 and 4, and `report.md` with all of it.
//!
//! Everything but `report.md` (which also states wall times) is a pure function of the trials'
//! results, so an interrupted and resumed experiment writes the same bytes as one that ran
//! through. Figure 4 is drawn for every scenario with robustness data: `figure4` for the
//! spec's last (in the paper's study, the set of 9, as in the paper), `figure4-<scenario>` for
//! the others.

pub mod content;
mod error;
mod markdown;
pub mod paper;
pub mod tables;
pub mod trials;

use std::path::Path;

use super::matrix::Experiment;
use super::results::Results;
use crate::figures::{self, parse_curves, parse_robustness, Figure, FigureError, Style};
use crate::files::{write_atomic, FileError, SerialiseError};
use content::{Content, ScenarioStats};

pub use error::ExperimentReportError;
pub use markdown::RunFacts;

/// `stats.json`: per scenario (spec order), the stats object (groups in spec order) plus
/// `"ranking"` (the statement, or null when it cannot be computed). Written as text so that
/// every map keeps its order.
pub fn stats_json(stats: &[ScenarioStats]) -> Result<String, ExperimentReportError> {
    let mut out = String::from("{");
    for (i, s) in stats.iter().enumerate() {
        let body = s.report.to_json();
        let open = body
            .trim_end()
            .strip_suffix('}')
            .ok_or_else(|| ExperimentReportError::StatsShape {
                scenario: s.scenario.to_string(),
            })?
            .trim_end();
        let ranking = s.report.ranking().map(|r| r.statement);
        let sep = if open.ends_with('{') { "" } else { "," };
        let of = |what: &str| SerialiseError::of(format!("the {what} of scenario {}", s.scenario));
        out.push_str(&format!(
            "{}\n{}: {open}{sep}\n\"ranking\": {}\n}}",
            if i == 0 { "" } else { "," },
            serde_json::to_string(&s.scenario).map_err(of("name"))?,
            serde_json::to_string(&ranking).map_err(of("ranking"))?
        ));
    }
    out.push_str("\n}\n");
    Ok(out)
}

/// Writes every file of `DIR/report/` from `results`, gathered once ([`Content`]), and
/// returns that content.
pub fn write_report(
    experiment: &Experiment,
    results: &Results,
    facts: &RunFacts,
) -> Result<Content, ExperimentReportError> {
    let dir = experiment.report_dir();
    std::fs::create_dir_all(&dir).map_err(FileError::at(&dir, "cannot create"))?;
    let content = Content::gather(experiment, results)?;
    let write = |name: &str, text: &str| write_atomic(&dir.join(name), text.as_bytes());
    write("table2.csv", &tables::table2_csv(&content))?;
    write("table2.md", &tables::table2_md(&content))?;
    write("table3.csv", &tables::table3_csv(&content))?;
    write("table3.md", &tables::table3_md(&content))?;
    let curves = tables::curves_csv(&content);
    write("curves.csv", &curves)?;
    let robustness = tables::robustness_csv(&content);
    write("robustness.csv", &robustness)?;
    write("stats.json", &stats_json(&content.stats)?)?;
    write("trials.jsonl", &trials::trials_jsonl(results)?)?;
    let spec = &experiment.spec;
    let order: Vec<&str> = spec.scenarios.iter().map(|s| s.name.as_str()).collect();
    let figures = write_figures(&dir, &curves, &robustness, &order)?;
    let md = markdown::report_md(experiment, &content, &figures, facts)?;
    write("report.md", &md)?;
    Ok(content)
}

/// The figures written.
#[derive(Clone, Debug, Default)]
pub struct Written {
    /// `figure3` was drawn.
    pub figure3: bool,
    /// Figure 4 of each scenario with robustness data, in spec order: (scenario, file stem).
    /// The last one is `figure4` (the paper's Figure 4 shows the last scenario, the set of 9);
    /// the others are `figure4-<scenario>`.
    pub figure4: Vec<(String, String)>,
}

/// The file stem of Figure 4 of `scenario`, `last` when it is the spec's last scenario with
/// robustness data.
fn figure4_stem(scenario: &str, last: bool) -> String {
    if last {
        "figure4".into()
    } else {
        format!("figure4-{scenario}")
    }
}

/// Figures 3 and 4 from the CSV text just written (parsed back with the figures' own parsers,
/// so the files and the figures cannot disagree).
fn write_figures(
    dir: &Path,
    curves: &str,
    robustness: &str,
    scenarios: &[&str],
) -> Result<Written, ExperimentReportError> {
    let style = Style::default();
    let mut written = Written::default();
    let parse = |file| move |source| ExperimentReportError::Parse { file, source };
    let curve_rows = parse_curves(curves).map_err(parse("report/curves.csv"))?;
    if !curve_rows.is_empty() {
        draw(dir, "figure3", || figures::figure3(&curve_rows, &style))?;
        written.figure3 = true;
    }
    let rows = parse_robustness(robustness).map_err(parse("report/robustness.csv"))?;
    let with_data: Vec<&str> = scenarios
        .iter()
        .copied()
        .filter(|s| rows.iter().any(|r| r.trial.cell.scenario == **s))
        .collect();
    for (i, scenario) in with_data.iter().enumerate() {
        let of_scenario: Vec<_> = rows
            .iter()
            .filter(|r| r.trial.cell.scenario == **scenario)
            .cloned()
            .collect();
        let stem = figure4_stem(scenario, i + 1 == with_data.len());
        draw(dir, &stem, || figures::figure4(&of_scenario, &style))?;
        written.figure4.push((scenario.to_string(), stem));
    }
    Ok(written)
}

/// Draws a figure and writes it as `dir/<stem>.png` and `dir/<stem>.svg`.
fn draw(
    dir: &Path,
    stem: &str,
    figure: impl FnOnce() -> Result<Figure, FigureError>,
) -> Result<(), ExperimentReportError> {
    figure()
        .and_then(|figure| {
            figure.write(&dir.join(format!("{stem}.png")))?;
            figure.write(&dir.join(format!("{stem}.svg")))
        })
        .map_err(|source| ExperimentReportError::Figure {
            stem: stem.to_owned(),
            source,
        })
}
