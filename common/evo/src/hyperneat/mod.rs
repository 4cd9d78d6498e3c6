//! HyperNEAT: a CPPN evolved by NEAT paints the link weights and biases of a fixed substrate
//! network, and the substrate network maps each lattice cell's `(x, y, z, material)` to its
//! phase offset.
//!
//! The substrate is data ([`Substrate`], the paper's by default); [`SubstrateNetwork::build`]
//! queries the CPPN once per candidate link and neuron bias, maps the outputs
//! ([`WeightMapping`]) and compiles the network to flat arrays, so a controller for 1280 cells
//! is decoded in microseconds.

mod algorithm;
mod cppn;
mod decoder;
mod mapping;
mod network;
mod substrate;

pub use algorithm::{paper_config, HyperNeat};
pub use cppn::Cppn;
pub use decoder::{complexity, phase_offsets, phase_offsets_with, HyperNeatSettings};
pub use mapping::{MappingStyle, WeightMapping};
pub use network::{SubstrateComplexity, SubstrateNetwork};
pub use substrate::{
    Point, Substrate, SubstrateActivation, SubstrateLayer, SubstrateSpec, CONTROLLER_INPUTS,
    MAX_CANDIDATE_LINKS,
};
