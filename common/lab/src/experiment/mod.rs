//! Experiments: the paper's study from one spec — a matrix of algorithms × scenarios × trials,
//! each trial an ordinary run directory, several in flight through one evaluator, resumable at
//! any moment, ending in a report with Tables 2 and 3 beside the paper's values.
//!
//! * [`cell`] — the identities of a cell (algorithm × scenario) and of a trial.
//! * [`spec`] — the spec file (TOML), validated, with every input loaded.
//! * [`seed`] — the documented hash from (base seed, algorithm, scenario, trial) to a seed.
//! * [`resolved`] — `DIR/experiment.toml`, what a continued experiment must match.
//! * [`matrix`] — the trials, their directories and planned configs.
//! * [`runner`] — running the trials concurrently; [`progress`] — the matrix's progress.
//! * [`results`] — the complete trials read back, their size and robustness.
//! * [`report`] — `DIR/report/`; [`ledger`] — the invocations and their wall times.
//!
//! A caller (the `bha-server experiment` command, or a test with an
//! [`crate::InlineEvaluator`]) validates with [`Spec::load`] and [`Experiment::prepare`]
//! (nothing is written before), then calls [`runner::run_trials`], [`results::collect`] and
//! [`report::write_report`].

pub mod cell;
pub mod error;
pub mod ledger;
pub mod matrix;
pub mod progress;
pub mod report;
pub mod resolved;
pub mod results;
pub mod runner;
pub mod seed;
pub mod spec;

pub use cell::{CellId, ScenarioName, TrialId};
pub use error::{ExperimentError, SizeError, SpecError};
pub use matrix::{Experiment, TrialPlan};
pub use spec::{QuickSizes, Selector, Spec};
