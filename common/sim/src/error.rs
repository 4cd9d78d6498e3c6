//! Typed errors of the simulator crate: bad input formats and bad simulation input.
//!
//! Messages name the field or position and say what is wrong; the binaries add the file name.

use thiserror::Error;

/// A morphology or phase-offset text that cannot be read.
#[derive(Debug, Error)]
pub enum FormatError {
    /// Not JSON at all.
    #[error("not valid JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The paper's JSON must be an object with exactly one key (the morphology's name).
    #[error("expected a JSON object with exactly one key (the morphology name), found {found}")]
    NotSingleKeyObject {
        /// What was found instead (e.g. "an array", "an object with 3 keys").
        found: String,
    },
    /// The value under the name must be an array of layer strings.
    #[error("morphology {name:?}: expected an array of {expected} layer strings, found {found}")]
    LayersNotArray {
        /// Morphology name.
        name: String,
        /// Expected number of layers.
        expected: usize,
        /// What was found instead.
        found: String,
    },
    /// Wrong number of z layers.
    #[error("morphology {name:?}: expected {expected} layers (z = 0..{}), found {found}", expected - 1)]
    LayerCount {
        /// Morphology name.
        name: String,
        /// Expected number of layers.
        expected: usize,
        /// Number found.
        found: usize,
    },
    /// A layer that is not a string.
    #[error("morphology {name:?}: layer {layer} (z = {layer}) is not a string")]
    LayerNotString {
        /// Morphology name.
        name: String,
        /// Layer index (z).
        layer: usize,
    },
    /// A layer string of the wrong length.
    #[error("morphology {name:?}: layer {layer} (z = {layer}) has {found} characters, expected {expected} (x + {nx}·y)")]
    LayerLength {
        /// Morphology name.
        name: String,
        /// Layer index (z).
        layer: usize,
        /// Expected length.
        expected: usize,
        /// Length found.
        found: usize,
        /// Lattice size in x (for the message).
        nx: usize,
    },
    /// A character that is not a known material.
    #[error("morphology {name:?}: layer {layer} (z = {layer}), character {index} (x = {x}, y = {y}) is {character:?}; expected '0' (empty), '1' (passive) or '3' (contractile)")]
    UnknownMaterial {
        /// Morphology name.
        name: String,
        /// Layer index (z).
        layer: usize,
        /// Character index within the layer.
        index: usize,
        /// Cell x.
        x: usize,
        /// Cell y.
        y: usize,
        /// The offending character.
        character: char,
    },
    /// The morphology was read but fails validation (no voxel, no fixed voxel, …).
    #[error(transparent)]
    Morphology(#[from] crate::validate::MorphologyError),
}

/// Input that the simulator refuses (checked before any step runs).
#[derive(Debug, Error)]
pub enum SimError {
    /// A settings field is non-finite or out of range.
    #[error("invalid simulation setting `{field}`: {problem}")]
    InvalidSettings {
        /// The field's name.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The morphology is inconsistent (dims, cells, palette, materials).
    #[error("invalid morphology {name:?}: {problem}")]
    InvalidMorphology {
        /// Morphology name.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// The morphology has no voxel.
    #[error("morphology {name:?} has no voxel")]
    NoVoxels {
        /// Morphology name.
        name: String,
    },
    /// No voxel is fully fixed by a boundary condition.
    #[error("morphology {name:?} has no fixed voxel (no boundary region fixes any voxel's 6 degrees of freedom)")]
    NoFixedVoxel {
        /// Morphology name.
        name: String,
    },
    /// The phase list does not have one value per lattice cell.
    #[error(
        "phase offsets: expected {expected} values (one per lattice cell, x fastest), got {got}"
    )]
    PhaseLength {
        /// Number of lattice cells.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A phase offset is NaN or infinite.
    #[error("phase offsets: value {index} (cell x = {}, y = {}, z = {}) is not finite ({value})", cell[0], cell[1], cell[2])]
    NonFinitePhase {
        /// Position in the list.
        index: usize,
        /// Cell coordinates.
        cell: [usize; 3],
        /// The value.
        value: f64,
    },
    /// The horizon needs more steps than `max_steps` allows.
    #[error("the horizon needs {needed} steps, more than max_steps = {max}")]
    TooManySteps {
        /// Steps the horizon needs.
        needed: u64,
        /// The limit.
        max: u64,
    },
}

impl SimError {
    /// The simulator's error for a morphology that fails [`crate::Morphology::validate`].
    pub fn invalid_morphology(name: &str, error: crate::validate::MorphologyError) -> SimError {
        use crate::validate::MorphologyError;
        let name = name.to_owned();
        match error {
            MorphologyError::NoVoxel => SimError::NoVoxels { name },
            MorphologyError::NoFixedVoxel => SimError::NoFixedVoxel { name },
            other => SimError::InvalidMorphology {
                name,
                problem: other.to_string(),
            },
        }
    }
}
