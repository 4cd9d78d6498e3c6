//! `bha-lab`: what a researcher does with the evolution — runs, experiments, statistics, figures
//! and reports. Reads and writes files; no networking and no async: evaluations come through an
//! [`Evaluator`] that the server's coordinator implements.
//!
//! * [`run`] — one run: session, designer, checkpoint, run directory, history, summary,
//!   best-controller files.
//! * [`experiment`] — a study: spec, trial matrix, resume, robustness, Tables 2–3, report.
//! * [`evaluator`] — the [`Evaluator`] trait a run is driven through.
//! * [`morphology_search`] — a CPPN-NEAT search for BHA morphologies (the set of nine).
//! * [`input`] — loading what the user points at (morphology specs, phase files, NEAT configs).
//! * [`files`] — atomic writes.
//! * [`stats`] — the paper's statistics, exact to scipy (no I/O).
//! * [`figures`] — the paper's Figures 3 and 4, run curves and pictures of the actuator.

pub mod evaluator;
pub mod experiment;
pub mod figures;
pub mod files;
pub mod input;
pub mod morphology_search;
pub mod provenance;
pub mod run;
pub mod stats;

pub use evaluator::{BatchProgress, Evaluator, EvaluatorError, InlineEvaluator};
