//! The identities of the study's matrix: a scenario's name, a cell (algorithm × scenario) and
//! a trial of a cell. The report, the figures and the dashboard name cells and trials with
//! these types; their serialized and displayed forms are the names the files have always
//! carried (`neat`, `bha1`, `neat/bha1`, `neat/bha1/trial-03`).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::matrix::trial_dir_name;
use crate::run::designer::AlgorithmKind;

/// A scenario's name (`bha1`, `set9`, or the morphology names of a single run): a directory
/// name under `trials/<algorithm>/`, written as the bare string.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ScenarioName(String);

impl ScenarioName {
    /// The name.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl From<String> for ScenarioName {
    fn from(name: String) -> ScenarioName {
        ScenarioName(name)
    }
}

impl From<&str> for ScenarioName {
    fn from(name: &str) -> ScenarioName {
        ScenarioName(name.to_string())
    }
}

impl AsRef<str> for ScenarioName {
    fn as_ref(&self) -> &str {
        &self.0
    }
}

impl PartialEq<str> for ScenarioName {
    fn eq(&self, other: &str) -> bool {
        self.0 == other
    }
}

impl fmt::Display for ScenarioName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// One cell of the matrix: an algorithm on a scenario. Serialized as the two fields
/// `algorithm` and `scenario`, displayed as `algorithm/scenario`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CellId {
    /// The designer.
    pub algorithm: AlgorithmKind,
    /// The scenario.
    pub scenario: ScenarioName,
}

impl CellId {
    /// The cell of `algorithm` on `scenario`.
    pub fn new(algorithm: AlgorithmKind, scenario: impl Into<ScenarioName>) -> CellId {
        CellId {
            algorithm,
            scenario: scenario.into(),
        }
    }

    /// Its trial number `trial`.
    pub fn trial(&self, trial: u32) -> TrialId {
        TrialId {
            cell: self.clone(),
            trial,
        }
    }
}

impl fmt::Display for CellId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.algorithm, self.scenario)
    }
}

/// One trial of a cell, numbered from 0; displayed as `algorithm/scenario/trial-NN`, the path
/// of its run directory under `trials/`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TrialId {
    /// Its cell.
    pub cell: CellId,
    /// Its number, from 0.
    pub trial: u32,
}

impl fmt::Display for TrialId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.cell, trial_dir_name(self.trial))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_files_names() {
        let cell = CellId::new(AlgorithmKind::NeatCmaes, "set9");
        assert_eq!(cell.to_string(), "neat-cmaes/set9");
        assert_eq!(cell.trial(3).to_string(), "neat-cmaes/set9/trial-03");
        assert_eq!(
            serde_json::to_string(&cell).unwrap(),
            r#"{"algorithm":"neat-cmaes","scenario":"set9"}"#
        );
        let back: CellId = serde_json::from_str(r#"{"algorithm":"ga","scenario":"bha1"}"#).unwrap();
        assert_eq!(back, CellId::new(AlgorithmKind::Ga, "bha1"));
        assert_eq!(serde_json::to_string(&cell.scenario).unwrap(), r#""set9""#);
    }
}
