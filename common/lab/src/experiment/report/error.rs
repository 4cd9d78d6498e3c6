//! [`ExperimentReportError`]: why `DIR/report/` cannot be gathered or written, or a line of
//! `trials.jsonl` not read or re-simulated. Each names the file, the table, the scenario or the
//! trial at fault.

use std::path::PathBuf;

use thiserror::Error;

use crate::evaluator::EvaluatorError;
use crate::figures::{FigureError, ParseError};
use crate::files::{FileError, SerialiseError};
use crate::stats::report::ReportError;
use crate::stats::StatsError;

/// Why an experiment's report cannot be made, or a published trial not checked.
#[derive(Debug, Error)]
pub enum ExperimentReportError {
    /// A file of the report cannot be written.
    #[error(transparent)]
    File(#[from] FileError),
    /// A file's contents cannot be serialised.
    #[error(transparent)]
    Serialise(#[from] SerialiseError),
    /// A sample of a table, a curve or the aptitudes cannot be summarised.
    #[error("{what}")]
    Summary {
        /// Where the sample is (`table 2: neat/bha2`).
        what: String,
        /// Why.
        #[source]
        source: StatsError,
    },
    /// A scenario's groups cannot be analysed.
    #[error("statistics of scenario {scenario}")]
    Statistics {
        /// The scenario.
        scenario: String,
        /// Why.
        #[source]
        source: ReportError,
    },
    /// A scenario's stats report is not a JSON object (a defect of the stats report).
    #[error("stats.json: the stats report of scenario {scenario} is not a JSON object")]
    StatsShape {
        /// The scenario.
        scenario: String,
    },
    /// A CSV file just written does not parse back for its figure.
    #[error("{file}")]
    Parse {
        /// The file, e.g. `report/curves.csv`.
        file: &'static str,
        /// Why.
        #[source]
        source: ParseError,
    },
    /// A figure cannot be drawn or written.
    #[error("{stem}")]
    Figure {
        /// The figure's file stem, e.g. `figure4-bha2`.
        stem: String,
        /// Why.
        #[source]
        source: FigureError,
    },
    /// `report.md` cannot be rendered.
    #[error("report.md cannot be rendered")]
    Markdown(#[from] std::fmt::Error),
    /// A line of `trials.jsonl` does not parse.
    #[error("line {line}")]
    TrialsLine {
        /// The line's number, from 1.
        line: usize,
        /// Why.
        #[source]
        source: serde_json::Error,
    },
    /// A line's trial is not in the experiment.
    #[error("{trial}: no such trial in {}", spec.display())]
    NoTrial {
        /// The trial, `algorithm/scenario/trial N`.
        trial: String,
        /// The spec file.
        spec: PathBuf,
    },
    /// A line's seed is not its trial's.
    #[error("{trial}: seed {line_seed} there, {plan_seed} in {}", spec.display())]
    Seed {
        /// The trial, `algorithm/scenario/trial N`.
        trial: String,
        /// The line's seed.
        line_seed: u64,
        /// The trial's seed in the spec.
        plan_seed: u64,
        /// The spec file.
        spec: PathBuf,
    },
    /// The evaluator failed.
    #[error("{trial}")]
    Evaluate {
        /// The trial, `algorithm/scenario/trial N`.
        trial: String,
        /// Why.
        #[source]
        source: EvaluatorError,
    },
    /// The genome's evaluation failed.
    #[error("{trial}: the evaluation failed: {reason}")]
    Failed {
        /// The trial, `algorithm/scenario/trial N`.
        trial: String,
        /// The evaluation's reason.
        reason: String,
    },
    /// The evaluator returned no outcome.
    #[error("{trial}: no result")]
    NoResult {
        /// The trial, `algorithm/scenario/trial N`.
        trial: String,
    },
}
