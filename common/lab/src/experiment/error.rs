//! Why an experiment cannot be planned in its directory. Each error names the directory, the
//! spec file or the key at fault; none names a command-line flag (the command adds those).

use std::path::PathBuf;

use thiserror::Error;

use crate::files::FileError;
use crate::run::designer::AlgorithmKind;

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
}
