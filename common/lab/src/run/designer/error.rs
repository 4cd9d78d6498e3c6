//! What can go wrong when a designer is planned, started or told. Messages name the setting
//! (`neat_share`, `generations`, `morphologies`), never a command-line flag: the command line
//! names its flags itself.

use bha_eval::EvalError;
use bha_evo::EvoError;

use super::AlgorithmKind;

/// A designer's error.
#[derive(Debug, thiserror::Error)]
pub enum DesignerError {
    /// A NEAT, GA or CMA-ES setting or state is refused.
    #[error(transparent)]
    Evo(#[from] EvoError),
    /// A designer setting is out of range.
    #[error("{setting} {value}: {problem}")]
    OutOfRange {
        /// The setting, e.g. `neat_share`.
        setting: &'static str,
        /// Its value.
        value: String,
        /// The range it must lie in.
        problem: &'static str,
    },
    /// A setting the designer does not have.
    #[error("{setting} is not a setting of the {designer} designer (only of {accepted})")]
    NotASetting {
        /// The setting, e.g. `sigma0`.
        setting: &'static str,
        /// The designer.
        designer: AlgorithmKind,
        /// The designers that have it, comma separated.
        accepted: String,
    },
    /// The run's generations do not fit the designer.
    #[error("generations {generations}: {problem}")]
    Generations {
        /// The run's generations.
        generations: u32,
        /// Why they do not fit.
        problem: &'static str,
    },
    /// The designer's genome is one phase field for every morphology, whose lattices differ.
    #[error(
        "morphologies: the {designer} designer evolves one phase field for every morphology, so \
         every morphology needs the same lattice; {name} has {cells} cells, the first has {first}"
    )]
    Lattice {
        /// The designer.
        designer: AlgorithmKind,
        /// The first morphology whose lattice differs.
        name: String,
        /// Its cells.
        cells: usize,
        /// The first morphology's cells.
        first: usize,
    },
    /// The run has no morphology to decode a controller on.
    #[error("morphologies: the {0} designer needs a morphology to decode its controllers on")]
    NoMorphology(AlgorithmKind),
    /// A genome the designer made does not decode.
    #[error("the {designer} designer's best genome does not decode: {source}")]
    Decode {
        /// The designer.
        designer: AlgorithmKind,
        /// Why.
        source: EvalError,
    },
    /// The substrate of HyperNEAT's settings has no identity.
    #[error("substrate: {0}")]
    Substrate(String),
}

impl DesignerError {
    /// The message without the setting's name in front, for a caller that names the setting
    /// as its user wrote it (a flag, a spec key).
    pub fn problem(&self) -> String {
        let text = self.to_string();
        match self {
            DesignerError::OutOfRange { setting, .. }
            | DesignerError::NotASetting { setting, .. } => text
                .strip_prefix(setting)
                .map_or(text.clone(), |t| t.trim_start().to_owned()),
            _ => text,
        }
    }

    /// Whether the error is about the run's morphologies (for the command line to name its
    /// `--morphology` flag).
    pub fn is_about_morphologies(&self) -> bool {
        matches!(
            self,
            DesignerError::Lattice { .. } | DesignerError::NoMorphology(_)
        )
    }
}
