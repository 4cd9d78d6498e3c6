//! Decoding a CPPN into a controller: paint the substrate, then query it once per lattice cell.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::config::GenomeConfig;
use crate::controller::{ControllerSettings, NeatController, NetworkKind, Offsets};
use crate::genome::Genome;
use crate::{EvoError, Lattice};

use super::{
    Cppn, Substrate, SubstrateComplexity, SubstrateNetwork, WeightMapping, CONTROLLER_INPUTS,
};

/// Everything that turns a CPPN into phase offsets (part of a run's decoding context).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HyperNeatSettings {
    /// How the CPPN genome is evaluated (its raw output is used, unclamped). Default: a correct
    /// feed-forward network (design §14).
    pub cppn: NetworkKind,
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
            cppn: NetworkKind::FeedForward,
            substrate: Substrate::paper(),
            mapping: WeightMapping::paper(),
            offset_bound: TAU,
        }
    }

    /// The decoding of the paper's code (design §12), to measure its defects: the 3-input
    /// substrate, the step weight mapping with x-twice bias queries, and neat-python's
    /// feed-forward evaluation of cyclic CPPNs (dead outputs). Never the default.
    pub fn paper_code() -> Self {
        HyperNeatSettings {
            cppn: NetworkKind::PaperFeedForward,
            substrate: Substrate::paper_code(),
            mapping: WeightMapping::paper_code(),
            offset_bound: TAU,
        }
    }

    /// Checks every field (the substrate is valid by construction), and that the CPPN genomes
    /// `genome` describes can be evaluated as `cppn` says; the error names the field.
    pub fn validate(&self, genome: &GenomeConfig) -> Result<(), EvoError> {
        self.mapping.validate()?;
        if !(self.offset_bound.is_finite() && self.offset_bound > 0.0) {
            return Err(EvoError::Config {
                field: "hyperneat.offset_bound".into(),
                problem: format!("must be finite and > 0 radians, got {}", self.offset_bound),
            });
        }
        self.cppn_settings().validate(genome)
    }

    /// Paints the substrate with `cppn` ([`SubstrateNetwork::build`]).
    pub fn network(&self, cppn: &mut impl Cppn) -> SubstrateNetwork {
        SubstrateNetwork::build(&self.substrate, &self.mapping, cppn)
    }

    /// Compiles a CPPN genome (4 inputs, 1 output) and paints the substrate with it.
    pub fn decode(&self, genome: &Genome) -> Result<SubstrateNetwork, EvoError> {
        let mut cppn = NeatController::compile(genome, &self.cppn_settings())?;
        Ok(self.network(&mut cppn))
    }

    /// The NEAT controller settings that compile the CPPN (the offset bound is unused: a CPPN's
    /// output is a weight, queried raw).
    fn cppn_settings(&self) -> ControllerSettings {
        ControllerSettings {
            network: self.cppn,
            max_abs_offset: self.offset_bound,
        }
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
        self.decode(lattice, bound).values
    }

    /// [`SubstrateNetwork::phase_offsets`] with the count of NaN outputs mapped to 0.
    pub fn decode(&self, lattice: &Lattice, bound: f64) -> Offsets {
        let cells: Vec<[f64; CONTROLLER_INPUTS]> = lattice.inputs().collect();
        let mut raw = Vec::with_capacity(cells.len());
        self.activate_all(&cells, |v| raw.push(v));
        Offsets::clamped(raw.into_iter(), bound)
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

/// The decoding entry point the workers call: the phase offsets of `lattice` under the
/// HyperNEAT controller that CPPN `genome` paints. Errors only on a malformed genome (or a cycle
/// with a feed-forward CPPN).
pub fn phase_offsets(
    genome: &Genome,
    settings: &HyperNeatSettings,
    lattice: &Lattice,
) -> Result<Vec<f64>, EvoError> {
    Ok(settings
        .decode(genome)?
        .phase_offsets(lattice, settings.offset_bound))
}

/// The size of the substrate network CPPN `genome` paints (the paper's Table 3 for HyperNEAT).
pub fn complexity(
    genome: &Genome,
    settings: &HyperNeatSettings,
) -> Result<SubstrateComplexity, EvoError> {
    Ok(settings.decode(genome)?.complexity())
}
