//! Every numeric setting of a simulation, in one typed struct with named presets.

use serde::{Deserialize, Serialize};

/// Which model a simulation follows (see `design/physics.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// The reference engine of the paper, artefacts included (sections 0-10).
    Paper,
    /// The same engine without the artefacts: measures real bending (section 11).
    Physical,
}

/// All settings of one simulation. The engine's issue fills in the complete field list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    /// The model variant.
    pub profile: Profile,
}
