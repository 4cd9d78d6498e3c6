//! Decoding a CPPN into a controller: paint the substrate, then query it once per lattice cell.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::{EvoError, Lattice};

use super::{Cppn, Substrate, SubstrateNetwork, WeightMapping, CONTROLLER_INPUTS};

/// Everything that turns a CPPN into phase offsets (part of a run's decoding context).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HyperNeatSettings {
    /// The substrate network. Paper: [`Substrate::paper`] (all four inputs).
    pub substrate: Substrate,
    /// CPPN output → link weight and bias. Paper: [`WeightMapping::paper`].
    pub mapping: WeightMapping,
    /// Substrate outputs are clamped to [−offset_bound, offset_bound], in radians. Paper: 2π.
    pub offset_bound: f64,
}

impl HyperNeatSettings {
    /// The paper's substrate and mapping, with the corrections of design §14.
    pub fn paper() -> Self {
        HyperNeatSettings {
            substrate: Substrate::paper(),
            mapping: WeightMapping::paper(),
            offset_bound: TAU,
        }
    }

    /// Checks every field (the substrate is valid by construction); the error names the field.
    pub fn validate(&self) -> Result<(), EvoError> {
        self.mapping.validate()?;
        if !(self.offset_bound.is_finite() && self.offset_bound > 0.0) {
            return Err(EvoError::Config {
                field: "hyperneat.offset_bound".into(),
                problem: format!("must be finite and > 0 radians, got {}", self.offset_bound),
            });
        }
        Ok(())
    }

    /// Paints the substrate with `cppn` ([`SubstrateNetwork::build`]).
    pub fn network(&self, cppn: &mut impl Cppn) -> SubstrateNetwork {
        SubstrateNetwork::build(&self.substrate, &self.mapping, cppn)
    }
}

impl Default for HyperNeatSettings {
    /// The paper's settings, [`HyperNeatSettings::paper`].
    fn default() -> Self {
        HyperNeatSettings::paper()
    }
}

impl SubstrateNetwork {
    /// The controller: one phase offset per lattice cell, in lattice order, from the cell's
    /// raw `(x, y, z, material)` inputs, clamped to [−bound, bound] (never NaN).
    pub fn phase_offsets(&self, lattice: &Lattice, bound: f64) -> Vec<f64> {
        let cells: Vec<[f64; CONTROLLER_INPUTS]> = lattice.inputs().collect();
        let mut offsets = Vec::with_capacity(cells.len());
        self.activate_all(&cells, |v| offsets.push(clamp_offset(v, bound)));
        offsets
    }
}

/// Clamps a controller output to [−bound, bound]; NaN becomes 0.
fn clamp_offset(v: f64, bound: f64) -> f64 {
    if v.is_nan() {
        0.0
    } else {
        v.clamp(-bound, bound)
    }
}

/// Decodes a CPPN into the phase offsets of `lattice`: builds the substrate network from
/// `cppn` and queries it once per cell.
pub fn phase_offsets_with(
    cppn: &mut impl Cppn,
    settings: &HyperNeatSettings,
    lattice: &Lattice,
) -> Vec<f64> {
    settings
        .network(cppn)
        .phase_offsets(lattice, settings.offset_bound)
}
