//! Why a spec is refused ([`SpecError`]) and why an experiment cannot be planned, run or read
//! back in its directory ([`ExperimentError`]). Each error names the directory, the spec file,
//! the key or the trial at fault; none names a command-line flag (the command adds those).

use std::path::PathBuf;

use bha_eval::EvalError;
use bha_evo::EvoError;
use bha_sim::SimError;
use thiserror::Error;

use super::cell::TrialId;
use crate::evaluator::EvaluatorError;
use crate::files::{FileError, SerialiseError};
use crate::input::InputError;
use crate::run::designer::AlgorithmKind;
use crate::run::RunError;

/// A spec file that does not parse or validate, or a cell selector that does not fit it.
#[derive(Debug, Error)]
pub enum SpecError {
    /// The spec file cannot be read.
    #[error(transparent)]
    Read(#[from] InputError),
    /// The spec is not TOML of the spec's shape (an unknown key, a wrong type, …).
    #[error("{}", path.display())]
    Toml {
        /// The spec file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: toml::de::Error,
    },
    /// A key's value is refused.
    #[error("{}: {key}: {problem}", path.display())]
    Key {
        /// The spec file.
        path: PathBuf,
        /// The key, e.g. `scenarios[1].name`.
        key: String,
        /// What is wrong with its value.
        problem: String,
    },
    /// `environment` does not fit the profile.
    #[error("{}: environment", path.display())]
    Environment {
        /// The spec file.
        path: PathBuf,
        /// Why.
        #[source]
        source: SimError,
    },
    /// A file a key names (a morphology, a NEAT config) cannot be loaded.
    #[error("{}: {key}", path.display())]
    Input {
        /// The spec file.
        path: PathBuf,
        /// The key, with the value as written for a list entry
        /// (`scenarios[0].morphologies[1] "m.json"`).
        key: String,
        /// Why (boxed: an input's error is large).
        #[source]
        source: Box<InputError>,
    },
    /// A morphology cannot be hashed.
    #[error(transparent)]
    Serialise(#[from] SerialiseError),
    /// A cell selector that is not `ALGORITHM/SCENARIO`.
    #[error("cell selector {selector:?}: expected ALGORITHM/SCENARIO, e.g. neat/bha2 or */bha2")]
    SelectorForm {
        /// The selector as given.
        selector: String,
    },
    /// A cell selector naming an algorithm the spec does not have.
    #[error("cell selector {selector:?}: the spec has no algorithm {algorithm:?}")]
    SelectorAlgorithm {
        /// The selector as given.
        selector: String,
        /// Its algorithm.
        algorithm: String,
    },
    /// A cell selector naming a scenario the spec does not have.
    #[error("cell selector {selector:?}: the spec has no scenario {scenario:?}")]
    SelectorScenario {
        /// The selector as given.
        selector: String,
        /// Its scenario.
        scenario: String,
    },
}

/// Why the size of a fittest controller cannot be counted.
#[derive(Debug, Error)]
pub enum SizeError {
    /// HyperNEAT's CPPN does not paint a substrate network.
    #[error(transparent)]
    Substrate(#[from] EvoError),
    /// The genome is not of the run's designer.
    #[error("a {genome} genome in a {run} run")]
    Kind {
        /// The genome's kind.
        genome: &'static str,
        /// The run's designer.
        run: AlgorithmKind,
    },
    /// The genome's phase field does not decode.
    #[error(transparent)]
    Decode(#[from] EvalError),
}

/// An error of another layer (a run's planning or its files), kept with its chain.
pub type Cause = Box<dyn std::error::Error + Send + Sync>;

/// An experiment that cannot be planned or started in its directory.
#[derive(Debug, Error)]
pub enum ExperimentError {
    /// A file cannot be read or written.
    #[error(transparent)]
    File(#[from] FileError),
    /// The directory's `experiment.toml` does not parse.
    #[error("{}", path.display())]
    Stored {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: toml::de::Error,
    },
    /// The resolved spec cannot be written as TOML.
    #[error("the resolved spec cannot be written as TOML")]
    Resolved(#[from] toml::ser::Error),
    /// The directory holds an experiment started with a spec that is not this one, nor a
    /// smaller form of it.
    #[error(
        "{}: the experiment there was started with a different spec: key `{key}` is {was} \
         there but {now} in {}{}; a study may grow (more trials, algorithms or scenarios \
         added) but not otherwise change",
        root.display(),
        spec.display(),
        if key.ends_with("sha256") { " (a file's contents changed)" } else { "" }
    )]
    Differs {
        /// The experiment directory.
        root: PathBuf,
        /// The spec file given.
        spec: PathBuf,
        /// The first key that differs.
        key: String,
        /// Its value in the directory.
        was: String,
        /// Its value in the given spec.
        now: String,
    },
    /// An experiment to continue is not there.
    #[error("{}: no experiment there (experiment.toml is missing)", root.display())]
    Missing {
        /// The directory.
        root: PathBuf,
    },
    /// The directory is neither empty nor an experiment.
    #[error("{}: is not empty and holds no experiment", root.display())]
    Occupied {
        /// The directory.
        root: PathBuf,
    },
    /// A trial's run cannot be planned.
    #[error("{}: algorithm {algorithm} on scenario {scenario}", spec.display())]
    Plan {
        /// The spec file.
        spec: PathBuf,
        /// The cell's algorithm.
        algorithm: AlgorithmKind,
        /// The cell's scenario.
        scenario: String,
        /// Why.
        #[source]
        source: Cause,
    },
    /// A trial's run cannot be opened, created, run or read.
    #[error("trial {id}")]
    Trial {
        /// The trial.
        id: TrialId,
        /// Why (boxed: a run's error is large).
        #[source]
        source: Box<RunError>,
    },
    /// A trial's thread panicked (a defect).
    #[error("a trial thread panicked")]
    Panicked,
    /// A complete trial without a fittest controller.
    #[error("trial {0}: every evaluation of the run failed; it has no fittest controller")]
    NoFittest(TrialId),
    /// A complete trial with a generation before its first successful evaluation.
    #[error("trial {id}: generation {generation} has no successful evaluation yet")]
    NoBestSoFar {
        /// The trial.
        id: TrialId,
        /// The generation.
        generation: u32,
    },
    /// The size of a trial's fittest controller cannot be counted.
    #[error("trial {id}: the size of the fittest controller")]
    Size {
        /// The trial.
        id: TrialId,
        /// Why.
        #[source]
        source: SizeError,
    },
    /// The evaluator failed to simulate a cell's fittest controllers on the robustness set.
    #[error("robustness of {first}")]
    Robustness {
        /// The cell's first trial.
        first: TrialId,
        /// Why.
        #[source]
        source: EvaluatorError,
    },
    /// The evaluator returned another number of outcomes than controllers.
    #[error("robustness: {results} results for {controllers} controllers")]
    RobustnessControllers {
        /// Outcomes returned.
        results: usize,
        /// Controllers given.
        controllers: usize,
    },
    /// An outcome has another number of morphology results than robustness morphologies.
    #[error("robustness: {results} morphology results for {morphologies} morphologies")]
    RobustnessMorphologies {
        /// Morphology results of the outcome.
        results: usize,
        /// Robustness morphologies.
        morphologies: usize,
    },
    /// A fittest controller failed on the robustness set.
    #[error("robustness of the fittest controller of trial {trial} ({first}): {reason}")]
    RobustnessFailed {
        /// The trial's number.
        trial: u32,
        /// The cell's first trial.
        first: TrialId,
        /// The evaluation's reason.
        reason: String,
    },
}
