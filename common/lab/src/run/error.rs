//! [`RunError`]: what can go wrong with a run directory, its files and its session.

use std::path::PathBuf;

use bha_eval::EvalError;
use bha_sim::formats::vxa::VxaError;
use thiserror::Error;

use super::designer::DesignerError;
use super::session::ExtendError;
use super::RunSetting;
use crate::evaluator::EvaluatorError;
use crate::figures::FigureError;
use crate::files::{FileError, SerialiseError};
use crate::provenance::EngineChangeError;

/// What can go wrong with a run: its directory, its files, its session. Messages name the
/// file or the field at fault.
#[derive(Debug, Error)]
pub enum RunError {
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A run to continue is not in the directory.
    #[error("{}: not a run directory ({problem})", dir.display())]
    NotARun {
        /// The directory.
        dir: PathBuf,
        /// What is missing.
        problem: String,
    },
    /// A new run was pointed at a directory that is already in use.
    #[error("{}: {problem}", dir.display())]
    DirInUse {
        /// The directory.
        dir: PathBuf,
        /// Why it cannot be used.
        problem: DirInUse,
    },
    /// A file of the run directory is malformed.
    #[error("{}: {problem}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// A setting given to continue a run contradicts the stored run config.
    #[error(
        "{}: {setting} {given} does not match the run's {setting} {stored} (config.toml)",
        dir.display()
    )]
    Mismatch {
        /// The run directory.
        dir: PathBuf,
        /// The setting.
        setting: RunSetting,
        /// The value stored in the run config.
        stored: String,
        /// The value given.
        given: String,
    },
    /// A file cannot be written.
    #[error(transparent)]
    File(#[from] FileError),
    /// A file's contents cannot be serialised.
    #[error(transparent)]
    Serialise(#[from] SerialiseError),
    /// The run was started by another engine version.
    #[error(transparent)]
    EngineChange(#[from] EngineChangeError),
    /// The designer cannot be started or told a generation.
    #[error(transparent)]
    Designer(#[from] DesignerError),
    /// The run cannot be extended to the generations asked for.
    #[error(transparent)]
    Extend(#[from] ExtendError),
    /// The evaluator failed (other than by an interruption, which ends the session).
    #[error("cannot evaluate a generation")]
    Evaluate(#[source] EvaluatorError),
    /// The evaluator returned another number of outcomes than genomes.
    #[error("the evaluator returned {outcomes} results for {genomes} genomes")]
    Outcomes {
        /// Outcomes returned.
        outcomes: usize,
        /// Genomes given.
        genomes: usize,
    },
    /// The best genome does not decode on one of the run's morphologies.
    #[error("the best genome does not decode on {morphology}")]
    Decode {
        /// The morphology's name.
        morphology: String,
        /// Why.
        #[source]
        source: EvalError,
    },
    /// The best controller cannot be exported as .vxa.
    #[error("cannot export the best controller on {morphology} as .vxa")]
    Vxa {
        /// The morphology's name.
        morphology: String,
        /// Why.
        #[source]
        source: VxaError,
    },
    /// A picture of the run cannot be drawn or written.
    #[error("cannot draw {}", path.display())]
    Draw {
        /// The picture.
        path: PathBuf,
        /// Why.
        #[source]
        source: FigureError,
    },
}

/// Why a directory cannot take a new run ([`RunError::DirInUse`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DirInUse {
    /// The path is a file or something else.
    #[error("exists and is not a directory")]
    NotADirectory,
    /// It holds a run's `config.toml`: the run can be resumed there.
    #[error("already holds a run; resume it, or choose another directory")]
    HoldsARun,
    /// It holds other files.
    #[error("is not empty; choose an empty or new directory")]
    NotEmpty,
}
